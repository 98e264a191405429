#include "analytic_mask.hpp"
#include "voxel/detail/distance.hpp"
#include "voxel/distance.hpp"
#include "voxel/shapes.hpp"
#include "voxel/volume.hpp"
#include "voxel/voxelize.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

using namespace skelseg;
using skelseg::test::analytic_mask;

namespace {

// Every interior voxel's distance within rounding of OpenVDB's fogToSdf (the same scheme in
// world-unit floats, another sweep order and another form of the quadratic's root): 2e-5 of the
// distance, far under kDistanceTolerance for the distances met here.
void expect_near_openvdb(const InteriorMask& m) {
    const std::vector<float> ours = interior_distance(m), vdb = detail::interior_distance_openvdb(m);
    ASSERT_EQ(ours.size(), vdb.size());
    std::size_t far = 0;
    for (std::size_t v = 0; v < ours.size(); ++v)
        far += std::abs(ours[v] - vdb[v]) > 2e-5 * std::max(1.0f, vdb[v]) || (ours[v] > 0) != (vdb[v] > 0);
    EXPECT_EQ(far, 0u) << "of " << m.count << " interior voxels";
}

}  // namespace

TEST(InteriorDistance, NearOpenVdbOnShapes) {
    for (const char* name : {"torus", "cup", "quadruped", "duo-spheres"}) {
        SCOPED_TRACE(name);
        VoxelizeOptions vo;
        vo.resolution = 80;
        expect_near_openvdb(voxelize(soup_of(make_shape(name).mesh), vo).mask);
    }
}

TEST(InteriorDistance, NearOpenVdbOnRandomBlobsTouchingTheBorder) {
    // Unions of random balls, some cut by the grid's faces (beyond them is outside).
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> pos(0.0, 30.0), rad(1.0, 9.0);
    for (int trial = 0; trial < 8; ++trial) {
        SCOPED_TRACE(trial);
        std::vector<std::array<double, 4>> balls(5);
        for (auto& b : balls) b = {pos(rng), pos(rng), pos(rng), rad(rng)};
        expect_near_openvdb(analytic_mask({31, 27, 30}, [&](double x, double y, double z) {
            for (const auto& b : balls)
                if (std::hypot(x - b[0], y - b[1], z - b[2]) < b[3]) return true;
            return false;
        }));
    }
}

TEST(InteriorDistance, SlabIsHalfAVoxelPlusTheStepsToItsFace) {
    // A slab 9 voxels thick and 36 wide: away from its sides the iso-surface is half a voxel
    // beyond the outer centres, so the centres lie 0.5, 1.5, ..., 4.5 from it.
    const auto m = analytic_mask({40, 40, 13}, [](double x, double y, double z) {
        return x >= 2 && x <= 37 && y >= 2 && y <= 37 && z >= 2 && z <= 10;
    });
    const auto d = interior_distance(m);
    for (int z = 2; z <= 10; ++z)
        EXPECT_FLOAT_EQ(d[m.geom.index(20, 20, z)], 0.5f + static_cast<float>(std::min(z - 2, 10 - z)));
    EXPECT_EQ(d[m.geom.index(6, 6, 1)], 0.0f);
}

TEST(InteriorDistance, DoesNotDependOnTheVoxelSize) {
    // In voxels, the same floats at any voxel size (the sweep works in voxel units). (OpenVDB's
    // sweep takes neighbours 1000 world units or more away as unknown, so in a mesh measured in
    // millimetres its distances stopped growing past a metre.)
    auto ball = [](double voxel_size) {
        auto m = analytic_mask({40, 40, 40},
                               [](double x, double y, double z) { return std::hypot(x - 20, y - 20, z - 20) < 15; });
        m.geom.voxel_size = voxel_size;
        return m;
    };
    const auto unit = interior_distance(ball(1.0));
    EXPECT_EQ(interior_distance(ball(1024.0)), unit);
    EXPECT_EQ(interior_distance(ball(1.0 / 1024.0)), unit);
    EXPECT_EQ(interior_distance(ball(0.3)), unit);
    EXPECT_GT(*std::max_element(unit.begin(), unit.end()), 13.0f);  // the centre, 14.5 from the iso-surface
}

// The medial radius reads the largest inscribed ball touching the surface: half the thickness on
// a slab, the radius on a ball. Voxel size 1, surfaces halfway between inside and outside centres.
TEST(MedialRadius, HalfTheThicknessOnASheetTheRadiusOnABall) {
    // A slab 6 voxels thick (z in 10..15) and a ball of radius 12 centred at (20, 20, 40), apart.
    const InteriorMask m = analytic_mask({41, 41, 60}, [](double x, double y, double z) {
        const bool slab = x >= 4 && x <= 36 && y >= 4 && y <= 36 && z >= 10 && z <= 15;
        const bool ball = std::hypot(x - 20, y - 20, z - 40) <= 12.0;
        return slab || ball;
    });
    const InteriorVolume v = interior_volume(m);
    const std::vector<Eigen::Vector3d> points{{20, 20, 15.5}, {20, 20, 9.5}, {32.3, 20, 40}, {20, 7.7, 40}};
    const std::vector<Eigen::Vector3d> inward{{0, 0, -1}, {0, 0, 1}, {-1, 0, 0}, {0, 1, 0}};
    const std::vector<double> r = medial_radius(v, points, inward);
    ASSERT_EQ(r.size(), 4u);
    EXPECT_NEAR(r[0], 3.0, 0.5);
    EXPECT_NEAR(r[1], 3.0, 0.5);
    // The fast-sweeping distances run about 10% under the true ones 12 voxels deep (10.8 at the
    // centre): the radius as they give it.
    for (std::size_t q : {2u, 3u}) {
        EXPECT_GT(r[q], 0.85 * 12.0);
        EXPECT_LT(r[q], 12.5);
    }
    // A point outside pointing away never enters: 0. One normal per point.
    EXPECT_EQ(medial_radius(v, {{20, 20, 59}}, {{0, 0, 1}})[0], 0.0);
    EXPECT_THROW(medial_radius(v, points, {}), std::invalid_argument);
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

TEST(InteriorDistance, InterpolatedBetweenCentresAndExactAtThem) {
    // The slab of SlabIsHalfAVoxelPlusTheStepsToItsFace: 0.5, 1.5, ... from its faces, so linear
    // between centres across it; beyond the grid the corners count 0.
    const auto m = analytic_mask({40, 40, 13}, [](double x, double y, double z) {
        return x >= 2 && x <= 37 && y >= 2 && y <= 37 && z >= 2 && z <= 10;
    });
    const auto d = interior_distance(m);
    EXPECT_DOUBLE_EQ(interpolated_distance(m.geom, d, {20, 20, 4}), 2.5);
    EXPECT_NEAR(interpolated_distance(m.geom, d, {20, 20, 4.25}), 2.75, 1e-6);
    EXPECT_NEAR(interpolated_distance(m.geom, d, {20.5, 19.5, 6.5}), 4.0, 1e-6);  // the middle 4.5 and 3.5
    EXPECT_NEAR(interpolated_distance(m.geom, d, {20, 20, 1.5}), 0.25, 1e-6);     // half of the outer 0.5
    EXPECT_NEAR(interpolated_distance(m.geom, d, {20, 20, -0.5}), 0.0, 1e-12);
    EXPECT_NEAR(distance_at(m.geom, d, {20, 20, 4.25}), 2.5, 1e-6);  // the nearest centre's
}
