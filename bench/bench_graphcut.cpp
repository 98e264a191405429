// The mesh-side work of a cut: principal curvatures and the edge weights.
// Run: build/release/bench/bench_graphcut
#include "core/data_path.hpp"
#include "core/mesh_io.hpp"
#include "graphcut/curvature.hpp"
#include "graphcut/weights.hpp"

#include <benchmark/benchmark.h>

#include <optional>

using namespace skelseg;

namespace {

// The shared data's mesh `name`; none (and the benchmark skipped) without the data.
std::optional<LoadedMesh> mesh_or_skip(benchmark::State& state, const char* name) {
    const auto dir = data_dir();
    if (!dir) {
        state.SkipWithError("shared data not found (set SKELSEG_DATA)");
        return std::nullopt;
    }
    return load_mesh(*dir / "meshes" / name);
}

void BM_PrincipalCurvatures(benchmark::State& state, const char* name) {
    const auto mesh = mesh_or_skip(state, name);
    if (!mesh) return;
    const LoadedMesh& loaded = *mesh;
    for (auto _ : state) benchmark::DoNotOptimize(principal_curvatures(loaded.mesh.tri));
    state.counters["vertices"] = static_cast<double>(loaded.mesh.tri.n_vertices());
}

// The Reciprocal-Melax weight of every edge (the segmentation's default).
void BM_EdgeWeightsRM(benchmark::State& state, const char* name) {
    const auto mesh = mesh_or_skip(state, name);
    if (!mesh) return;
    const LoadedMesh& loaded = *mesh;
    for (auto _ : state) benchmark::DoNotOptimize(edge_weights(loaded.mesh.tri, EdgeWeight::RM, {}));
    state.counters["edges"] = static_cast<double>(loaded.mesh.tri.n_edges());
}

}  // namespace

BENCHMARK_CAPTURE(BM_PrincipalCurvatures, armadillo_15k, "armadillo_15k.obj")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PrincipalCurvatures, horse_48k, "horse_48k.ply")->Unit(benchmark::kMillisecond);

BENCHMARK_CAPTURE(BM_EdgeWeightsRM, armadillo_15k, "armadillo_15k.obj")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_EdgeWeightsRM, horse_48k, "horse_48k.ply")->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
