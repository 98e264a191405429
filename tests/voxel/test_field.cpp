#include "analytic_mask.hpp"
#include "core/errors.hpp"
#include "core/mesh_io.hpp"
#include "test_support.hpp"
#include "voxel/field.hpp"
#include "voxel/shapes.hpp"
#include "voxel/voxelize.hpp"

#include <tbb/global_control.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>

using namespace skelseg;

namespace {

InteriorMask analytic_mask(int n, const std::function<bool(double, double, double)>& inside) {
    return skelseg::test::analytic_mask({n, n, n}, inside);
}

struct Agreement {
    double p999 = 0.0;  // 99.9th percentile of the angle, degrees
    double max = 0.0;
};

Agreement compare(const ForceField& a, const ForceField& b) {
    std::vector<double> angles;
    for (std::size_t v = 0; v < a.force.size(); ++v)
        if (a.interior[v]) angles.push_back(angle_degrees(a.force[v], b.force[v]));
    std::sort(angles.begin(), angles.end());
    Agreement r;
    if (angles.empty()) return r;
    r.max = angles[angles.size() - 1];
    r.p999 = angles[static_cast<std::size_t>(0.999 * static_cast<double>(angles.size() - 1))];
    return r;
}

void expect_methods_agree(const InteriorMask& mask, const std::string& what) {
    FieldOptions o;
    o.method = FieldMethod::Direct;
    const ForceField direct = compute_field(mask, o);
    o.method = FieldMethod::Fft;
    const ForceField fft = compute_field(mask, o);
    ASSERT_EQ(direct.charge_voxels, fft.charge_voxels);
    const Agreement agree = compare(direct, fft);
    EXPECT_LT(agree.p999, 0.5) << what;
    EXPECT_LT(agree.max, 2.0) << what;
    ::testing::Test::RecordProperty(what + "_max_angle", std::to_string(agree.max));
    std::printf("%s: fft vs direct, 99.9%% of angles below %.2e deg, max %.2e deg\n", what.c_str(), agree.p999,
                agree.max);
}

VoxelizeOptions at(int resolution) {
    VoxelizeOptions o;
    o.resolution = resolution;
    o.padding = 4;
    return o;
}

}  // namespace

TEST(Field, FftAgreesWithDirectOnEveryShapeAt64) {
    for (const auto& name : shape_names()) {
        SCOPED_TRACE(name);
        const ShapeResult s = make_shape(name);
        expect_methods_agree(voxelize(soup_of(s.mesh), at(64)).mask, name);
    }
}

TEST(Field, FftAgreesWithDirectOnArmadilloAt64) {
    SKELSEG_REQUIRE_DATA(data);
    expect_methods_agree(voxelize(read_soup(data / "meshes/armadillo_15k.obj"), at(64)).mask, "armadillo");
}

