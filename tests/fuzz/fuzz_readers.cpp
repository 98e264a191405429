// libFuzzer target for the input readers (core/): the first byte picks what the rest is — an
// OFF, OBJ, PLY or STL mesh (read, built and analyzed as `skelseg info` does) or a TOML config
// (applied to a schema of every value type). Bad input must end in an InputError; anything else
// (a crash, a sanitizer report, another exception) is a finding. Built with clang by
// `scripts/fuzz` (build type Fuzz); corpus in tests/fuzz/corpus.

#include "core/config.hpp"
#include "core/errors.hpp"
#include "core/mesh_info.hpp"
#include "core/mesh_io.hpp"
#include "core/options.hpp"

#include <unistd.h>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

// One key of each value type.
struct Keys {
    int resolution = 96;
    double peak = 0.3;
    bool crease = true;
    std::string weight = "RM";
};

const skelseg::ConfigSchema& schema() {
    static const skelseg::ConfigSchema s =
        skelseg::OptionKeys<Keys>()
            .number("voxel.resolution", &Keys::resolution, 16, 512, "grid")
            .number("sweep.peak", &Keys::peak, 0.0, 100.0, "peak")
            .flag("crease.enable", &Keys::crease, "creases")
            .text("boundary.weight", &Keys::weight, {"M", "RM", "KL", "RKL", "LT", "RLT"}, "weight")
            .schema();
    return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    static const char* const ext[] = {".off", ".obj", ".ply", ".stl", ".toml"};
    const std::size_t kind = data[0] % 5;
    static const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("skelseg-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const auto path = dir / (std::string("input") + ext[kind]);
    {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
    }
    try {
        if (kind == 4) {
            skelseg::Config config(schema());
            skelseg::apply_config_file(config, path, {});
        } else {
            const skelseg::LoadedMesh m = skelseg::load_mesh(path);
            (void)skelseg::to_text(skelseg::analyze_mesh(m.soup, m.mesh.repair));
        }
    } catch (const skelseg::InputError&) {
        // the expected answer to bad input
    }
    return 0;
}
