#include "noisy_helix.hpp"
#include "skeleton/detail/skeleton_graph.hpp"
#include "skeleton/detail/smoothing.hpp"
#include "skeleton/skeleton_graph.hpp"
#include "skeleton/smoothing.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

using namespace skelseg;

TEST(SkeletonGraph, PriorityMatchesAHandComputation) {
    // A path 0-1-2-3-4 with a side chain 2-5-6 (a "Y"): terminals 0, 4, 6; branch node 2.
    SkeletonGraph g;
    for (int i = 0; i < 7; ++i) g.points.emplace_back(i, 0, 0);
    g.critical_point.assign(7, -1);
    g.edges = {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {2, 5}, {5, 6}};
    const SkeletonAnalysis a = analyze_skeleton(g);
    // Hop sums to all 7 points: node 0: 0+1+2+3+4+3+4 = 17; 1: 12; 2: 9; 3: 12; 4: 17; 5: 12; 6: 17.
    const double sums[7] = {17, 12, 9, 12, 17, 12, 17};
    for (int i = 0; i < 7; ++i) EXPECT_NEAR(a.centricity[static_cast<std::size_t>(i)], sums[i] / 17.0, 1e-12);
    EXPECT_EQ(a.node_type[2], NodeType::Branch);
    EXPECT_EQ(a.node_type[0], NodeType::Terminal);
    EXPECT_EQ(a.node_type[1], NodeType::Common);
    ASSERT_EQ(a.branches.size(), 3u);
    for (const auto& b : a.branches) {
        // Each branch: terminal, common, branch node (type 1): P = 1 + (C(terminal) + C(common) + C(2)) / 3.
        ASSERT_EQ(b.points.size(), 3u);
        EXPECT_EQ(b.type, 1);
        EXPECT_NEAR(b.priority, 1.0 + (17.0 + 12.0 + 9.0) / 17.0 / 3.0, 1e-12);
    }
    EXPECT_EQ(a.rings, 0);
    EXPECT_EQ(a.components, 1u);
}

TEST(SkeletonGraph, RingsAndRemoval) {
    // A square cycle 0-1-2-3 with a tail 3-4.
    SkeletonGraph g;
    for (int i = 0; i < 5; ++i) g.points.emplace_back(i, 0, 0);
    g.critical_point.assign(5, -1);
    g.edges = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {3, 4}};
    SkeletonAnalysis a = analyze_skeleton(g);
    EXPECT_EQ(a.rings, 1);
    EXPECT_EQ(a.branches.size(), 2u);  // the loop from node 3 back to itself, and the tail
    int terminal_terminal = 0;
    for (const auto& b : a.branches) terminal_terminal += b.type == 2;
    EXPECT_EQ(terminal_terminal, 0);
    // Removing the tail leaves a pure ring: one branch, no feature point, type 0.
    std::vector<std::uint8_t> remove = {0, 0, 0, 0, 1};
    const SkeletonGraph ring = remove_points(g, remove);
    a = analyze_skeleton(ring);
    ASSERT_EQ(a.branches.size(), 1u);
    EXPECT_TRUE(a.branches[0].ring);
    EXPECT_EQ(a.branches[0].type, 0);
    EXPECT_EQ(a.rings, 1);
    for (double c : a.centricity) EXPECT_NEAR(c, 1.0, 1e-12);  // a cycle is symmetric
}

TEST(SkeletonGraph, BranchesOnCyclesAreTheNonBridges) {
    // A theta graph (nodes 0 and 4 joined by three paths: 0-1-4, 0-2-4, 0-3-4) with a tail 4-5-6
    // and a self-loop on 6 (6-7-8-6).
    SkeletonGraph g;
    for (int i = 0; i < 9; ++i) g.points.emplace_back(i, 0, 0);
    g.critical_point.assign(9, -1);
    g.edges = {{0, 1}, {1, 4}, {0, 2}, {2, 4}, {0, 3}, {3, 4}, {4, 5}, {5, 6}, {6, 7}, {7, 8}, {8, 6}};
    const SkeletonAnalysis a = analyze_skeleton(g);
    EXPECT_EQ(a.rings, 3);
    ASSERT_EQ(a.branches.size(), 5u);
    int on_cycle = 0;
    for (const auto& b : a.branches) {
        const bool tail = std::set<int>{b.points.front(), b.points.back()} == std::set<int>{4, 6};
        EXPECT_EQ(b.on_cycle, !tail) << b.points.front() << "-" << b.points.back();
        on_cycle += b.on_cycle;
    }
    EXPECT_EQ(on_cycle, 4);  // the three theta paths and the loop; the tail is a bridge
    // Without the third path node 0 is no feature point: the other two make one loop at node 4.
    // Without two of them node 0 is a terminal and the last path a bridge.
    auto count = [](const SkeletonAnalysis& x) {
        int c = 0;
        for (const auto& b : x.branches) c += b.on_cycle;
        return c;
    };
    const SkeletonAnalysis two = analyze_skeleton(remove_points(g, {0, 0, 0, 1, 0, 0, 0, 0, 0}));
    EXPECT_EQ(two.branches.size(), 3u);
    EXPECT_EQ(count(two), 2);
    const SkeletonAnalysis one = analyze_skeleton(remove_points(g, {0, 0, 1, 1, 0, 0, 0, 0, 0}));
    EXPECT_EQ(one.branches.size(), 2u);
    EXPECT_EQ(count(one), 1);  // only the loop
}