TEST(Field, SphereForcePointsToTheCentre) {
    // Charges are voxel centres on the sphere's staircase, and with m = 6 the nearest charges
    // dominate, so off the symmetry axes the force deviates from the radius by a few degrees
    // (measured: median 2.4°, 90% below 5.8°, up to ~20° in the outer two layers). On the axes
    // through the centre the voxel sphere is mirror-symmetric and the force is exactly radial.
    const double c = 24.0, r = 20.0;
    const InteriorMask mask = analytic_mask(49, [&](double x, double y, double z) {
        return (x - c) * (x - c) + (y - c) * (y - c) + (z - c) * (z - c) < r * r;
    });
    for (FieldMethod method : {FieldMethod::Direct, FieldMethod::Fft}) {
        SCOPED_TRACE(to_string(method));
        FieldOptions o;
        o.method = method;
        const ForceField f = compute_field(mask, o);
        double axis_worst = 0.0, deep_worst = 0.0;
        std::vector<double> all, deep;
        for (std::size_t v = 0; v < f.force.size(); ++v) {
            if (!mask.inside[v]) continue;
            const auto [i, j, k] = mask.geom.coords(v);
            const Eigen::Vector3f to_centre(static_cast<float>(c - i), static_cast<float>(c - j),
                                            static_cast<float>(c - k));
            if (to_centre.norm() < 1.5f) continue;  // the centre voxel and its neighbours
            const double angle = angle_degrees(f.force[v], to_centre);
            const int off_axis = (i != 24) + (j != 24) + (k != 24);
            if (off_axis == 1) axis_worst = std::max(axis_worst, angle);
            all.push_back(angle);
            if (r - to_centre.norm() >= 4.0) {
                deep.push_back(angle);
                deep_worst = std::max(deep_worst, angle);
            }
        }
        std::sort(all.begin(), all.end());
        std::sort(deep.begin(), deep.end());
        EXPECT_LT(axis_worst, 1e-3);
        EXPECT_LT(all[all.size() / 2], 3.0);
        EXPECT_LT(deep[deep.size() * 9 / 10], 3.5);
        EXPECT_LT(deep_worst, 5.0);
        // The field converges on the centre: a sink.
        EXPECT_LT(f.divergence[mask.geom.index(24, 24, 25)], 0.0f);
    }
}

TEST(Field, CapsuleForceHasNoAxialComponentOnTheMidPlane) {
    // Capsule along x from x = 12 to x = 44 (mid plane x = 28), radius 8.
    const InteriorMask mask = analytic_mask(57, [](double x, double y, double z) {
        const double t = std::clamp(x, 12.0, 44.0);
        return (x - t) * (x - t) + (y - 28) * (y - 28) + (z - 28) * (z - 28) < 64.0;
    });
    for (FieldMethod method : {FieldMethod::Direct, FieldMethod::Fft}) {
        FieldOptions o;
        o.method = method;
        const ForceField f = compute_field(mask, o);
        double worst = 0.0;
        for (int k = 0; k < 57; ++k)
            for (int j = 0; j < 57; ++j)
                if (mask.at(28, j, k))
                    worst = std::max(worst, std::fabs(static_cast<double>(f.force[mask.geom.index(28, j, k)].x())));
        EXPECT_LT(worst, 1e-6) << to_string(method);
    }
}

// Both sums are the same bits at any thread count: the direct sum adds each target's charges in
// order, and FFTW's plans for one thread or several (a plan splits its loops into as many jobs as
// the arena has threads: a run's `--jobs`) compute each transform alike, their jobs run as TBB
// tasks.
TEST(Field, DirectAndFftAreBitIdenticalAtAnyThreadCount) {
    const ShapeResult s = make_shape("quadruped");
    const InteriorMask mask = voxelize(soup_of(s.mesh), at(48)).mask;
    auto run = [&](int threads, FieldMethod method) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
        FieldOptions o;
        o.method = method;
        return compute_field(mask, o);
    };
    const ForceField d1 = run(1, FieldMethod::Direct), d2 = run(2, FieldMethod::Direct);
    EXPECT_EQ(d1.force, d2.force);
    EXPECT_EQ(d1.divergence, d2.divergence);
    const ForceField f1 = run(1, FieldMethod::Fft), f2 = run(2, FieldMethod::Fft);
    EXPECT_EQ(f1.force, f2.force);
    EXPECT_EQ(f1.divergence, f2.divergence);
    FieldOptions o;
    o.method = FieldMethod::Fft;
    for (const int concurrency : {1, 3}) {
        ForceField in_arena;
        tbb::task_arena(concurrency).execute([&] { in_arena = compute_field(mask, o); });
        EXPECT_EQ(in_arena.force, f2.force) << concurrency;
        EXPECT_EQ(in_arena.divergence, f2.divergence) << concurrency;
    }
}

