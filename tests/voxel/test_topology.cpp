#include "analytic_mask.hpp"
#include "voxel/shapes.hpp"
#include "voxel/topology.hpp"
#include "voxel/voxelize.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace skelseg;
using skelseg::test::analytic_mask;

namespace {

double torus_sdf(double x, double y, double z, double cx, double big, double r) {
    return std::hypot(std::hypot(x - cx, y) - big, z) - r;
}

}  // namespace

TEST(VoxelTopology, BallIsOneComponentOfGenusZero) {
    const auto m = analytic_mask({40, 40, 40},
                                 [](double x, double y, double z) { return std::hypot(x - 20, y - 20, z - 20) < 12; });
    const VoxelTopology t = voxel_topology(m);
    ASSERT_EQ(t.components.size(), 1u);
    EXPECT_EQ(t.components[0].voxels, m.count);
    EXPECT_EQ(t.components[0].euler, 1);
    EXPECT_EQ(t.components[0].cavities, 0);
    EXPECT_EQ(t.components[0].genus, 0);
}

TEST(VoxelTopology, TorusHasGenusOne) {
    const auto m = analytic_mask(
        {60, 60, 24}, [](double x, double y, double z) { return torus_sdf(x - 30, y - 30, z - 12, 0, 18, 6) < 0; });
    const VoxelTopology t = voxel_topology(m);
    ASSERT_EQ(t.components.size(), 1u);
    EXPECT_EQ(t.components[0].euler, 0);
    EXPECT_EQ(t.components[0].genus, 1);
}

TEST(VoxelTopology, FusedToriHaveGenusTwo) {
    const auto m = analytic_mask({100, 60, 24}, [](double x, double y, double z) {
        return torus_sdf(x, y - 30, z - 12, 30, 16, 6) < 0 || torus_sdf(x, y - 30, z - 12, 68, 16, 6) < 0;
    });
    const VoxelTopology t = voxel_topology(m);
    ASSERT_EQ(t.components.size(), 1u);
    EXPECT_EQ(t.components[0].genus, 2);
}

TEST(VoxelTopology, HollowBallHasACavityAndGenusZero) {
    // A shell with a ball floating in its cavity: the cavity is the shell's, not the ball's.
    const auto m = analytic_mask({50, 50, 50}, [](double x, double y, double z) {
        const double r = std::hypot(x - 25, y - 25, z - 25);
        return (r > 14 && r < 20) || r < 6;
    });
    const VoxelTopology t = voxel_topology(m);
    ASSERT_EQ(t.components.size(), 2u);
    // Components in order of their first voxel: the shell comes first.
    EXPECT_EQ(t.components[0].cavities, 1);
    EXPECT_EQ(t.components[0].euler, 2);
    EXPECT_EQ(t.components[0].genus, 0);
    EXPECT_EQ(t.components[1].cavities, 0);
    EXPECT_EQ(t.components[1].genus, 0);
}

TEST(VoxelTopology, DiagonalContactsDoNotJoinComponents) {
    // Two voxels meeting along an edge only are two 6-connected components.
    const auto m = analytic_mask(
        {6, 6, 6}, [](double x, double y, double z) { return z == 2 && ((x == 2 && y == 2) || (x == 3 && y == 3)); });
    const VoxelTopology t = voxel_topology(m);
    EXPECT_EQ(t.components.size(), 2u);
    EXPECT_EQ(t.component_at(m.geom, {2.2, 2.1, 2.0}), 0);
    EXPECT_EQ(t.component_at(m.geom, {3.0, 3.0, 2.0}), 1);
    EXPECT_EQ(t.component_at(m.geom, {0.0, 0.0, 0.0}), -1);
}

TEST(VoxelTopology, ShapesHaveTheirConstructionsGenus) {
    for (const char* name : {"torus", "double-torus", "cup", "bowl", "quadruped"}) {
        SCOPED_TRACE(name);
        const ShapeResult s = make_shape(name);
        VoxelizeOptions vo;
        vo.resolution = 96;
        const VoxelTopology t = voxel_topology(voxelize(soup_of(s.mesh), vo).mask);
        ASSERT_EQ(t.components.size(), 1u);
        EXPECT_EQ(t.components[0].genus, s.expected_genus);
    }
}
