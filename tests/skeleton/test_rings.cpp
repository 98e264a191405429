#include "analytic_mask.hpp"
#include "core/errors.hpp"
#include "skeleton/critical_points.hpp"
#include "skeleton/rings.hpp"
#include "skeleton/skeleton.hpp"
#include "voxel/distance.hpp"
#include "voxel/field.hpp"
#include "voxel/topology.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>

using namespace skelseg;
using skelseg::test::analytic_mask;

// A closing step of 0 would put infinitely many points on an edge, a subdivision forced 10
// levels deep 8^10 sub-cells into every cell: each refused by the function it would hang.
TEST(Rings, OptionsOutOfRangeAreConfigErrors) {
    EXPECT_NO_THROW(RingOptions{}.validate());
    SkeletonGraph graph;
    const VoxelTopology topology;
    const GridGeometry geom;
    for (const auto& bad :
         {RingOptions{.tunnel_fraction = 2.0}, RingOptions{.close_reach = -1.0}, RingOptions{.step = 0.0}}) {
        EXPECT_THROW(break_false_rings(graph, topology, geom, {}, bad), ConfigError);
        EXPECT_THROW(close_missing_tunnels(graph, topology, geom, {}, bad), ConfigError);
        EXPECT_THROW(thread_missing_tunnels(graph, topology, geom, {}, {}, bad), ConfigError);
    }
    SkeletonOptions skeleton;
    skeleton.rings.step = 0.0;
    EXPECT_THROW(skeleton.validate(), ConfigError);
}

TEST(CriticalPoints, OptionsOutOfRangeAreConfigErrors) {
    EXPECT_NO_THROW(CriticalPointOptions{}.validate());
    const ForceField field;
    for (const auto& bad :
         {CriticalPointOptions{.min_depth = 10}, CriticalPointOptions{.max_depth = -1},
          CriticalPointOptions{.cell_budget = 0}, CriticalPointOptions{.merge_distance = std::nan("")}})
        EXPECT_THROW(find_critical_points(field, bad), ConfigError);
}

namespace {

constexpr double kPi = std::numbers::pi;

// A closed polyline of n points as graph points from index `first`, joined in order.
void add_loop(SkeletonGraph& g, const std::vector<Eigen::Vector3d>& pts, bool closed) {
    const int first = static_cast<int>(g.points.size());
    for (const auto& p : pts) {
        g.points.push_back(p);
        g.critical_point.push_back(-1);
    }
    for (int i = 0; i + 1 < static_cast<int>(pts.size()); ++i) g.edges.emplace_back(first + i, first + i + 1);
    if (closed) g.edges.emplace_back(first + static_cast<int>(pts.size()) - 1, first);
}

std::vector<Eigen::Vector3d> circle(Eigen::Vector3d c, double r, int n, double from = 0, double to = 2 * kPi) {
    std::vector<Eigen::Vector3d> out;
    for (int i = 0; i < n; ++i) {
        const double a = from + (to - from) * i / n;
        out.push_back(c + r * Eigen::Vector3d(std::cos(a), std::sin(a), 0));
    }
    return out;
}

InteriorMask torus_mask() {
    return analytic_mask({60, 60, 24}, [](double x, double y, double z) {
        return std::hypot(std::hypot(x - 30, y - 30) - 18, z - 12) < 6;
    });
}

long rings_of(const SkeletonGraph& g, const VoxelTopology& t, const GridGeometry& geom) {
    long k = 0;
    for (long r : rings_per_component(g, t, geom)) k += r;
    return k;
}

}  // namespace

