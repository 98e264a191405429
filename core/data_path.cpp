#include "core/data_path.hpp"

#include <cstdlib>

#ifndef SKELSEG_DEFAULT_DATA_DIR
#define SKELSEG_DEFAULT_DATA_DIR "../shared/data"
#endif

namespace skelseg {

std::filesystem::path data_dir_candidate() {
    if (const char* env = std::getenv("SKELSEG_DATA"); env && *env) return env;
    return SKELSEG_DEFAULT_DATA_DIR;
}

std::optional<std::filesystem::path> data_dir() {
    std::error_code ec;
    auto dir = data_dir_candidate();
    if (std::filesystem::is_directory(dir, ec)) return std::filesystem::weakly_canonical(dir, ec);
    return std::nullopt;
}

}  // namespace skelseg
