#include "skeleton/detail/skeleton_graph.hpp"
#include "skeleton/skeleton_graph.hpp"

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
        EXPECT_EQ(b.type, BranchType::TerminalToBranchNode);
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
    for (const auto& b : a.branches) terminal_terminal += b.type == BranchType::BetweenTerminals;
    EXPECT_EQ(terminal_terminal, 0);
    // Removing the tail leaves a pure ring: one branch, no feature point, type 0.
    std::vector<std::uint8_t> remove = {0, 0, 0, 0, 1};
    const SkeletonGraph ring = remove_points(g, remove);
    a = analyze_skeleton(ring);
    ASSERT_EQ(a.branches.size(), 1u);
    EXPECT_TRUE(a.branches[0].ring);
    EXPECT_EQ(a.branches[0].type, BranchType::BetweenBranchNodes);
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
    for (const auto& b : after.branches) EXPECT_EQ(b.type, BranchType::TerminalToBranchNode);
}