// The transforms' plans are made once per shape and kept for the process, then run on other
// buffers, also at the same time: a field from kept plans is, bit for bit, the field its first
// run computed.
TEST(Field, FftFromKeptPlansIsTheFirstRunsField) {
    const InteriorMask a = voxelize(soup_of(make_shape("quadruped").mesh), at(41)).mask;
    const InteriorMask b = voxelize(soup_of(make_shape("dumbbell").mesh), at(53)).mask;
    FieldOptions o;
    o.method = FieldMethod::Fft;
    const ForceField first = compute_field(a, o);
    const ForceField other = compute_field(b, o);
    const ForceField again = compute_field(a, o), other_again = compute_field(b, o);
    EXPECT_EQ(first.method, FieldMethod::Fft);
    EXPECT_EQ(first.force, again.force);
    EXPECT_EQ(first.divergence, again.divergence);
    EXPECT_EQ(other.force, other_again.force);
    ForceField together1, together2;
    tbb::parallel_invoke([&] { together1 = compute_field(a, o); }, [&] { together2 = compute_field(a, o); });
    EXPECT_EQ(first.force, together1.force);
    EXPECT_EQ(first.force, together2.force);
}

TEST(Field, AutoTakesTheDirectSumOnSmallGridsAndTheFftOnLargeOnes) {
    // The quadruped at 32: 1.6k interior voxels × 1.1k charges, far below 64 × its 0.2M padded
    // transform voxels; at 96: 44k × 9.9k against 64 × 2.5M.
    const ShapeResult s = make_shape("quadruped");
    for (const auto& [resolution, expected] : {std::pair{32, FieldMethod::Direct}, std::pair{96, FieldMethod::Fft}}) {
        SCOPED_TRACE(resolution);
        const InteriorMask mask = voxelize(soup_of(s.mesh), at(resolution)).mask;
        const ForceField automatic = compute_field(mask);
        EXPECT_EQ(automatic.method, expected);
        EXPECT_EQ(auto_field_method(mask.geom, mask.count, charge_voxels(mask, 1)), expected);
        FieldOptions o;
        o.method = expected;
        const ForceField chosen = compute_field(mask, o);
        EXPECT_EQ(automatic.force, chosen.force);
        EXPECT_EQ(automatic.divergence, chosen.divergence);
    }
}

TEST(Field, RefusesAGridAboveTheMemoryLimit) {
    GridGeometry g;
    g.dims = {1024, 1024, 1024};
    FieldOptions o;
    o.max_memory_gb = 8;
    try {
        check_field_memory(g, g.size(), o);
        FAIL() << "expected a refusal";
    } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("above field.max_memory_gb = 8"), std::string::npos) << e.what();
    }
    g.dims = {64, 64, 64};
    EXPECT_NO_THROW(check_field_memory(g, g.size(), o));
    EXPECT_THROW(compute_field(InteriorMask{}), InputError);
}

TEST(Field, MemoryEstimateGrowsWithTheGrid) {
    GridGeometry g;
    g.dims = {100, 50, 80};
    const auto L = fft_lengths(g);
    EXPECT_EQ(L[0] % 2, 0);
    EXPECT_GE(L[0], 200);
    EXPECT_GE(L[1], 100);
    EXPECT_GE(L[2], 160);
    const std::size_t small = field_memory_estimate(g, 1000, FieldMethod::Fft);
    g.dims = {200, 100, 160};
    EXPECT_GT(field_memory_estimate(g, 1000, FieldMethod::Fft), 7 * small);
}

// A library caller's options are checked against the config's ranges before any work.
TEST(Field, OptionsOutOfRangeAreConfigErrors) {
    EXPECT_NO_THROW(FieldOptions{}.validate());
    for (const auto& bad : {FieldOptions{.order = 0}, FieldOptions{.charge_layers = -1},
                            FieldOptions{.max_memory_gb = 0.0}, FieldOptions{.max_memory_gb = std::nan("")}})
        EXPECT_THROW(bad.validate(), skelseg::ConfigError);
}
