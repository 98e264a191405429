#include "analytic_mask.hpp"
#include "voxel/detail/distance.hpp"
#include "voxel/distance.hpp"
#include "voxel/shapes.hpp"
#include "voxel/voxelize.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

using namespace skelseg;
using skelseg::test::analytic_mask;

namespace {

// Every interior voxel's distance equal, float for float, to OpenVDB's fogToSdf.
void expect_same_as_openvdb(const InteriorMask& m) {
    const std::vector<float> dense = interior_distance(m), vdb = detail::interior_distance_openvdb(m);
    ASSERT_EQ(dense.size(), vdb.size());
    std::size_t differ = 0;
    for (std::size_t v = 0; v < dense.size(); ++v) differ += dense[v] != vdb[v];
    EXPECT_EQ(differ, 0u) << "of " << m.count << " interior voxels";
}

}  // namespace

TEST(InteriorDistance, SameFloatsAsOpenVdbOnShapes) {
    for (const char* name : {"torus", "cup", "quadruped", "duo-spheres"}) {
        SCOPED_TRACE(name);
        VoxelizeOptions vo;
        vo.resolution = 80;
        expect_same_as_openvdb(voxelize(soup_of(make_shape(name).mesh), vo).mask);
    }
}

TEST(InteriorDistance, SameFloatsAsOpenVdbOnRandomBlobsTouchingTheBorder) {
    // Unions of random balls, some cut by the grid's faces (beyond them is outside).
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> pos(0.0, 30.0), rad(1.0, 9.0);
    for (int trial = 0; trial < 8; ++trial) {
        SCOPED_TRACE(trial);
        std::vector<std::array<double, 4>> balls(5);
        for (auto& b : balls) b = {pos(rng), pos(rng), pos(rng), rad(rng)};
        expect_same_as_openvdb(analytic_mask({31, 27, 30}, [&](double x, double y, double z) {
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
    // In voxels, the same at any voxel size: with a power of two the world-unit arithmetic scales
    // exactly. (OpenVDB's sweep takes neighbours 1000 world units or more away as unknown, so in a
    // mesh measured in millimetres its distances stopped growing past a metre.)
    auto ball = [](double voxel_size) {
        auto m = analytic_mask({40, 40, 40},
                               [](double x, double y, double z) { return std::hypot(x - 20, y - 20, z - 20) < 15; });
        m.geom.voxel_size = voxel_size;
        return m;
    };
    const auto unit = interior_distance(ball(1.0));
    EXPECT_EQ(interior_distance(ball(1024.0)), unit);
    EXPECT_EQ(interior_distance(ball(1.0 / 1024.0)), unit);
    EXPECT_GT(*std::max_element(unit.begin(), unit.end()), 13.0f);  // the centre, 14.5 from the iso-surface
}
