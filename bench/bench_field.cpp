// Field benchmark: direct and fft sums on the quadruped shape and armadillo_15k across
// resolutions, medians of repeated runs, peak memory, and the direct/fft ratio from one run.
//   build/release/bench/bench_field [--reps N] [--direct-max R] [--resolutions 64,96,...]
#include "core/data_path.hpp"
#include "core/mesh_io.hpp"
#include "voxel/field.hpp"
#include "voxel/shapes.hpp"
#include "voxel/voxelize.hpp"

#include <fmt/format.h>
#include <tbb/info.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace skelseg;

namespace {

// Resets and reads the process's peak resident memory (Linux VmHWM), in MB.
void reset_peak() {
    std::ofstream("/proc/self/clear_refs") << "5";
}
double peak_mb() {
    std::ifstream in("/proc/self/status");
    for (std::string line; std::getline(in, line);)
        if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
    return 0.0;
}

struct Timing {
    double median = 0.0;
    double peak = 0.0;
};

Timing time_field(const InteriorMask& mask, FieldMethod method, int reps) {
    std::vector<double> t;
    Timing r;
    for (int i = 0; i < reps; ++i) {
        reset_peak();
        FieldOptions o;
        o.method = method;
        o.max_memory_gb = 20;
        const auto t0 = std::chrono::steady_clock::now();
        const ForceField f = compute_field(mask, o);
        t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        r.peak = std::max(r.peak, peak_mb());
    }
    std::sort(t.begin(), t.end());
    r.median = t[t.size() / 2];
    return r;
}

}  // namespace

int main(int argc, char** argv) {
    int reps = 3, direct_max = 256;
    std::vector<int> resolutions = {64, 96, 128, 192, 256};
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string a = argv[i];
        if (a == "--reps")
            reps = std::stoi(argv[i + 1]);
        else if (a == "--direct-max")
            direct_max = std::stoi(argv[i + 1]);
        else if (a == "--resolutions") {
            resolutions.clear();
            std::stringstream ss(argv[i + 1]);
            for (std::string x; std::getline(ss, x, ',');) resolutions.push_back(std::stoi(x));
        }
    }
    std::vector<std::pair<std::string, TriangleSoup>> inputs;
    inputs.emplace_back("quadruped", soup_of(make_shape("quadruped").mesh));
    if (auto dir = data_dir())
        inputs.emplace_back("armadillo_15k", read_soup(*dir / "meshes/armadillo_15k.obj"));
    else
        std::fprintf(stderr, "shared data not found: armadillo_15k skipped\n");

    std::printf("threads: %d, repetitions: %d (medians)\n\n", tbb::info::default_concurrency(), reps);
    std::printf(
        "| mesh | res | grid | interior | charges | fft s | fft peak MB | direct s | direct peak MB | direct/fft |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
    for (const auto& [name, soup] : inputs) {
        for (int res : resolutions) {
            VoxelizeOptions vo;
            vo.resolution = res;
            vo.padding = 4;
            const VoxelizeResult vox = voxelize(soup, vo);
            const auto& g = vox.mask.geom;
            const std::size_t charges = charge_voxels(vox.mask, 1).size();
            const Timing fft = time_field(vox.mask, FieldMethod::Fft, reps);
            std::string direct = "-", direct_peak = "-", ratio = "-";
            if (res <= direct_max) {
                const Timing d = time_field(vox.mask, FieldMethod::Direct, reps);
                direct = fmt::format("{:.3f}", d.median);
                direct_peak = fmt::format("{:.0f}", d.peak);
                ratio = fmt::format("{:.2f}", d.median / fft.median);
            }
            std::printf("| %s | %d | %dx%dx%d | %zu | %zu | %.3f | %.0f | %s | %s | %s |\n", name.c_str(), res,
                        g.dims[0], g.dims[1], g.dims[2], vox.mask.count, charges, fft.median, fft.peak, direct.c_str(),
                        direct_peak.c_str(), ratio.c_str());
            std::fflush(stdout);
        }
    }
    return 0;
}
