#include "core/config.hpp"

#include "core/atomic_file.hpp"
#include "core/errors.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

namespace skelseg {
namespace {

const char* type_name(const ParamValue& v) {
    switch (v.index()) {
        case 0:
            return "boolean";
        case 1:
            return "integer";
        case 2:
            return "number";
        default:
            return "string";
    }
}

std::string show(const ParamValue& v) {
    return std::visit(
        [](const auto& x) -> std::string {
            using T = std::decay_t<decltype(x)>;
            if constexpr (std::is_same_v<T, bool>)
                return x ? "true" : "false";
            else if constexpr (std::is_same_v<T, std::string>)
                return fmt::format("\"{}\"", x);
            else
                return fmt::format("{}", x);
        },
        v);
}

std::string known_keys(const ConfigSchema& schema) {
    std::string s;
    for (const auto& p : schema.params()) s += (s.empty() ? "" : ", ") + p.key;
    return s.empty() ? "none" : s;
}

}  // namespace

std::string ParamSpec::allowed() const {
    std::string s = type_name(default_value);
    if (min && max) {
        if (default_value.index() == 1)
            s += fmt::format(" in [{}, {}]", static_cast<long long>(*min), static_cast<long long>(*max));
        else
            s += fmt::format(" in [{}, {}]", *min, *max);
    }
    if (!choices.empty()) {
        s = "one of ";
        for (std::size_t i = 0; i < choices.size(); ++i) s += (i ? ", " : "") + choices[i];
    }
    return s;
}

ConfigSchema& ConfigSchema::add(ParamSpec spec) {
    SKELSEG_ASSERT(find(spec.key) == nullptr, "duplicate parameter key");
    params_.push_back(std::move(spec));
    return *this;
}
ConfigSchema& ConfigSchema::merge(const ConfigSchema& other) {
    for (const auto& p : other.params()) {
        if (const ParamSpec* mine = find(p.key)) {
            SKELSEG_ASSERT(mine->default_value == p.default_value && mine->min == p.min && mine->max == p.max &&
                               mine->choices == p.choices && mine->help == p.help,
                           "one key declared twice, differently");
            continue;
        }
        add(p);
    }
    return *this;
}

const ParamSpec* ConfigSchema::find(const std::string& key) const {
    auto it = std::find_if(params_.begin(), params_.end(), [&](const ParamSpec& p) { return p.key == key; });
    return it == params_.end() ? nullptr : &*it;
}

void check_range(const std::string& name, double value, double min, double max) {
    if (!std::isfinite(value) || value < min || value > max)
        throw ConfigError(fmt::format("{} = {}: must be a number in [{}, {}]", name, value, min, max));
}

std::vector<const ParamSpec*> ConfigSchema::selected(const std::string& prefix, const ConfigSchema* except) const {
    std::vector<const ParamSpec*> out;
    for (const auto& p : params_)
        if (p.key.rfind(prefix, 0) == 0 && !(except && except->find(p.key))) out.push_back(&p);
    return out;
}

std::string ConfigSchema::describe(const ConfigSchema* except) const {
    const std::vector<const ParamSpec*> keys = selected("", except);
    std::size_t width = 0;
    for (const ParamSpec* p : keys) width = std::max(width, p->key.size());
    std::string s;
    for (const ParamSpec* p : keys)
        s += fmt::format("  {:<{}}  {} (default {}; {})\n", p->key, width, p->help, show(p->default_value),
                         p->allowed());
    return s;
}

std::string ConfigSchema::markdown(const std::string& prefix, const ConfigSchema* except) const {
    auto cell = [](const std::string& text) {
        std::string out;
        for (char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
        return out;
    };
    std::string s = "| key | default | allowed | meaning |\n|---|---|---|---|\n";
    for (const ParamSpec* p : selected(prefix, except))
        s += fmt::format("| `{}` | `{}` | {} | {}{} |\n", p->key, show(p->default_value), cell(p->allowed()),
                         cell(p->help), p->machine ? " (a machine key: not from a `skelseg serve` request)" : "");
    return s;
}

Config::Config(const ConfigSchema& schema) : schema_(std::make_shared<const ConfigSchema>(schema)) {
    for (const auto& p : schema.params()) values_.emplace(p.key, p.default_value);
}

std::string Config::get_text(const std::string& key) const {
    return show(get(key));
}

const ParamValue& Config::get(const std::string& key) const {
    auto it = values_.find(key);
    SKELSEG_ASSERT(it != values_.end(), "config key not in schema");
    return it->second;
}
bool Config::get_bool(const std::string& key) const {
    return std::get<bool>(get(key));
}
std::int64_t Config::get_int(const std::string& key) const {
    return std::get<std::int64_t>(get(key));
}
double Config::get_double(const std::string& key) const {
    return std::get<double>(get(key));
}
const std::string& Config::get_string(const std::string& key) const {
    return std::get<std::string>(get(key));
}

void Config::set(const std::string& key, const ParamValue& given) {
    const ParamSpec* spec = schema_->find(key);
    if (!spec) throw ConfigError(fmt::format("unknown config key '{}' (known keys: {})", key, known_keys(*schema_)));
    ParamValue value = given;
    // An integer is a fine value for a real-valued key.
    if (spec->default_value.index() == 2 && value.index() == 1)
        value = static_cast<double>(std::get<std::int64_t>(value));
    if (value.index() != spec->default_value.index())
        throw ConfigError(fmt::format("config key '{}' must be {}, not the {} {}", key, spec->allowed(),
                                      type_name(value), show(value)));
    if (spec->min && spec->max) {
        const double x =
            value.index() == 1 ? static_cast<double>(std::get<std::int64_t>(value)) : std::get<double>(value);
        if (!std::isfinite(x) || x < *spec->min || x > *spec->max)
            throw ConfigError(
                fmt::format("config key '{}' = {} is out of range: must be {}", key, show(value), spec->allowed()));
    }
    if (!spec->choices.empty() &&
        std::find(spec->choices.begin(), spec->choices.end(), std::get<std::string>(value)) == spec->choices.end())
        throw ConfigError(
            fmt::format("config key '{}' = {} is not allowed: must be {}", key, show(value), spec->allowed()));
    values_[key] = std::move(value);
}

void Config::set_from_string(const std::string& key, const std::string& text) {
    const ParamSpec* spec = schema_->find(key);
    if (!spec) throw ConfigError(fmt::format("unknown config key '{}' (known keys: {})", key, known_keys(*schema_)));
    auto bad = [&]() {
        return ConfigError(fmt::format("config key '{}' must be {}, not '{}'", key, spec->allowed(), text));
    };
    switch (spec->default_value.index()) {
        case 0: {
            if (text == "true" || text == "1" || text == "yes" || text == "on")
                set(key, true);
            else if (text == "false" || text == "0" || text == "no" || text == "off")
                set(key, false);
            else
                throw bad();
            return;
        }
        case 1: {
            std::int64_t v = 0;
            auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
            if (ec != std::errc() || p != text.data() + text.size()) throw bad();
            set(key, v);
            return;
        }
        case 2: {
            double v = 0;
            auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
            if (ec != std::errc() || p != text.data() + text.size()) throw bad();
            set(key, v);
            return;
        }
        default:
            set(key, text);
            return;
    }
}

namespace {

// TOML text of a value; doubles in their shortest round-trip form, always with a point.
std::string toml_value(const ParamValue& v) {
    return std::visit(
        [](const auto& x) -> std::string {
            using T = std::decay_t<decltype(x)>;
            if constexpr (std::is_same_v<T, bool>) {
                return x ? "true" : "false";
            } else if constexpr (std::is_same_v<T, double>) {
                std::string t = fmt::format("{}", x);
                if (t.find_first_of(".eEn") == std::string::npos) t += ".0";
                return t;
            } else if constexpr (std::is_same_v<T, std::string>) {
                std::string t = "\"";
                for (char c : x) {
                    if (c == '"' || c == '\\') t += '\\';
                    t += c;
                }
                return t + "\"";
            } else {
                return fmt::format("{}", x);
            }
        },
        v);
}

}  // namespace

std::string Config::to_toml() const {
    // Top-level keys first, then one table per section, in schema order.
    std::vector<std::string> sections;
    std::map<std::string, std::string> body;
    for (const auto& p : schema_->params()) {
        const auto dot = p.key.rfind('.');
        const std::string section = dot == std::string::npos ? "" : p.key.substr(0, dot);
        const std::string name = dot == std::string::npos ? p.key : p.key.substr(dot + 1);
        if (!body.contains(section)) sections.push_back(section);
        body[section] += fmt::format("{} = {}\n", name, toml_value(get(p.key)));
    }
    std::stable_partition(sections.begin(), sections.end(), [](const std::string& x) { return x.empty(); });
    std::string out;
    for (const auto& section : sections) {
        if (!section.empty()) out += fmt::format("{}[{}]\n", out.empty() ? "" : "\n", section);
        out += body[section];
    }
    return out;
}

nlohmann::json Config::to_json() const {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& p : schema_->params()) std::visit([&](const auto& x) { j[p.key] = x; }, get(p.key));
    return j;
}

namespace {

void apply_table(Config& config, const toml::table& table, const std::string& prefix,
                 const std::filesystem::path& file) {
    for (const auto& entry : table) {
        const auto& k = entry.first;
        const toml::node& node = entry.second;  // named, not a structured binding: lambdas capture it
        const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
        auto where = [&]() {
            const auto& src = node.source();
            return fmt::format("{}:{}", file.string(), src.begin.line);
        };
        try {
            if (const auto* sub = node.as_table()) {
                apply_table(config, *sub, key, file);
            } else if (auto b = node.value_exact<bool>()) {
                config.set(key, *b);
            } else if (auto i = node.value_exact<std::int64_t>()) {
                config.set(key, *i);
            } else if (auto d = node.value_exact<double>()) {
                config.set(key, *d);
            } else if (auto s = node.value_exact<std::string>()) {
                config.set(key, *s);
            } else {
                throw ConfigError(fmt::format(
                    "config key '{}' has a value of an unsupported kind (arrays and dates are not parameters)", key));
            }
        } catch (const ConfigError& e) {
            throw ConfigError(fmt::format("{}: {}", where(), e.what()));
        }
    }
}

}  // namespace

void apply_config_file(Config& config, const std::filesystem::path& file, const std::vector<std::string>& skip) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec))
        throw FileError(fmt::format("config file '{}' does not exist", file.string()));
    try {
        toml::table table = toml::parse_file(file.string());
        for (const auto& name : skip) table.erase(name);
        apply_table(config, table, "", file);
    } catch (const toml::parse_error& e) {
        throw ConfigError(
            fmt::format("{}:{}: TOML syntax error: {}", file.string(), e.source().begin.line, e.description()));
    }
}

Config resolve_config(const ConfigSchema& schema, const std::optional<std::filesystem::path>& file,
                      const std::vector<std::string>& overrides) {
    Config config(schema);
    if (file) apply_config_file(config, *file, {});
    for (const auto& o : overrides) {
        const auto eq = o.find('=');
        if (eq == std::string::npos || eq == 0)
            throw ConfigError(fmt::format("--set '{}' is not of the form key=value", o));
        config.set_from_string(o.substr(0, eq), o.substr(eq + 1));
    }
    return config;
}

void write_config(const std::filesystem::path& path, const Config& config, const std::string& run) {
    write_text_atomically(path, fmt::format("# resolved configuration of: {}\n{}", run, config.to_toml()));
}

}  // namespace skelseg
