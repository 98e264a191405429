#pragma once
//! Where the shared test and experiment data lives (meshes/, psb-dev/).

#include <filesystem>
#include <optional>

namespace skelseg {

//! The data folder: $SKELSEG_DATA if set, else the path configured at build time
//! (SKELSEG_DATA_DIR, default ../shared/data beside the project). nullopt when it does not exist.
std::optional<std::filesystem::path> data_dir();

//! The folder data_dir() looks at, whether it exists or not (for "skipped: ..." messages).
std::filesystem::path data_dir_candidate();

}  // namespace skelseg
