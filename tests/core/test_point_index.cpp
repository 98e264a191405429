#include "core/point_index.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

using namespace skelseg;

namespace {

// The nearest point by a scan of all, the lowest index of several as near; -1 for none.
int brute_nearest(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& p) {
    int best = -1;
    double bd = 0.0;
    for (std::size_t i = 0; i < points.size(); ++i) {
        const double d = (points[i] - p).squaredNorm();
        if (best < 0 || d < bd) {
            best = static_cast<int>(i);
            bd = d;
        }
    }
    return best;
}

// The indices of the points within r of p by a scan, ascending.
std::vector<int> brute_within(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& p, double r) {
    std::vector<int> out;
    for (std::size_t i = 0; i < points.size(); ++i)
        if ((points[i] - p).squaredNorm() <= r * r) out.push_back(static_cast<int>(i));
    return out;
}

// The ids for_each_within visits, ascending (checking each is visited with its own point).
std::vector<int> within(const PointIndex<int>& index, const std::vector<Eigen::Vector3d>& points,
                        const Eigen::Vector3d& p, double r) {
    std::vector<int> out;
    index.for_each_within(p, r, [&](int id, const Eigen::Vector3d& q) {
        EXPECT_EQ(q, points[static_cast<std::size_t>(id)]);
        out.push_back(id);
    });
    std::sort(out.begin(), out.end());
    return out;
}

int nearest(const PointIndex<int>& index, const Eigen::Vector3d& p) {
    return index.nearest(p).value_or(-1);
}

// Uniform points, a thin sheet and a dense ball: splits along every axis and ranges of very
// different extents.
std::vector<Eigen::Vector3d> mixed_points(std::mt19937& rng) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<Eigen::Vector3d> points;
    points.reserve(10000);
    for (int i = 0; i < 4000; ++i) points.emplace_back(u(rng), u(rng), u(rng));
    for (int i = 0; i < 3000; ++i) points.emplace_back(u(rng), u(rng), 1e-4 * u(rng));
    for (int i = 0; i < 3000; ++i) points.emplace_back(0.5 + 0.01 * u(rng), 0.01 * u(rng), 0.01 * u(rng));
    return points;
}

}  // namespace

TEST(PointIndex, NearestAndWithinAreTheScansOverPointsGivenAtOnce) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const std::vector<Eigen::Vector3d> points = mixed_points(rng);
    const PointIndex<int> index(points);
    ASSERT_EQ(index.size(), points.size());
    for (int q = 0; q < 2000; ++q) {
        const Eigen::Vector3d p(1.5 * u(rng), 1.5 * u(rng), 1.5 * u(rng));
        ASSERT_EQ(nearest(index, p), brute_nearest(points, p)) << "query " << q;
        const double r = 0.02 + 0.1 * (u(rng) + 1.0);
        ASSERT_EQ(within(index, points, p, r), brute_within(points, p, r)) << "query " << q;
    }
    // A query at a point itself finds it.
    for (int i : {0, 4321, 7777, 9999}) EXPECT_EQ(nearest(index, points[static_cast<std::size_t>(i)]), i);
}

// Points added one at a time, queried between additions: each answer is the scan's over the
// points added so far, through every merge of the runs and trees.
TEST(PointIndex, AddedPointsAnswerAsAScanOfThoseAddedSoFar) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const std::vector<Eigen::Vector3d> all = mixed_points(rng);
    PointIndex<int> index;
    std::vector<Eigen::Vector3d> added;
    for (std::size_t i = 0; i < 3000; ++i) {
        // Out of order, as a trace adds them: a stride through the mixed points.
        const Eigen::Vector3d& p = all[(i * 7919) % all.size()];
        index.add(p, static_cast<int>(added.size()));
        added.push_back(p);
        if (i % 37 != 0 && i > 100) continue;
        const Eigen::Vector3d q(u(rng), u(rng), u(rng));
        const double r = 0.05 + 0.1 * (u(rng) + 1.0);
        ASSERT_EQ(index.size(), added.size());
        ASSERT_EQ(nearest(index, q), brute_nearest(added, q)) << "after " << added.size();
        ASSERT_EQ(within(index, added, q, r), brute_within(added, q, r)) << "after " << added.size();
        const bool expected = !brute_within(added, q, r).empty();
        EXPECT_EQ(index.any_within(q, r, [](int, const Eigen::Vector3d&) { return true; }), expected);
        // A test that holds for no point: nothing, however many are near.
        EXPECT_FALSE(index.any_within(q, r, [](int, const Eigen::Vector3d&) { return false; }));
    }
}

// Lattice points queried at cell centres and midpoints: many points exactly as near, of which the
// lowest index wins, as the scan has it; repeated points too, given at once or added.
TEST(PointIndex, TiesGoToTheLowestId) {
    std::vector<Eigen::Vector3d> points;
    for (int z = 0; z < 6; ++z)
        for (int y = 0; y < 6; ++y)
            for (int x = 0; x < 6; ++x) points.emplace_back(x, y, z);
    const std::size_t lattice = points.size();
    for (std::size_t i = 0; i < lattice; i += 7) points.push_back(points[i]);  // duplicates, higher indices
    const PointIndex<int> at_once(points);
    PointIndex<int> added;
    for (std::size_t i = points.size(); i-- > 0;) added.add(points[i], static_cast<int>(i));  // highest first
    for (const PointIndex<int>* index : std::vector<const PointIndex<int>*>{&at_once, &added}) {
        for (int z = 0; z < 5; ++z)
            for (int y = 0; y < 5; ++y)
                for (int x = 0; x < 5; ++x) {
                    const Eigen::Vector3d centre(x + 0.5, y + 0.5, z + 0.5), edge(x + 0.5, y, z);
                    EXPECT_EQ(nearest(*index, centre), brute_nearest(points, centre));
                    EXPECT_EQ(nearest(*index, edge), brute_nearest(points, edge));
                }
        // Eight corners exactly as near the centre of the first cell: the lowest index is the origin.
        EXPECT_EQ(nearest(*index, {0.5, 0.5, 0.5}), 0);
        for (std::size_t i = lattice; i < points.size(); ++i)
            EXPECT_LT(nearest(*index, points[i]), static_cast<int>(lattice));
    }
}

TEST(PointIndex, EmptyAndSinglePoint) {
    const PointIndex<int> empty;
    EXPECT_FALSE(empty.nearest({0, 0, 0}).has_value());
    EXPECT_FALSE(empty.any_within({0, 0, 0}, 1e9, [](int, const Eigen::Vector3d&) { return true; }));
    EXPECT_EQ(PointIndex<int>(std::vector<Eigen::Vector3d>{}).nearest({0, 0, 0}), std::nullopt);
    EXPECT_EQ(PointIndex<int>({Eigen::Vector3d(3, 4, 5)}).nearest({-9, 0, 0}), 0);
    PointIndex<int> one;
    one.add({3, 4, 5}, 42);
    EXPECT_EQ(one.nearest({-9, 0, 0}), 42);
    EXPECT_TRUE(one.any_within({3, 4, 6}, 1.0, [](int, const Eigen::Vector3d&) { return true; }));
    EXPECT_FALSE(one.any_within({3, 4, 6.5}, 1.0, [](int, const Eigen::Vector3d&) { return true; }));
}