TEST(Rings, SelfLoopsAndDuplicateEdgesAreRemoved) {
    SkeletonGraph g;
    add_loop(g, {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, false);
    g.edges.emplace_back(1, 0);  // the first edge again, reversed
    g.edges.emplace_back(2, 2);  // a self-loop
    EXPECT_EQ(simplify_edges(g), 2u);
    EXPECT_EQ(g.edges, (std::vector<std::pair<int, int>>{{0, 1}, {1, 2}}));
}

TEST(Rings, AFalseRingInABallIsBroken) {
    const auto m = analytic_mask({40, 40, 40},
                                 [](double x, double y, double z) { return std::hypot(x - 20, y - 20, z - 20) < 12; });
    const VoxelTopology t = voxel_topology(m);
    SkeletonGraph g;
    add_loop(g, circle({20, 20, 20}, 3, 60), true);  // inside the ball: bounds a disc of it
    add_loop(g, {{20, 17, 20}, {20, 10, 20}}, false);
    g.edges.emplace_back(static_cast<int>(g.points.size()) - 2, 45);  // join the tail to the loop
    ASSERT_EQ(rings_of(g, t, m.geom), 1);
    const RingBreaking r = break_false_rings(g, t, m.geom, interior_distance(m));
    EXPECT_EQ(r.rings_before, 1);
    EXPECT_EQ(r.rings_after, 0);
    EXPECT_EQ(r.edges_removed, 1u);
    EXPECT_EQ(rings_of(g, t, m.geom), 0);
}

TEST(Rings, TheTorusKeepsItsRingAndLosesTheFalseOne) {
    const auto m = torus_mask();
    const VoxelTopology t = voxel_topology(m);
    ASSERT_EQ(t.components.at(0).genus, 1);
    SkeletonGraph g;
    add_loop(g, circle({30, 30, 12}, 18, 200), true);  // the core circle: a tunnel
    // A small loop inside the tube, hanging off the core at point 0.
    add_loop(g, circle({48, 32, 12}, 2, 20, -kPi / 2, 3 * kPi / 2), true);
    g.edges.emplace_back(0, 200);
    ASSERT_EQ(rings_of(g, t, m.geom), 2);
    const auto core = std::set<std::pair<int, int>>(g.edges.begin(), g.edges.begin() + 200);
    const RingBreaking r = break_false_rings(g, t, m.geom, interior_distance(m));
    EXPECT_EQ(r.rings_after, 1);
    EXPECT_EQ(r.tunnels_kept, 1u);
    // Every edge of the core circle is still there.
    const std::set<std::pair<int, int>> left(g.edges.begin(), g.edges.end());
    for (const auto& e : core) EXPECT_TRUE(left.count(e)) << e.first << "-" << e.second;
}

TEST(Rings, AMissingTunnelIsClosedFromATerminal) {
    const auto m = torus_mask();
    const VoxelTopology t = voxel_topology(m);
    SkeletonGraph g;
    // The core circle with a gap of about 3 voxels.
    add_loop(g, circle({30, 30, 12}, 18, 190, 0, 2 * kPi * 190 / 200), false);
    ASSERT_EQ(rings_of(g, t, m.geom), 0);
    RingOptions o;
    EXPECT_EQ(close_missing_tunnels(g, t, m.geom, interior_distance(m), o), 1u);
    EXPECT_EQ(rings_of(g, t, m.geom), 1);
    // Nothing to close in a ball.
    const auto ball = analytic_mask(
        {40, 40, 40}, [](double x, double y, double z) { return std::hypot(x - 20, y - 20, z - 20) < 12; });
    SkeletonGraph arc;
    add_loop(arc, circle({20, 20, 20}, 8, 60, 0, 1.8 * kPi), false);  // its ends 5 voxels apart: the fan test refuses
    EXPECT_EQ(close_missing_tunnels(arc, voxel_topology(ball), ball.geom, interior_distance(ball), o), 0u);
}

// Two saddles a third of a voxel apart, in neighbouring cells: F = ((x − a)(x − b), −y, z) about
// a line between voxel rows has saddles at x = a and x = b (9.85 and 10.2); sampled on voxels
// and normalized, its trilinear field has one in each of the cells either side of x = 10.
ForceField two_saddle_field() {
    ForceField f;
    f.geom.dims = {21, 21, 21};
    const std::size_t n = f.geom.size();
    f.interior.assign(n, 0);
    f.force.assign(n, Eigen::Vector3f::Zero());
    f.divergence.assign(n, 0.0f);
    for (int k = 1; k < 20; ++k)
        for (int j = 1; j < 20; ++j)
            for (int i = 1; i < 20; ++i) {
                const std::size_t v = f.geom.index(i, j, k);
                f.interior[v] = 1;
                ++f.interior_voxels;
                const Eigen::Vector3d F((i - 9.85) * (i - 10.2), -(j - 10.5) - 0.01 * (i - 10),
                                        (k - 10.5) + 0.013 * (j - 10));
                f.force[v] = F.normalized().cast<float>();
            }
    return f;
}

TEST(Rings, SaddlesWithinAVoxelAreMerged) {
    const ForceField f = two_saddle_field();
    CriticalPointOptions raw;
    raw.merge_distance = 1e-6;
    std::size_t saddles = 0;
    std::vector<Eigen::Vector3d> at;
    for (const auto& c : find_critical_points(f, raw))
        if (c.type == CriticalType::Saddle) at.push_back(c.position);
    ASSERT_EQ(at.size(), 2u);  // unmerged: both, less than a voxel apart
    EXPECT_LT((at[0] - at[1]).norm(), 0.5) << at[0].transpose() << " / " << at[1].transpose();
    saddles = 0;
    for (const auto& c : find_critical_points(f)) saddles += c.type == CriticalType::Saddle;
    EXPECT_EQ(saddles, 1u);
    SkeletonOptions o;
    o.divergence_percent = 0;
    const SkeletonResult s = compute_skeleton(f, o);
    std::set<std::pair<int, int>> edges;
    for (const auto& [u, v] : s.graph.edges) {
        EXPECT_NE(u, v);
        EXPECT_TRUE(edges.insert(std::minmax(u, v)).second) << "duplicate edge " << u << "-" << v;
    }
    EXPECT_EQ(s.analysis.rings, 0);
}

// Symmetric shapes: the same for equal duo-spheres and a box, whose saddles sit on symmetry planes.
TEST(Rings, SymmetricShapesGiveNoDuplicateEdgeAndNoFalseRing) {
    const std::vector<std::pair<const char*, InteriorMask>> shapes = {
        {"equal duo-spheres", analytic_mask({56, 36, 36},
                                            [](double x, double y, double z) {
                                                return std::hypot(x - 18, y - 18, z - 18) < 12 ||
                                                       std::hypot(x - 38, y - 18, z - 18) < 12;
                                            })},
        {"box", analytic_mask({40, 28, 20},
                              [](double x, double y, double z) {
                                  return std::fabs(x - 20) < 15 && std::fabs(y - 14) < 10 && std::fabs(z - 10) < 6;
                              })},
    };
    for (const auto& [name, mask] : shapes) {
        SCOPED_TRACE(name);
        const SkeletonResult s = compute_skeleton(compute_field(mask));
        for (std::size_t i = 0; i < s.critical_points.size(); ++i)
            for (std::size_t j = i + 1; j < s.critical_points.size(); ++j)
                if (s.critical_points[i].type == s.critical_points[j].type &&
                    s.critical_points[i].type != CriticalType::Reversal) {
                    EXPECT_GE((s.critical_points[i].position - s.critical_points[j].position).norm(), 0.5);
                }
        std::set<std::pair<int, int>> edges;
        for (const auto& [u, v] : s.graph.edges) {
            EXPECT_NE(u, v);
            EXPECT_TRUE(edges.insert(std::minmax(u, v)).second) << "duplicate edge " << u << "-" << v;
        }
        EXPECT_EQ(s.analysis.rings, 0);
        ASSERT_EQ(s.voxel_components.size(), 1u);
        EXPECT_EQ(s.voxel_components[0].genus, 0);
        EXPECT_EQ(s.component_rings.at(0), 0);
    }
}

TEST(Rings, AMissingTunnelTooLongToCloseFromATerminalIsThreadedThroughTheInterior) {
    const auto m = torus_mask();
    const VoxelTopology t = voxel_topology(m);
    const std::vector<float> dist = interior_distance(m);
    SkeletonGraph g;
    // The core circle without a fifth of it: the ends are 21 voxels apart, beyond the 3 inscribed
    // radii a terminal may reach.
    add_loop(g, circle({30, 30, 12}, 18, 160, 0, 2 * kPi * 0.8), false);
    const std::size_t before = g.points.size();
    EXPECT_EQ(close_missing_tunnels(g, t, m.geom, dist), 0u);
    EXPECT_EQ(thread_missing_tunnels(g, t, m.geom, m.inside, dist), 1u);
    EXPECT_EQ(rings_of(g, t, m.geom), 1);
    // The path keeps to the middle of the tube, through the gap.
    ASSERT_GT(g.points.size(), before + 10);
    for (std::size_t p = before; p < g.points.size(); ++p) {
        const Eigen::Vector3d& x = g.points[p];
        EXPECT_LT(std::hypot(std::hypot(x.x() - 30, x.y() - 30) - 18, x.z() - 12), 2.0) << p;
        EXPECT_LT(std::atan2(x.y() - 30, x.x() - 30), 0.0) << p;  // in the missing fifth (angles −72°..0°)
    }
    // Nothing more once the genus is reached.
    EXPECT_EQ(thread_missing_tunnels(g, t, m.geom, m.inside, dist), 0u);
}
