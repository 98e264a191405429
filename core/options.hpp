#pragma once
//! The config keys of an options struct, each declared once.
//!
//! One line per key names it, its range or choices, its help and the struct field it sets; its
//! default is that field's value in a default-constructed struct. From that one list come the
//! schema (for configs and --help), reading a resolved config into the struct, writing the
//! struct back as config values, and the struct's range checks (validate()):
//!
//!     const OptionKeys<SweepOptions>& sweep_keys() {
//!         static const auto keys = OptionKeys<SweepOptions>()
//!             .number("sweep.trough", &SweepOptions::trough, -10.0, 0.0, "G(p) trough ...")
//!             .flag("sweep.exclusion", &SweepOptions::exclusion, "collapse candidates ...");
//!         return keys;
//!     }
//!
//! A field is named by a member pointer or by a function returning a reference to it (a field
//! of a nested struct); `nest` takes another struct's keys for a member of that type, so one
//! tree of options gets the keys of each of its stages.

#include "core/config.hpp"
#include "core/errors.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace skelseg {

//! The config keys of an options struct (see the file's comment): one declaration per key.
template <class Options>
class OptionKeys {
    //! The type of the field `Field` names in an Options.
    template <class Field>
    using FieldType = std::remove_cv_t<std::remove_reference_t<std::invoke_result_t<Field, Options&>>>;

public:
    //! A numeric field (integral or floating point) with its inclusive range.
    template <class Field>
    OptionKeys& number(std::string key, Field field, double min, double max, std::string help) {
        using T = FieldType<Field>;
        static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>, "number(): a numeric field");
        const T def = std::invoke(field, defaults());
        Key k;
        if constexpr (std::is_integral_v<T>) {
            k.spec = {key, ParamValue(static_cast<std::int64_t>(def)), min, max, {}, std::move(help)};
            k.read = [field, key](Options& o, const Config& c) {
                std::invoke(field, o) = static_cast<T>(c.get_int(key));
            };
            k.write = [field, key](const Options& o, Config& c) {
                c.set(key, ParamValue(static_cast<std::int64_t>(std::invoke(field, o))));
            };
        } else {
            k.spec = {key, ParamValue(static_cast<double>(def)), min, max, {}, std::move(help)};
            k.read = [field, key](Options& o, const Config& c) {
                std::invoke(field, o) = static_cast<T>(c.get_double(key));
            };
            k.write = [field, key](const Options& o, Config& c) {
                c.set(key, ParamValue(static_cast<double>(std::invoke(field, o))));
            };
        }
        k.check = [field, key, min, max](const Options& o) {
            const auto value = static_cast<double>(std::invoke(field, o));
            if (!std::isfinite(value) || value < min || value > max)
                throw ConfigError(fmt::format("{} = {}: must be {}", key, value, allowed_range<T>(min, max)));
        };
        return add(std::move(k));
    }

    //! A bool field.
    template <class Field>
    OptionKeys& flag(std::string key, Field field, std::string help) {
        static_assert(std::is_same_v<FieldType<Field>, bool>, "flag(): a bool field");
        Key k;
        k.spec = {key, ParamValue(std::invoke(field, defaults())), std::nullopt, std::nullopt, {}, std::move(help)};
        k.read = [field, key](Options& o, const Config& c) { std::invoke(field, o) = c.get_bool(key); };
        k.write = [field, key](const Options& o, Config& c) { c.set(key, ParamValue(std::invoke(field, o))); };
        return add(std::move(k));
    }

    //! A std::string field, free text when `choices` is empty.
    template <class Field>
    OptionKeys& text(std::string key, Field field, std::vector<std::string> choices, std::string help) {
        static_assert(std::is_same_v<FieldType<Field>, std::string>, "text(): a std::string field");
        Key k;
        k.spec = {
            key, ParamValue(std::invoke(field, defaults())), std::nullopt, std::nullopt, choices, std::move(help)};
        k.read = [field, key](Options& o, const Config& c) { std::invoke(field, o) = c.get_string(key); };
        k.write = [field, key](const Options& o, Config& c) { c.set(key, ParamValue(std::invoke(field, o))); };
        if (!choices.empty())
            k.check = [field, key, choices](const Options& o) {
                const std::string& v = std::invoke(field, o);
                if (std::find(choices.begin(), choices.end(), v) == choices.end())
                    throw ConfigError(fmt::format("{} = '{}': must be one of {}", key, v, fmt::join(choices, ", ")));
            };
        return add(std::move(k));
    }

    //! An enum field, written in configs by the names given (every value of the field has one).
    template <class Field, class Enum = FieldType<Field>>
    OptionKeys& choice(std::string key, Field field, std::vector<std::pair<std::string, Enum>> names,
                       std::string help) {
        static_assert(std::is_enum_v<Enum>, "choice(): an enum field");
        auto name_of = [names, key](Enum e) -> const std::string& {
            for (const auto& [n, v] : names)
                if (v == e) return n;
            throw ConfigError(fmt::format("{}: a value without a name", key));
        };
        std::vector<std::string> choices;
        choices.reserve(names.size());
        for (const auto& n : names) choices.push_back(n.first);
        Key k;
        k.spec = {key,          ParamValue(name_of(std::invoke(field, defaults()))),
                  std::nullopt, std::nullopt,
                  choices,      std::move(help)};
        k.read = [field, key, names](Options& o, const Config& c) {
            const std::string& s = c.get_string(key);
            for (const auto& [n, v] : names)
                if (n == s) std::invoke(field, o) = v;
        };
        k.write = [field, key, name_of](const Options& o, Config& c) {
            c.set(key, ParamValue(name_of(std::invoke(field, o))));
        };
        return add(std::move(k));
    }

    //! Every key of `keys`, for the member `field` of type Sub.
    template <class Field, class Sub = FieldType<Field>>
    OptionKeys& nest(Field field, const OptionKeys<Sub>& keys) {
        for (const auto& sk : keys.keys_) {
            Key k;
            k.spec = sk.spec;
            k.read = [field, r = sk.read](Options& o, const Config& c) { r(std::invoke(field, o), c); };
            k.write = [field, w = sk.write](const Options& o, Config& c) { w(std::invoke(field, o), c); };
            if (sk.check) k.check = [field, ch = sk.check](const Options& o) { ch(std::invoke(field, o)); };
            add(std::move(k));
        }
        return *this;
    }

    //! Marks the key declared last as a machine key (ParamSpec::machine: a path or a resource bound).
    OptionKeys& machine() {
        SKELSEG_ASSERT(!keys_.empty(), "machine() after a key");
        keys_.back().spec.machine = true;
        return *this;
    }

    //! The keys with their defaults, ranges and help, in declaration order.
    ConfigSchema schema() const {
        ConfigSchema s;
        for (const auto& k : keys_) s.add(k.spec);
        return s;
    }
    //! The struct from a resolved config holding these keys (fields without a key keep their defaults).
    Options read(const Config& config) const {
        Options o{};
        for (const auto& k : keys_) k.read(o, config);
        return o;
    }
    //! Sets each key of `config` from the struct (ConfigError where a field is out of range).
    void write(const Options& options, Config& config) const {
        for (const auto& k : keys_) k.write(options, config);
    }
    //! Throws ConfigError naming the key and its range for a field that is not finite, out of its
    //! key's range or not one of its choices.
    void validate(const Options& options) const {
        for (const auto& k : keys_)
            if (k.check) k.check(options);
    }

private:
    template <class Other>
    friend class OptionKeys;
    struct Key {
        ParamSpec spec;
        std::function<void(Options&, const Config&)> read;
        std::function<void(const Options&, Config&)> write;
        std::function<void(const Options&)> check;  // empty: every value is allowed
    };

    static const Options& defaults() {
        static const Options d{};
        return d;
    }
    template <class T>
    static std::string allowed_range(double min, double max) {
        if constexpr (std::is_integral_v<T>)
            return fmt::format("integer in [{}, {}]", static_cast<long long>(min), static_cast<long long>(max));
        else
            return fmt::format("number in [{}, {}]", min, max);
    }
    OptionKeys& add(Key k) {
        for (const auto& other : keys_) SKELSEG_ASSERT(other.spec.key != k.spec.key, "duplicate option key");
        keys_.push_back(std::move(k));
        return *this;
    }

    std::vector<Key> keys_;
};

}  // namespace skelseg
