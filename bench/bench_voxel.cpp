// The voxel stage's parts on armadillo_15k: voxelize (all of it), the voxel topology and the
// interior distance of its mask. Run: build/release/bench/bench_voxel
#include "core/data_path.hpp"
#include "core/mesh_io.hpp"
#include "voxel/distance.hpp"
#include "voxel/topology.hpp"
#include "voxel/voxelize.hpp"

#include <benchmark/benchmark.h>

#include <map>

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
    for (auto _ : state) benchmark::DoNotOptimize(interior_distance_openvdb(m));
}

}  // namespace

BENCHMARK(BM_Voxelize)->Arg(96)->Arg(128)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VoxelTopology)->Arg(96)->Arg(128)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_InteriorDistance)->Arg(96)->Arg(128)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_InteriorDistanceOpenVdb)->Arg(96)->Arg(128)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
