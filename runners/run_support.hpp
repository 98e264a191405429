#pragma once
//! What the experiment and parameter-sweep runners share: their files' TOML, the summaries' CSV
//! text and the metric columns.

#include <toml++/toml.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace skelseg {

//! The benchmark metrics a run reports, in the summaries' column order.
const std::vector<std::string>& metric_names();

std::string replace_all(std::string s, const std::string& what, const std::string& with);

//! `p` as written in `file`: an absolute path as it is, a relative one against the file's folder.
std::filesystem::path resolve_against(const std::filesystem::path& p, const std::filesystem::path& file);

//! A number as the summaries write it (6 significant digits; empty when not finite).
std::string fmt_value(double v);

//! A CSV field, quoted where it holds a comma, a quote or a newline.
std::string csv_field(const std::string& s);

//! A JSON file (a run's report.json, error.json), or null when it is missing or unreadable.
nlohmann::json read_json(const std::filesystem::path& p);

//! A TOML file, or one clear error naming it: FileError for a missing file, ConfigError for a
//! syntax error with its line. `what` names the kind of file in the message.
toml::table parse_toml(const std::filesystem::path& file, const char* what);

}  // namespace skelseg
