#include "core/cell_buckets.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

using namespace skelseg;

namespace {

// The cell index of p along each axis, as the buckets floor it.
std::array<long, 3> cell(const Eigen::Vector3d& p, double size) {
    return {static_cast<long>(std::floor(p.x() / size)), static_cast<long>(std::floor(p.y() / size)),
            static_cast<long>(std::floor(p.z() / size))};
}

// n points uniform in [-1, 1]³ drawn from rng, each added to `buckets` with its index as id.
std::vector<Eigen::Vector3d> add_random_points(CellBuckets<int>& buckets, std::mt19937& rng, int n) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<Eigen::Vector3d> points;
    for (int i = 0; i < n; ++i) {
        points.emplace_back(u(rng), u(rng), u(rng));
        buckets.add(points.back(), i);
    }
    return points;
}

}  // namespace

// Thousands of points over many cells (the table grows several times): each query visits
// exactly the ids of the 27 cells around the point's, z slowest and x fastest, each cell's in
// the order they were added; any_near finds one exactly where such an id passes the test.
TEST(CellBuckets, VisitsTheTwentySevenCellsInOrderAsABruteForceScan) {
    const double size = 0.1;
    std::mt19937 rng(5);
    CellBuckets<int> buckets(size);
    const std::vector<Eigen::Vector3d> points = add_random_points(buckets, rng, 5000);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int q = 0; q < 300; ++q) {
        const Eigen::Vector3d p(u(rng), u(rng), u(rng));
        const auto c = cell(p, size);
        std::vector<int> expected;
        for (long dz = -1; dz <= 1; ++dz)
            for (long dy = -1; dy <= 1; ++dy)
                for (long dx = -1; dx <= 1; ++dx)
                    for (int i = 0; i < static_cast<int>(points.size()); ++i)
                        if (cell(points[static_cast<std::size_t>(i)], size) ==
                            std::array<long, 3>{c[0] + dx, c[1] + dy, c[2] + dz})
                            expected.push_back(i);
        std::vector<int> visited;
        buckets.for_each_near(p, [&](int i) { visited.push_back(i); });
        EXPECT_EQ(visited, expected);
        const double r = 0.05;
        bool near = false;
        for (int i : expected) near |= (points[static_cast<std::size_t>(i)] - p).norm() < r;
        EXPECT_EQ(buckets.any_near(p, [&](int i) { return (points[static_cast<std::size_t>(i)] - p).norm() < r; }),
                  near);
    }
}

TEST(CellBuckets, AnEmptyIndexHasNothingNear) {
    const CellBuckets<int> buckets(1.0);
    int visits = 0;
    buckets.for_each_near(Eigen::Vector3d::Zero(), [&](int) { ++visits; });
    EXPECT_EQ(visits, 0);
    EXPECT_FALSE(buckets.any_near(Eigen::Vector3d::Zero(), [](int) { return true; }));
}

// Within `reach` cells: some id closer than r exactly where a scan of all finds one, for radii
// up to reach cells.
TEST(CellBuckets, AnyWithinCellsIsAScanForRadiiUpToTheReach) {
    const double size = 0.1;
    std::mt19937 rng(9);
    CellBuckets<int> buckets(size);
    const std::vector<Eigen::Vector3d> points = add_random_points(buckets, rng, 2000);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    int found = 0;
    for (int q = 0; q < 400; ++q) {
        const Eigen::Vector3d p(u(rng), u(rng), u(rng));
        const long reach = 1 + q % 3;
        const double r = size * static_cast<double>(reach) * (0.3 + 0.7 * (u(rng) + 1.0) / 2.0);
        bool expected = false;
        for (const auto& x : points) expected = expected || (x - p).norm() < r;
        const bool got = buckets.any_within_cells(
            p, reach, [&](int id) { return (points[static_cast<std::size_t>(id)] - p).norm() < r; });
        EXPECT_EQ(got, expected) << "query " << q;
        found += expected;
    }
    EXPECT_GT(found, 50);
    EXPECT_LT(found, 350);
    EXPECT_FALSE(CellBuckets<int>(1.0).any_within_cells({0, 0, 0}, 2, [](int) { return true; }));
}
