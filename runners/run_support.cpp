#include "runners/run_support.hpp"

#include "core/errors.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>

namespace skelseg {
namespace fs = std::filesystem;

const std::vector<std::string>& metric_names() {
    static const std::vector<std::string> names = {"cd",  "hd",  "rm",       "rf",      "one_minus_ri",
                                                   "gce", "lce", "gce_area", "lce_area"};
    return names;
}

std::string replace_all(std::string s, const std::string& what, const std::string& with) {
    for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + with.size()))
        s.replace(at, what.size(), with);
    return s;
}

fs::path resolve_against(const fs::path& p, const fs::path& file) {
    return p.is_absolute() ? p : file.parent_path() / p;
}

std::string fmt_value(double v) {
    return std::isfinite(v) ? fmt::format("{:.6g}", v) : "";
}

std::string csv_field(const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    return fmt::format("\"{}\"", replace_all(s, "\"", "\"\""));
}

// A TOML file, or one clear error naming it (missing file, syntax error with its line).
toml::table parse_toml(const fs::path& file, const char* what) {
    std::error_code ec;
    if (!fs::is_regular_file(file, ec))
        throw FileError(fmt::format("{} file '{}' does not exist", what, file.string()));
    try {
        return toml::parse_file(file.string());
    } catch (const toml::parse_error& e) {
        throw ConfigError(
            fmt::format("{}:{}: TOML syntax error: {}", file.string(), e.source().begin.line, e.description()));
    }
}

nlohmann::json read_json(const std::filesystem::path& p) {
    std::ifstream in(p);
    if (!in) return nullptr;
    try {
        return nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception&) {
        return nullptr;
    }
}

}  // namespace skelseg
