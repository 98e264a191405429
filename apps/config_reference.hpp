#pragma once
//! The reference of every config key, from the typed options that `--help` uses too.

#include <string>

namespace skelseg {

//! docs/config.md: every key of every command with its default, range or choices and help.
std::string config_reference_markdown();
//! The same keys as plain text, one line each (`skelseg config`).
std::string config_reference_text();

}  // namespace skelseg
