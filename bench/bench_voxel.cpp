// The voxel stage's parts on armadillo_15k: voxelize (all of it), the voxel topology, the
// interior distance of its mask, and plane sections (AreaCS) through its interior.
// Run: build/release/bench/bench_voxel
#include "core/data_path.hpp"
#include "core/mesh_io.hpp"
#include "voxel/detail/distance.hpp"
#include "voxel/distance.hpp"
#include "voxel/section.hpp"
#include "voxel/topology.hpp"
#include "voxel/voxelize.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <numbers>

using namespace skelseg;

namespace {

const TriangleSoup* armadillo() {
    static const std::optional<TriangleSoup> soup = []() -> std::optional<TriangleSoup> {
        const auto dir = data_dir();
        if (!dir) return std::nullopt;
        return read_soup(*dir / "meshes" / "armadillo_15k.obj");
    }();
    return soup ? &*soup : nullptr;
}

VoxelizeOptions at(int resolution) {
    VoxelizeOptions o;
    o.resolution = resolution;
    o.padding = voxel_padding(1, o.shell);
    return o;
}

const InteriorMask& mask_at(int resolution) {
    static std::map<int, InteriorMask> masks;
    auto it = masks.find(resolution);
    if (it == masks.end()) it = masks.emplace(resolution, voxelize(*armadillo(), at(resolution)).mask).first;
    return it->second;
}

void BM_Voxelize(benchmark::State& state) {
    if (!armadillo()) return state.SkipWithError("shared data not found (set SKELSEG_DATA)");
    const VoxelizeOptions o = at(static_cast<int>(state.range(0)));
    for (auto _ : state) benchmark::DoNotOptimize(voxelize(*armadillo(), o));
}

void BM_VoxelTopology(benchmark::State& state) {
    if (!armadillo()) return state.SkipWithError("shared data not found (set SKELSEG_DATA)");
    const InteriorMask& m = mask_at(static_cast<int>(state.range(0)));
    for (auto _ : state) benchmark::DoNotOptimize(voxel_topology(m.geom, m.inside));
}

void BM_InteriorDistance(benchmark::State& state) {
    if (!armadillo()) return state.SkipWithError("shared data not found (set SKELSEG_DATA)");
    const InteriorMask& m = mask_at(static_cast<int>(state.range(0)));
    for (auto _ : state) benchmark::DoNotOptimize(interior_distance(m));
}

void BM_InteriorDistanceOpenVdb(benchmark::State& state) {
    if (!armadillo()) return state.SkipWithError("shared data not found (set SKELSEG_DATA)");
    const InteriorMask& m = mask_at(static_cast<int>(state.range(0)));
    for (auto _ : state) benchmark::DoNotOptimize(detail::interior_distance_openvdb(m));
}

// AreaCS through every 50th interior voxel, its plane's normal turning by the golden angle
// (directions spread over the sphere, the same each run).
void BM_CrossSections(benchmark::State& state) {
    if (!armadillo()) return state.SkipWithError("shared data not found (set SKELSEG_DATA)");
    const InteriorMask& m = mask_at(static_cast<int>(state.range(0)));
    std::vector<Eigen::Vector3d> points, normals;
    const auto& d = m.geom.dims;
    for (int k = 0, seen = 0; k < d[2]; ++k)
        for (int j = 0; j < d[1]; ++j)
            for (int i = 0; i < d[0]; ++i)
                if (m.at(i, j, k) && seen++ % 50 == 0) {
                    const double z = 1.0 - 2.0 * (static_cast<double>(points.size() % 997) + 0.5) / 997.0;
                    const double phi = static_cast<double>(points.size()) * std::numbers::pi * (3.0 - std::sqrt(5.0));
                    points.emplace_back(i + 0.25, j + 0.25, k + 0.25);
                    normals.emplace_back(std::sqrt(1 - z * z) * std::cos(phi), std::sqrt(1 - z * z) * std::sin(phi), z);
                }
    for (auto _ : state) {
        double sum = 0.0;
        for (std::size_t q = 0; q < points.size(); ++q) sum += cross_section_area(m, points[q], normals[q]);
        benchmark::DoNotOptimize(sum);
    }
    state.counters["sections"] = static_cast<double>(points.size());
}

}  // namespace

BENCHMARK(BM_Voxelize)->Arg(96)->Arg(128)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VoxelTopology)->Arg(96)->Arg(128)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_InteriorDistance)->Arg(96)->Arg(128)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_InteriorDistanceOpenVdb)->Arg(96)->Arg(128)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CrossSections)->Arg(96)->Arg(128)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
