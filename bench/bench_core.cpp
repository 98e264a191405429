// Mesh loading, topology analysis and procedural shapes. Run: build/release/bench/bench_core
#include "core/data_path.hpp"
#include "core/mesh_info.hpp"
#include "core/mesh_io.hpp"
#include "voxel/shapes.hpp"

#include <benchmark/benchmark.h>

using namespace skelseg;

namespace {

std::optional<std::filesystem::path> mesh_path(const char* name) {
    auto dir = data_dir();
    if (!dir) return std::nullopt;
    return *dir / "meshes" / name;
}

void BM_LoadMesh(benchmark::State& state, const char* name) {
    const auto path = mesh_path(name);
    if (!path) {
        state.SkipWithError("shared data not found (set SKELSEG_DATA)");
        return;
    }
    for (auto _ : state) benchmark::DoNotOptimize(load_mesh(*path));
}

void BM_AnalyzeMesh(benchmark::State& state, const char* name) {
    const auto path = mesh_path(name);
    if (!path) {
        state.SkipWithError("shared data not found (set SKELSEG_DATA)");
        return;
    }
    const TriangleSoup soup = read_soup(*path);
    for (auto _ : state) benchmark::DoNotOptimize(analyze_mesh(soup));
}

void BM_MakeShape(benchmark::State& state, const char* name) {
    Config params(shape_schema(name));
    params.set("resolution", static_cast<std::int64_t>(state.range(0)));
    for (auto _ : state) benchmark::DoNotOptimize(make_shape(name, params));
}

}  // namespace

BENCHMARK_CAPTURE(BM_LoadMesh, armadillo_43k_obj, "armadillo_43k.obj")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoadMesh, horse_48k_ply, "horse_48k.ply")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoadMesh, dragon_2_5k_off_repaired, "dragon_2.5k.off")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_AnalyzeMesh, armadillo_43k_obj, "armadillo_43k.obj")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_MakeShape, quadruped, "quadruped")->Arg(64)->Arg(128)->Arg(256)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_MakeShape, duo_spheres, "duo-spheres")->Arg(64)->Arg(128)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
