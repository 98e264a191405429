#include "analytic_mask.hpp"
#include "voxel/detail/section.hpp"
#include "voxel/section.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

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
    EXPECT_NEAR(cross_section_area(m, {24, c, c}, {std::cos(tilt), std::sin(tilt), 0}), want / std::cos(tilt),
                0.06 * want);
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

TEST(CrossSection, ScanlineFloodCountsTheCellsOfACellByCellFlood) {
    // Noise (ragged pieces, holes, pieces that touch the grid's border) and perforated shells
    // (sections that are rings and arcs), cut by planes of any direction through any voxel.
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> unit(0.0, 1.0), dir(-1.0, 1.0);
    std::size_t nonempty = 0, large = 0;
    for (int trial = 0; trial < 24; ++trial) {
        SCOPED_TRACE(trial);
        const std::array<int, 3> dims{14 + trial % 9, 12 + trial % 7, 16 + trial % 5};
        const double density = 0.45 + 0.05 * (trial % 6);
        std::bernoulli_distribution noise(density), hole(0.03);
        const double cx = dims[0] / 2.0, cy = dims[1] / 2.0, cz = dims[2] / 2.0;
        const auto m = analytic_mask(dims, [&](double x, double y, double z) {
            if (trial % 2 == 0) return noise(rng);
            const double r = std::hypot(x - cx, y - cy, z - cz);
            return ((r > 2.5 && r < 5.0) || r > 6.5) && !hole(rng);
        });
        for (int q = 0; q < 80; ++q) {
            const Eigen::Vector3d p(unit(rng) * (dims[0] - 1), unit(rng) * (dims[1] - 1), unit(rng) * (dims[2] - 1));
            Eigen::Vector3d n(dir(rng), dir(rng), dir(rng));
            if (q % 8 == 0) n = Eigen::Vector3d::Unit(q % 3);  // axis planes: samples at exact halves
            if (n.norm() < 1e-3) continue;
            const double want = detail::cross_section_area_reference(m, p, n);
            ASSERT_EQ(cross_section_area(m, p, n), want) << p.transpose() << " / " << n.transpose();
            nonempty += want > 0.0;
            large += want > 50.0;
        }
    }
    EXPECT_GT(nonempty, 800u);
    EXPECT_GT(large, 100u);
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

TEST(CrossSection, MinorSpreadIsHalfADiscsRadiusAndAStripsThicknessOverRootTwelve) {
    const int n = 48;
    const double c = 0.5 * (n - 1);
    const InteriorMask disc = cylinder(n, 10.0, 4, 43);
    EXPECT_NEAR(section_minor_spread(disc, {24, c, c}, {1, 0, 0}), 5.0, 0.3);
    // A cylinder of radius 6 with a wall 3 thick through its axis, 40 wide, along x: the section
    // across x is the disc and the strip; its narrower spread stays below the disc's own, while
    // a plane along the wall sees it spread both ways.
    const InteriorMask winged = analytic_mask({n, n, n}, [=](double x, double y, double z) {
        const bool along = x >= 4 && x <= 43;
        return along &&
               ((y - c) * (y - c) + (z - c) * (z - c) <= 36.0 || (std::abs(z - c) <= 1.5 && std::abs(y - c) <= 20));
    });
    const double tube = section_minor_spread(cylinder(n, 6.0, 4, 43), {24, c, c}, {1, 0, 0});
    EXPECT_NEAR(tube, 3.0, 0.3);
    EXPECT_LT(section_minor_spread(winged, {24, c, c}, {1, 0, 0}), tube);
    EXPECT_GT(section_minor_spread(winged, {24, c, c}, {0, 0, 1}), 3.0 * tube);
    const InteriorMask strip = analytic_mask({n, n, n}, [=](double x, double y, double z) {
        return x >= 4 && x <= 43 && std::abs(z - c) <= 2.0 && std::abs(y - c) <= 20;
    });
    // |z − 23.5| ≤ 2 holds four rows of voxel centres: a strip 4 thick.
    EXPECT_NEAR(section_minor_spread(strip, {24, c, c}, {1, 0, 0}), 4.0 / std::sqrt(12.0), 0.1);
    EXPECT_EQ(section_minor_spread(disc, {1, 1, 1}, {1, 0, 0}), 0.0);
}
