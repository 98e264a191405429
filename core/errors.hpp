#pragma once
//! Typed errors for bad user input, and the internal-invariant assert.
//!
//! Bad input (unreadable file, malformed mesh, unknown config key, value out of range) throws
//! one of these; the program prints its message as one line and exits non-zero. Expected
//! outcomes of an algorithm (no cutting point found, ...) go into results instead.

#include <stdexcept>
#include <string>
#include <string_view>

namespace skelseg {

//! Base of every error caused by what the user gave us.
class InputError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

//! A file that cannot be opened, read or written.
class FileError : public InputError {
public:
    using InputError::InputError;
};

//! A mesh file whose content is malformed or unusable.
class MeshError : public InputError {
public:
    using InputError::InputError;
};

//! An unknown configuration key, a value of the wrong type or out of its range.
class ConfigError : public InputError {
public:
    using InputError::InputError;
};

//! A message fit for one terminal line: control bytes, DEL and bytes that are not part of valid
//! UTF-8 written as `\xNN` (a newline as `\n`, a tab as `\t`), everything else kept.
std::string one_line(std::string_view message);

namespace detail {
[[noreturn]] void assert_fail(const char* expr, const char* file, int line, const char* msg);
}  // namespace detail

}  // namespace skelseg

//! Internal invariant; never used to check user input. Active in every build type: a broken
//! invariant in a research run must not silently produce a wrong answer.
#define SKELSEG_ASSERT(expr, msg) \
    ((expr) ? static_cast<void>(0) : ::skelseg::detail::assert_fail(#expr, __FILE__, __LINE__, msg))