TEST(Smoothing, ZigZagBecomesStraightWithinTheSleeve) {
    // A zig-zag of amplitude 0.3 between fixed ends; a sleeve of 0.5 holds the straight line, so
    // the band is the straight segment and every point lands on it.
    SkeletonGraph g;
    const int n = 41;
    for (int i = 0; i < n; ++i) {
        const double y = (i == 0 || i == n - 1) ? 0.0 : (i % 2 ? 0.3 : -0.3);
        g.points.emplace_back(0.5 * i, y, 0.0);
        if (i) g.edges.emplace_back(i - 1, i);
    }
    g.critical_point.assign(g.points.size(), -1);
    const SkeletonAnalysis a = analyze_skeleton(g);
    const SmoothingStats st = smooth_skeleton(g, a, 0.5);
    EXPECT_EQ(st.branches, 1u);
    EXPECT_NEAR(st.length_after, 20.0, 0.05);
    EXPECT_GT(st.length_before, 21.0);
    for (const auto& p : g.points) EXPECT_LT(std::abs(p.y()), 0.05) << p.transpose();
    EXPECT_EQ(g.points.front(), Eigen::Vector3d(0, 0, 0));
    EXPECT_EQ(g.points.back(), Eigen::Vector3d(20, 0, 0));
}

TEST(Smoothing, TheSleeveHoldsABend) {
    // A right angle with sleeves of 0.5: the band cuts the corner by at most the sleeve.
    SkeletonGraph g;
    for (int i = 0; i <= 20; ++i) g.points.emplace_back(i <= 10 ? i : 10, i <= 10 ? 0 : i - 10, 0);
    for (int i = 1; i <= 20; ++i) g.edges.emplace_back(i - 1, i);
    g.critical_point.assign(g.points.size(), -1);
    const SkeletonAnalysis a = analyze_skeleton(g);
    const SmoothingStats st = smooth_skeleton(g, a, 0.5);
    EXPECT_LT(st.length_after, 20.0);
    EXPECT_GT(st.length_after, std::sqrt(200.0));
    EXPECT_LE(st.max_move, 0.5 * std::sqrt(2.0) + 0.6);
    const Eigen::Vector3d corner = g.points[10];
    EXPECT_GT((corner - Eigen::Vector3d(10, 0, 0)).norm(), 0.2);  // the corner was cut
}

namespace {

// Branches jittered beyond the default sleeve (0.3 against 0.2), so the sleeve binds at most points.
std::vector<Eigen::Vector3d> noisy_helix(std::size_t n, std::mt19937& rng) {
    return test::noisy_helix(n, 0.3, rng);
}

}  // namespace

TEST(Smoothing, TheBandsGradientIsTheEnergysDerivative) {
    // Central differences of the energy at points half a sleeve off the branch (some inside
    // their sleeve, some outside), where every link is longer than 0.05 voxels.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> offset(-0.3, 0.3);
    const std::vector<Eigen::Vector3d> p = noisy_helix(60, rng);
    for (const double sigma : {0.2, 0.5}) {
        std::vector<Eigen::Vector3d> x = p;
        for (std::size_t i = 1; i + 1 < x.size(); ++i) x[i] += Eigen::Vector3d(offset(rng), offset(rng), offset(rng));
        const std::vector<Eigen::Vector3d> g = detail::band_gradient(p, sigma, x);
        const double h = 1e-6;
        for (std::size_t i = 1; i + 1 < x.size(); ++i) {
            for (int k = 0; k < 3; ++k) {
                const double xi = x[i][k];
                x[i][k] = xi + h;
                const double up = detail::band_energy(p, sigma, x);
                x[i][k] = xi - h;
                const double down = detail::band_energy(p, sigma, x);
                x[i][k] = xi;
                EXPECT_NEAR(g[i][k], (up - down) / (2.0 * h), 1e-5) << i << " " << k;
            }
        }
    }
}

