#include "analytic_mask.hpp"
#include "core/errors.hpp"
#include "sweep/sweep.hpp"
#include "voxel/distance.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace skelseg;
using skelseg::test::analytic_mask;

namespace {

// A cylinder of radius r along x through (·, c, c), from x = x0 to x1.
InteriorMask cylinder(int n, double r, double x0, double x1) {
    const double c = 0.5 * (n - 1);
    return analytic_mask({n, n, n}, [=](double x, double y, double z) {
        return x >= x0 && x <= x1 && (y - c) * (y - c) + (z - c) * (z - c) <= r * r;
    });
}

}  // namespace

TEST(CrossSection, CylinderAreaIsPiRSquaredAtAnyTilt) {
    const int n = 48;
    const double r = 10.0, c = 0.5 * (n - 1);
    const InteriorMask m = cylinder(n, r, 4, 43);
    const double want = std::numbers::pi * r * r;
    EXPECT_NEAR(cross_section_area(m, {24, c, c}, {1, 0, 0}), want, 0.05 * want);
    // A plane tilted by 30° cuts an ellipse of area πr²/cos 30°.
    const double tilt = 30.0 * std::numbers::pi / 180.0;
    EXPECT_NEAR(cross_section_area(m, {24, c, c}, {std::cos(tilt), std::sin(tilt), 0}), want / std::cos(tilt), 0.06 * want);
    EXPECT_EQ(cross_section_area(m, {1, 1, 1}, {1, 0, 0}), 0.0);
}

TEST(CrossSection, CountsOnlyThePieceAroundThePoint) {
    // Two parallel cylinders: the plane through one must not count the other.
    const int n = 48;
    const InteriorMask m = analytic_mask({n, n, n}, [](double x, double y, double z) {
        auto in = [&](double cy) { return x >= 4 && x <= 43 && (y - cy) * (y - cy) + (z - 24) * (z - 24) <= 36.0; };
        return in(12) || in(36);
    });
    const double one = std::numbers::pi * 36.0;
    EXPECT_NEAR(cross_section_area(m, {24, 12, 24}, {1, 0, 0}), one, 0.08 * one);
}

TEST(InteriorDistance, BallCentreIsItsRadius) {
    const int n = 41;
    const double r = 15.0;
    const InteriorMask m = analytic_mask({n, n, n}, [=](double x, double y, double z) {
        return (x - 20) * (x - 20) + (y - 20) * (y - 20) + (z - 20) * (z - 20) <= r * r;
    });
    const auto d = interior_distance(m);
    // The surface lies halfway between the last inside and first outside voxel centres, at
    // r + 0.5; fast sweeping is first-order and comes out up to two voxels short at this size.
    EXPECT_NEAR(d[m.geom.index(20, 20, 20)], r + 0.5, 2.0);
    EXPECT_NEAR(d[m.geom.index(30, 20, 20)], r + 0.5 - 10, 1.0);
    EXPECT_GT(d[m.geom.index(20, 20, 20)], d[m.geom.index(25, 20, 20)]);
    EXPECT_EQ(d[m.geom.index(0, 0, 0)], 0.0f);
}

TEST(CrossSection, PlaneThroughTheUprightOfAnLCountsAllOfIt) {
    // An L: upright x ∈ [4, 20], y ∈ [4, 52]; foot x ∈ [4, 44], y ∈ [4, 20]; z ∈ [4, 20].
    const InteriorMask m = analytic_mask({48, 56, 24}, [](double x, double y, double z) {
        const bool zin = z >= 4 && z <= 20;
        return zin && ((x >= 4 && x <= 20 && y >= 4 && y <= 52) || (x >= 4 && x <= 44 && y >= 4 && y <= 20));
    });
    const double foot = 17.0 * 17.0, upright = 49.0 * 17.0;
    EXPECT_NEAR(cross_section_area(m, {30, 12, 12}, {1, 0, 0}), foot, 0.08 * foot);
    EXPECT_NEAR(cross_section_area(m, {18, 12, 12}, {1, 0, 0}), upright, 0.08 * upright);
}

