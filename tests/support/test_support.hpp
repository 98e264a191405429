#pragma once
// Helpers shared by the test programs.

#include "core/data_path.hpp"
#include "core/errors.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

namespace skelseg::test {

//! Whether the suite runs under CI (CI=true), where a test that needs the shared data fails
//! without it instead of skipping.
inline bool under_ci() {
    const char* ci = std::getenv("CI");
    return ci != nullptr && std::string(ci) == "true";
}

//! Skips the test, visibly, when the shared data folder is absent; under CI=true, fails it.
#define SKELSEG_REQUIRE_DATA(var)                                                                \
    const auto var##_opt = ::skelseg::data_dir();                                                \
    if (!var##_opt) {                                                                            \
        if (::skelseg::test::under_ci())                                                         \
            FAIL() << "shared data not found at '" << ::skelseg::data_dir_candidate().string()   \
                   << "' and CI=true: the data-dependent tests must run (set SKELSEG_DATA)";     \
        GTEST_SKIP() << "shared data not found at '" << ::skelseg::data_dir_candidate().string() \
                     << "' (set SKELSEG_DATA or -DSKELSEG_DATA_DIR)";                            \
    }                                                                                            \
    const std::filesystem::path var = *var##_opt

//! A fresh, empty folder for one test, removed afterwards.
class TempDir {
public:
    TempDir() {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        std::string name = std::string(info->test_suite_name()) + "_" + info->name();
        for (char& c : name)
            if (c == '/') c = '_';
        path_ = std::filesystem::temp_directory_path() / ("skelseg-test-" + name + "-" + std::to_string(::getpid()));
        std::filesystem::remove_all(path_);
        std::filesystem::create_directories(path_);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    const std::filesystem::path& path() const { return path_; }
    std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

private:
    std::filesystem::path path_;
};

//! The message of the ConfigError `f` throws, or "(no error)".
inline std::string config_error(const std::function<void()>& f) {
    try {
        f();
    } catch (const ConfigError& e) {
        return e.what();
    }
    return "(no error)";
}

inline void write_file(const std::filesystem::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
}

inline std::string read_file(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

//! A unit cube, 8 vertices and 12 outward triangles, as OFF text.
inline std::string cube_off() {
    return "OFF\n8 12 0\n"
           "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
           "3 0 2 1\n3 0 3 2\n3 4 5 6\n3 4 6 7\n3 0 1 5\n3 0 5 4\n"
           "3 1 2 6\n3 1 6 5\n3 2 3 7\n3 2 7 6\n3 3 0 4\n3 3 4 7\n";
}

}  // namespace skelseg::test