TEST(Smoothing, TheBandIsTheEnergysMinimum) {
    // The energy is convex, so where its gradient vanishes the band is its minimum. On these
    // branches Ceres' L-BFGS (the solver before, stopped at a relative decrease of 1e-12 or 1000
    // steps) left largest gradients of 5e-5 to 2e-4 at 40 points and 0.2 at 400; these Newton
    // steps capped at 20 leave 0.3 to 6.
    std::mt19937 rng(11);
    for (const std::size_t n : {std::size_t{4}, std::size_t{40}, std::size_t{400}}) {
        for (const double sigma : {0.2, 0.5}) {
            SCOPED_TRACE(testing::Message() << n << " points, sleeve " << sigma);
            const std::vector<Eigen::Vector3d> p = noisy_helix(n, rng);
            const std::vector<Eigen::Vector3d> x = detail::shortest_band(p, sigma);
            ASSERT_EQ(x.size(), n);
            EXPECT_EQ(x.front(), p.front());
            EXPECT_EQ(x.back(), p.back());
            EXPECT_LT(detail::band_energy(p, sigma, x), detail::band_energy(p, sigma, p));
            double largest = 0.0;
            for (const auto& g : detail::band_gradient(p, sigma, x))
                largest = std::max(largest, g.cwiseAbs().maxCoeff());
            EXPECT_LT(largest, 1e-7);
        }
    }
}

TEST(SkeletonGraph, MeanHopsOnForestsEqualTheBreadthFirstSearches) {
    // Random forests (several trees, isolated points, sampled targets beyond the limit), and the
    // same graphs with a ring, a repeated edge or a loop added (the searches' path).
    std::mt19937 rng(5);
    for (int trial = 0; trial < 40; ++trial) {
        SCOPED_TRACE(trial);
        SkeletonGraph g;
        const int n = 20 + 97 * (trial % 9);
        for (int i = 0; i < n; ++i) g.points.emplace_back(i, 0, 0);
        for (int i = 1; i < n; ++i) {
            if (i % 37 == 0 || i % 53 == 0) continue;  // a new tree, or an isolated point
            g.edges.emplace_back(std::uniform_int_distribution<int>(std::max(0, i - 1 - trial % 5), i - 1)(rng), i);
        }
        std::shuffle(g.edges.begin(), g.edges.end(), rng);
        g.critical_point.assign(g.points.size(), -1);
        const std::size_t limit = trial % 2 ? 64 : 4000;
        EXPECT_EQ(mean_hops(g, limit), detail::mean_hops_by_search(g, limit));
        const int extra = trial % 3;
        g.edges.push_back(extra == 0 ? std::pair{2, n - 1} : extra == 1 ? g.edges.front() : std::pair{4, 4});
        EXPECT_EQ(mean_hops(g, limit), detail::mean_hops_by_search(g, limit));
    }
}

TEST(SkeletonGraph, KeptMeanHopsGiveTheSameAnalysisAndRenormalizeAfterRemoval) {
    // The "Y" of PriorityMatchesAHandComputation, and a long tail 4-7-8 so that removing the tail
    // changes which point is farthest on average.
    SkeletonGraph g;
    for (int i = 0; i < 9; ++i) g.points.emplace_back(i, 0, 0);
    g.critical_point.assign(9, -1);
    g.edges = {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {2, 5}, {5, 6}, {4, 7}, {7, 8}};
    const std::vector<double> hops = mean_hops(g);
    const SkeletonAnalysis full = analyze_skeleton(g);
    const SkeletonAnalysis kept = analyze_skeleton(g, hops);
    ASSERT_EQ(full.branches.size(), kept.branches.size());
    for (std::size_t b = 0; b < full.branches.size(); ++b) {
        EXPECT_EQ(full.branches[b].points, kept.branches[b].points);
        EXPECT_DOUBLE_EQ(full.branches[b].priority, kept.branches[b].priority);
    }
    // Hop sums over the 9 points: the tail's tip 8 is the farthest (32; points 0 and 6: 28).
    EXPECT_NEAR(hops[8], (1 + 2 + 3 + 4 + 5 + 6 + 5 + 6) / 9.0, 1e-12);
    // Without points 7 and 8, with the old avgH kept: C is normalized by the largest left (points
    // 0 and 6: 28 / 9), and the branch node 2 turns the tail 2-3-4 into a terminal branch.
    std::vector<std::uint8_t> remove(9, 0);
    remove[7] = remove[8] = 1;
    const SkeletonGraph cut = remove_points(g, remove);
    std::vector<double> left(hops.begin(), hops.begin() + 7);
    const SkeletonAnalysis after = analyze_skeleton(cut, left);
    const double largest = std::max({left[0], left[4], left[6]});
    EXPECT_NEAR(largest, hops[6], 1e-12);
    for (int i = 0; i < 7; ++i)
        EXPECT_NEAR(after.centricity[static_cast<std::size_t>(i)], left[static_cast<std::size_t>(i)] / largest, 1e-12);
    EXPECT_EQ(after.node_type[4], NodeType::Terminal);
    for (const auto& b : after.branches) EXPECT_EQ(b.type, 1);
}
