// The skeleton's rubber band: the band's minimum (detail::shortest_band, damped Newton steps on
// its block-tridiagonal Hessian) on noisy helices, points 0.3 voxels apart, at the default sleeve
// (0.2 voxels), for branch lengths from 40 to 1600 points. The second argument is the jitter in
// tenths of a voxel: 1 is within the sleeve, like a traced branch; 3 is beyond it, which makes
// the sleeve bind at most points (the tests' helices). The counter is the time per point.
// Run: build/release/bench/bench_skeleton
#include "noisy_helix.hpp"
#include "skeleton/detail/smoothing.hpp"
#include "skeleton/smoothing.hpp"

#include <benchmark/benchmark.h>

#include <random>

using namespace skelseg;

namespace {

void BM_ShortestBand(benchmark::State& state) {
    std::mt19937 rng(3);
    const std::vector<Eigen::Vector3d> p =
        test::noisy_helix(static_cast<std::size_t>(state.range(0)), 0.1 * static_cast<double>(state.range(1)), rng);
    for (auto _ : state) benchmark::DoNotOptimize(detail::shortest_band(p, 0.2));
    state.counters["per_point"] = benchmark::Counter(
        static_cast<double>(p.size()), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK(BM_ShortestBand)
    ->ArgsProduct({{40, 200, 400, 1600}, {1, 3}})
    ->ArgNames({"points", "jitter"})
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