TEST(SectionFootprint, MapsTheConnectedPieceAndTheDistanceToIt) {
    // Two parallel cylinders of radius 6 along x, 24 apart: the footprint of a plane through
    // one holds that disc only; a point above the other disc is far from it.
    const int n = 48;
    const InteriorMask m = analytic_mask({n, n, n}, [](double x, double y, double z) {
        auto in = [&](double cy) { return x >= 4 && x <= 43 && (y - cy) * (y - cy) + (z - 24) * (z - 24) <= 36.0; };
        return in(12) || in(36);
    });
    const SectionFootprint f = section_footprint(m, {24, 12, 24}, {1, 0, 0}, 4.0);
    EXPECT_EQ(f.distance_to({24, 12, 24}), 0.0);
    EXPECT_EQ(f.distance_to({30, 12, 24}), 0.0);  // off the plane: its projection counts
    // The disc's rim is about 6 from the axis; 9 from it lies about 3 off the piece.
    EXPECT_NEAR(f.distance_to({24, 21, 24}), 3.0, 1.0);
    EXPECT_NEAR(f.distance_to({24, 12, 33}), 3.0, 1.0);
    EXPECT_GT(f.distance_to({24, 36, 24}), 4.0);  // the other cylinder: beyond the margin
    EXPECT_GT(section_footprint(m, {1, 1, 1}, {1, 0, 0}, 4.0).distance_to({1, 1, 1}), 1e10);  // outside: empty
}

TEST(Sweep, SamplesOnASheetAreNotSwept) {
    // A branch of 20 voxels over a plate 60 × 60 × 4 (its sections are strips 60 long: on a
    // sheet), and the same branch along a bar 4 × 4 thick (discs: swept).
    for (const bool plate : {true, false}) {
        SCOPED_TRACE(plate ? "plate" : "bar");
        const auto m = analytic_mask({64, 64, 12}, [&](double x, double y, double z) {
            return x >= 2 && x <= 61 && std::abs(z - 6) <= 2 && (plate ? y >= 2 && y <= 61 : std::abs(y - 32) <= 2);
        });
        const InteriorVolume volume = interior_volume(m);
        SkeletonGraph g;
        for (int i = 0; i <= 20; ++i) {
            g.points.emplace_back(22 + i, 32, 6);
            g.critical_point.push_back(-1);
            if (i) g.edges.emplace_back(i - 1, i);
        }
        const SkeletonAnalysis a = analyze_skeleton(g);
        const BranchProfile prof = sweep_branch(volume, g, a, 0, SweepOptions{});
        std::size_t swept = 0;
        for (auto s : prof.swept) swept += s;
        if (plate) {
            EXPECT_EQ(swept, 0u);
            EXPECT_TRUE(prof.candidates.empty());
        } else {
            EXPECT_GT(swept, prof.swept.size() / 2);
        }
        SweepOptions all;
        all.sheet_aspect = 0;
        std::size_t swept_all = 0;
        for (auto s : sweep_branch(volume, g, a, 0, all).swept) swept_all += s;
        EXPECT_GT(swept_all, prof.swept.size() / 2);
    }
}

// A spacing of 0 resampled a branch forever; options from the library are checked against the
// config's ranges (sweep_branch calls validate).
TEST(SweepOptions, OutOfRangeFieldsAreConfigErrors) {
    EXPECT_NO_THROW(SweepOptions{}.validate());
    EXPECT_THROW(SweepOptions{.spacing = 0}.validate(), skelseg::ConfigError);
    EXPECT_THROW(SweepOptions{.trough = 0.5}.validate(), skelseg::ConfigError);
    EXPECT_THROW(SweepOptions{.tangent_window = 0}.validate(), skelseg::ConfigError);
    EXPECT_THROW(SweepOptions{.cap_scale = INFINITY}.validate(), skelseg::ConfigError);
}
