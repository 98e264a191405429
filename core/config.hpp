#pragma once
//! Parameters: a schema of typed keys with defaults and ranges, resolved from a TOML file and
//! `--set key=value` overrides.
//!
//! Keys are dotted (`voxel.resolution` is `resolution` in the TOML table `[voxel]`). An unknown
//! key, a value of the wrong type and a value out of range are ConfigErrors that name the key
//! and what is allowed. Every run writes its resolved config next to its outputs.

#include <nlohmann/json_fwd.hpp>

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace skelseg {

//! A config value: a bool, an integer, a number or a string.
using ParamValue = std::variant<bool, std::int64_t, double, std::string>;

//! One config key: its name, default, range or choices and help.
struct ParamSpec {
    std::string key;                   //!< dotted: `table.name`
    ParamValue default_value;          //!< also fixes the key's type
    std::optional<double> min;         //!< inclusive, numeric keys only
    std::optional<double> max;         //!< inclusive, numeric keys only
    std::vector<std::string> choices;  //!< allowed values of a string key (empty: any)
    std::string help;                  //!< one line for --help and docs/config.md
    //! A key of the machine rather than of the method: a path, or a bound on what a run may use
    //! (memory, grid size, disk). The command line and config files set it; `skelseg serve`
    //! refuses it in a request, so the server's limits and files are its command line's.
    bool machine = false;

    //! "integer in [16, 1024]", "one of direct, fft", ... for messages and --help.
    std::string allowed() const;
};

template <class Options>
class OptionKeys;

//! The keys a command reads, in declaration order: what a Config checks its values against.
//! Only OptionKeys (core/options.hpp) declares keys, each from an options struct's field with
//! that field's default, so every key has one declaration and one default; a command that
//! reads several stages merges their schemas.
class ConfigSchema {
public:
    //! Adds every key of another schema. A key both hold must be the same key (one concept,
    //! one default: `weights.*` in the segmentation and the binary cut); a key of the same name
    //! with another default, range or help is a programming error.
    ConfigSchema& merge(const ConfigSchema& other);

    //! The key's spec, or nullptr.
    const ParamSpec* find(const std::string& key) const;
    //! Every key, in declaration order.
    const std::vector<ParamSpec>& params() const { return params_; }
    //! One line per key: key, default, allowed values, help; none of the keys in `except`.
    std::string describe(const ConfigSchema* except = nullptr) const;
    //! A Markdown table of the keys (key, default, allowed values, meaning), in declaration order;
    //! only the keys whose name starts with `prefix`, and none of those in `except`.
    std::string markdown(const std::string& prefix = "", const ConfigSchema* except = nullptr) const;

private:
    template <class Options>
    friend class OptionKeys;
    //! Adds a key (a duplicate key is a programming error).
    ConfigSchema& add(ParamSpec spec);
    //! The keys whose name starts with `prefix` and that `except` (if any) does not hold.
    std::vector<const ParamSpec*> selected(const std::string& prefix, const ConfigSchema* except) const;

    std::vector<ParamSpec> params_;
};

//! Throws ConfigError "`name` = value: must be a number in [min, max]" where `value` (an options
//! field that no config key sets) is not finite or out of that range.
void check_range(const std::string& name, double value, double min, double max);

//! A complete set of values for a schema (it keeps its own copy of the schema).
class Config {
public:
    //! Every key at its default.
    explicit Config(const ConfigSchema& schema);

    //! A bool key's value.
    bool get_bool(const std::string& key) const;
    //! An integer key's value.
    std::int64_t get_int(const std::string& key) const;
    //! A number key's value.
    double get_double(const std::string& key) const;
    //! A string key's value.
    const std::string& get_string(const std::string& key) const;
    //! The value as TOML writes it (numbers in their shortest exact form, strings quoted).
    std::string get_text(const std::string& key) const;

    //! Sets a value, checking type and range against the schema (throws ConfigError).
    void set(const std::string& key, const ParamValue& given);
    //! Parses `text` as the type of `key` and sets it.
    void set_from_string(const std::string& key, const std::string& text);

    //! The keys this config holds.
    const ConfigSchema& schema() const { return *schema_; }
    //! Every value as a TOML document (dotted keys as tables), as runs write `config.toml`.
    std::string to_toml() const;
    //! Every value as a JSON object keyed by the dotted keys.
    nlohmann::json to_json() const;

private:
    const ParamValue& get(const std::string& key) const;
    std::shared_ptr<const ConfigSchema> schema_;  // a copy: a Config never outlives its schema
    std::map<std::string, ParamValue> values_;
};

//! Defaults, then the TOML file (if any), then each `key=value` override in order.
Config resolve_config(const ConfigSchema& schema, const std::optional<std::filesystem::path>& file,
                      const std::vector<std::string>& overrides);

//! Applies the parameters of a TOML file to `config`, ignoring the top-level tables named in
//! `skip` (an experiment file keeps its own sections beside the stage parameters).
void apply_config_file(Config& config, const std::filesystem::path& file, const std::vector<std::string>& skip);

//! Writes `config.to_toml()` to `path` atomically, with a header comment naming the run.
void write_config(const std::filesystem::path& path, const Config& config, const std::string& run);

}  // namespace skelseg
