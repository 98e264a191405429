#include "core/errors.hpp"
#include "graphcut/min_cut.hpp"
#include "graphcut/weights.hpp"
#include "voxel/shapes.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace skelseg;

TEST(MinCut, EqualsTheBruteForceMinimumOnRandomSmallGraphs) {
    std::mt19937 rng(7);
    for (int trial = 0; trial < 200; ++trial) {
        const int n = 3 + trial % 10;  // 3..12 nodes
        CutGraph g;
        g.nodes = static_cast<std::size_t>(n);
        std::uniform_real_distribution<double> cap(0.0, 10.0);
        for (int a = 0; a < n; ++a)
            for (int b = a + 1; b < n; ++b)
                if (rng() % 3 != 0) {
                    g.edges.emplace_back(a, b);
                    g.capacity.push_back(std::floor(cap(rng) * 4) / 4);
                }
        g.sources = {0};
        g.sinks = {n - 1};
        if (n > 5) g.sinks.push_back(n - 2);
        const CutResult r = min_cut(g);
        // Brute force over every assignment of the free nodes.
        double best = std::numeric_limits<double>::infinity();
        for (unsigned mask = 0; mask < (1u << n); ++mask) {
            auto side = [&](int v) { return (mask >> v) & 1u; };
            bool ok = side(0) == 1;
            for (int t : g.sinks) ok = ok && side(t) == 0;
            if (!ok) continue;
            double value = 0;
            for (std::size_t e = 0; e < g.edges.size(); ++e)
                if (side(g.edges[e].first) != side(g.edges[e].second)) value += g.capacity[e];
            best = std::min(best, value);
        }
        ASSERT_NEAR(r.value, best, 1e-9) << "trial " << trial;
        // flow = cut: the cut edges the result reports add up to its value.
        double cut = 0;
        for (std::size_t e : r.cut_edges) cut += g.capacity[e];
        ASSERT_NEAR(cut, r.value, 1e-9);
        ASSERT_EQ(r.source_side[0], 1);
        for (int t : g.sinks) ASSERT_EQ(r.source_side[static_cast<std::size_t>(t)], 0);
    }
}

TEST(MinCut, RejectsBadTerminals) {
    CutGraph g;
    g.nodes = 3;
    g.edges = {{0, 1}, {1, 2}};
    g.capacity = {1, 1};
    g.sources = {0};
    g.sinks = {0};
    EXPECT_THROW(min_cut(g), InputError);
    g.sinks = {5};
    EXPECT_THROW(min_cut(g), InputError);
    g.sinks = {};
    EXPECT_THROW(min_cut(g), InputError);
}

TEST(MinCut, RestrictedVertexGraphCutsOnlyInsideTheRegion) {
    const ShapeResult s = make_shape("dumbbell");
    const auto w = edge_weights(s.mesh, EdgeWeight::RM);
    // Region: the bar's faces' vertices; terminals at its two ends.
    std::vector<std::uint8_t> active(s.mesh.n_vertices(), 0);
    for (auto f : s.mesh.faces())
        if (s.labels[static_cast<std::size_t>(f.idx())] == 1)
            for (auto v : s.mesh.fv_range(f)) active[static_cast<std::size_t>(v.idx())] = 1;
    int left = -1, right = -1;
    double lo = 1e9, hi = -1e9;
    for (auto v : s.mesh.vertices())
        if (active[static_cast<std::size_t>(v.idx())]) {
            const double x = s.mesh.point(v)[0];
            if (x < lo) {
                lo = x;
                left = v.idx();
            }
            if (x > hi) {
                hi = x;
                right = v.idx();
            }
        }
    const MeshCutGraph mg = vertex_cut_graph(s.mesh, w, {left}, {right}, active);
    EXPECT_LT(mg.graph.nodes, s.mesh.n_vertices());
    const CutResult r = min_cut(mg.graph);
    EXPECT_FALSE(r.cut_edges.empty());
    for (std::size_t e : r.cut_edges) {
        const auto [a, b] = mg.graph.edges[e];
        EXPECT_TRUE(active[static_cast<std::size_t>(mg.vertex_of[static_cast<std::size_t>(a)])]);
        EXPECT_TRUE(active[static_cast<std::size_t>(mg.vertex_of[static_cast<std::size_t>(b)])]);
    }
    EXPECT_THROW(vertex_cut_graph(s.mesh, w, {left}, {0}, active), InputError);  // vertex 0 lies on an end sphere
}

TEST(MinCut, RmSeparatesTheDuoSpheresAtTheSeam) {
    const ShapeResult s = make_shape("duo-spheres");
    int a = 0, b = 0;
    for (auto v : s.mesh.vertices()) {
        if (s.mesh.point(v)[0] < s.mesh.point(OpenMesh::VertexHandle(a))[0]) a = v.idx();
        if (s.mesh.point(v)[0] > s.mesh.point(OpenMesh::VertexHandle(b))[0]) b = v.idx();
    }
    const auto w = edge_weights(s.mesh, EdgeWeight::RM);
    const MeshCutGraph mg = vertex_cut_graph(s.mesh, w, {a}, {b});
    const CutResult r = min_cut(mg.graph);
    const auto side = face_sides_from_vertices(s.mesh, r.source_side);
    // IoU of each side with its sphere (label 0 is the sphere at the source pole).
    for (int part : {0, 1}) {
        std::size_t inter = 0, uni = 0;
        for (std::size_t f = 0; f < side.size(); ++f) {
            const bool mine = side[f] == (part == 0 ? 1 : 0);
            const bool truth = s.labels[f] == part;
            inter += mine && truth;
            uni += mine || truth;
        }
        EXPECT_GE(static_cast<double>(inter) / static_cast<double>(uni), 0.98) << "sphere " << part;
    }
}
