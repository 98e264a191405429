#include "analytic_mask.hpp"
#include "voxel/shapes.hpp"
#include "voxel/topology.hpp"
#include "voxel/voxelize.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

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

namespace {

// The definition, voxel by voxel: 6-connected interior components by BFS in storage order, χ by
// counting each cell at its lowest corner, cavities by flooding the background over all 26
// neighbours; a cavity touching several components goes to the smallest whose box holds it.
VoxelTopology reference_topology(const InteriorMask& m) {
    const GridGeometry& g = m.geom;
    auto in = [&](int i, int j, int k) { return g.contains(i, j, k) && m.inside[g.index(i, j, k)] != 0; };
    VoxelTopology t;
    t.label.assign(g.size(), -1);
    std::vector<std::array<int, 6>> boxes;
    for (std::size_t s = 0; s < g.size(); ++s) {
        if (!m.inside[s] || t.label[s] >= 0) continue;
        const int id = static_cast<int>(t.components.size());
        t.components.emplace_back();
        std::array<int, 6> box{1 << 30, 1 << 30, 1 << 30, -1, -1, -1};
        std::vector<std::size_t> queue{s};
        t.label[s] = id;
        for (std::size_t h = 0; h < queue.size(); ++h) {
            const auto c = g.coords(queue[h]);
            for (int a = 0; a < 3; ++a) {
                box[a] = std::min(box[a], c[a]);
                box[a + 3] = std::max(box[a + 3], c[a]);
            }
            for (const auto& d : kFaceNeighbours) {
                const int i = c[0] + d[0], j = c[1] + d[1], k = c[2] + d[2];
                if (!in(i, j, k) || t.label[g.index(i, j, k)] >= 0) continue;
                t.label[g.index(i, j, k)] = id;
                queue.push_back(g.index(i, j, k));
            }
        }
        t.components.back().voxels = queue.size();
        boxes.push_back(box);
    }
    for (int k = 0; k < g.dims[2]; ++k)
        for (int j = 0; j < g.dims[1]; ++j)
            for (int i = 0; i < g.dims[0]; ++i) {
                if (!in(i, j, k)) continue;
                const bool x = in(i + 1, j, k), y = in(i, j + 1, k), z = in(i, j, k + 1);
                const bool xy = x && y && in(i + 1, j + 1, k), xz = x && z && in(i + 1, j, k + 1),
                           yz = y && z && in(i, j + 1, k + 1), xyz = xy && xz && yz && in(i + 1, j + 1, k + 1);
                t.components[static_cast<std::size_t>(t.label[g.index(i, j, k)])].euler +=
                    1 - (x + y + z) + (xy + xz + yz) - xyz;
            }
    std::vector<std::uint8_t> seen(g.size(), 0);
    for (std::size_t s = 0; s < g.size(); ++s) {
        if (m.inside[s] || seen[s]) continue;
        bool border = false;
        std::array<int, 6> box{1 << 30, 1 << 30, 1 << 30, -1, -1, -1};
        std::vector<int> touching;
        std::vector<std::size_t> queue{s};
        seen[s] = 1;
        for (std::size_t h = 0; h < queue.size(); ++h) {
            const auto c = g.coords(queue[h]);
            for (int a = 0; a < 3; ++a) {
                border = border || c[a] == 0 || c[a] + 1 == g.dims[a];
                box[a] = std::min(box[a], c[a]);
                box[a + 3] = std::max(box[a + 3], c[a]);
            }
            for (const auto& d : kAllNeighbours) {
                const int i = c[0] + d[0], j = c[1] + d[1], k = c[2] + d[2];
                if (!g.contains(i, j, k)) continue;
                const std::size_t w = g.index(i, j, k);
                if (m.inside[w]) {
                    if (std::abs(d[0]) + std::abs(d[1]) + std::abs(d[2]) == 1) touching.push_back(t.label[w]);
                } else if (!seen[w]) {
                    seen[w] = 1;
                    queue.push_back(w);
                }
            }
        }
        if (border || touching.empty()) continue;
        std::sort(touching.begin(), touching.end());
        touching.erase(std::unique(touching.begin(), touching.end()), touching.end());
        int owner = touching.front();
        if (touching.size() > 1) {
            long best = -1;
            for (int c : touching) {
                const auto& b = boxes[static_cast<std::size_t>(c)];
                bool holds = true;
                for (int a = 0; a < 3; ++a) holds = holds && b[a] <= box[a] && box[a + 3] <= b[a + 3];
                const long vol = long{b[3] - b[0] + 1} * (b[4] - b[1] + 1) * (b[5] - b[2] + 1);
                if (holds && (best < 0 || vol < best)) best = vol, owner = c;
            }
        }
        ++t.components[static_cast<std::size_t>(owner)].cavities;
    }
    for (auto& c : t.components) c.genus = static_cast<int>(1 + c.cavities - c.euler);
    return t;
}

}  // namespace

TEST(VoxelTopology, AgreesWithTheVoxelByVoxelDefinitionOnRandomMasks) {
    // Noise at several densities (many components, tunnels and one-voxel cavities), and nested
    // perforated shells (cavities holding components, cavities touching several).
    std::mt19937 rng(7);
    std::size_t cavities = 0, components = 0;
    for (int trial = 0; trial < 60; ++trial) {
        SCOPED_TRACE(trial);
        const bool shells = trial % 3 == 0;
        const std::array<int, 3> dims = shells ? std::array{22 + trial % 7, 22 + trial % 5, 22 + trial % 4}
                                               : std::array{5 + trial % 13, 4 + trial % 7, 6 + trial % 5};
        const double density = 0.25 + 0.1 * (trial % 6);
        std::bernoulli_distribution noise(density), hole(0.01 * (trial % 4));
        const double cx = dims[0] / 2.0, cy = dims[1] / 2.0, cz = dims[2] / 2.0;
        const auto m = analytic_mask(dims, [&](double x, double y, double z) {
            if (!shells) return noise(rng);
            const double r = std::hypot(x - cx, y - cy, z - cz);
            return ((r > 3.0 && r < 5.5) || (r > 7.0 && r < 9.5) || r < 1.5) && !hole(rng);
        });
        const VoxelTopology got = voxel_topology(m), want = reference_topology(m);
        ASSERT_EQ(got.label, want.label);
        ASSERT_EQ(got.components.size(), want.components.size());
        for (std::size_t c = 0; c < got.components.size(); ++c) {
            EXPECT_EQ(got.components[c].voxels, want.components[c].voxels);
            EXPECT_EQ(got.components[c].euler, want.components[c].euler);
            EXPECT_EQ(got.components[c].cavities, want.components[c].cavities);
            EXPECT_EQ(got.components[c].genus, want.components[c].genus);
            cavities += static_cast<std::size_t>(want.components[c].cavities);
        }
        components += want.components.size();
    }
    // The masks exercised what they are for.
    EXPECT_GT(cavities, 10u);
    EXPECT_GT(components, 200u);
}
