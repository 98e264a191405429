// The mesh-side work of a cut: principal curvatures and the edge weights.
// Run: build/release/bench/bench_graphcut
#include "core/data_path.hpp"
#include "core/mesh_io.hpp"
#include "graphcut/curvature.hpp"

#include <benchmark/benchmark.h>

using namespace skelseg;

namespace {

void BM_PrincipalCurvatures(benchmark::State& state, const char* name) {
    const auto dir = data_dir();
    if (!dir) {
        state.SkipWithError("shared data not found (set SKELSEG_DATA)");
        return;
    }
    const LoadedMesh loaded = load_mesh(*dir / "meshes" / name);
    for (auto _ : state) benchmark::DoNotOptimize(principal_curvatures(loaded.mesh.tri));
    state.counters["vertices"] = static_cast<double>(loaded.mesh.tri.n_vertices());
}

}  // namespace

BENCHMARK_CAPTURE(BM_PrincipalCurvatures, armadillo_15k, "armadillo_15k.obj")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PrincipalCurvatures, horse_48k, "horse_48k.ply")->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
