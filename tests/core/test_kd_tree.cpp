#include "core/kd_tree.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

using namespace skelseg;

namespace {

// The nearest point by a scan of all, the lowest index of several as near.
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

}  // namespace

TEST(KdTree, NearestIsTheScansOverRandomPointsAndQueries) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<Eigen::Vector3d> points;
    // A thin sheet and a dense ball besides uniform points: splits along every axis and ranges of
    // very different extents.
    for (int i = 0; i < 4000; ++i) points.emplace_back(u(rng), u(rng), u(rng));
    for (int i = 0; i < 3000; ++i) points.emplace_back(u(rng), u(rng), 1e-4 * u(rng));
    for (int i = 0; i < 3000; ++i) points.emplace_back(0.5 + 0.01 * u(rng), 0.01 * u(rng), 0.01 * u(rng));
    const KdTree tree(points);
    ASSERT_EQ(tree.size(), points.size());
    for (int q = 0; q < 2000; ++q) {
        const Eigen::Vector3d p(1.5 * u(rng), 1.5 * u(rng), 1.5 * u(rng));
        ASSERT_EQ(tree.nearest(p), brute_nearest(points, p)) << "query " << q;
    }
    // A query at a point itself finds it.
    for (int i : {0, 4321, 7777, 9999}) EXPECT_EQ(tree.nearest(points[static_cast<std::size_t>(i)]), i);
}

// Lattice points queried at cell centres and midpoints: many points exactly as near, of which the
// lowest index wins, as the scan has it; repeated points too.
TEST(KdTree, TiesGoToTheLowestIndex) {
    std::vector<Eigen::Vector3d> points;
    for (int z = 0; z < 6; ++z)
        for (int y = 0; y < 6; ++y)
            for (int x = 0; x < 6; ++x) points.emplace_back(x, y, z);
    const std::size_t lattice = points.size();
    for (std::size_t i = 0; i < lattice; i += 7) points.push_back(points[i]);  // duplicates, higher indices
    const KdTree tree(points);
    for (int z = 0; z < 5; ++z)
        for (int y = 0; y < 5; ++y)
            for (int x = 0; x < 5; ++x) {
                const Eigen::Vector3d centre(x + 0.5, y + 0.5, z + 0.5), edge(x + 0.5, y, z);
                EXPECT_EQ(tree.nearest(centre), brute_nearest(points, centre));
                EXPECT_EQ(tree.nearest(edge), brute_nearest(points, edge));
            }
    // Eight corners exactly as near the centre of the first cell: the lowest index is the origin.
    EXPECT_EQ(tree.nearest({0.5, 0.5, 0.5}), 0);
    for (std::size_t i = lattice; i < points.size(); ++i) EXPECT_LT(tree.nearest(points[i]), static_cast<int>(lattice));
}

TEST(KdTree, EmptyAndSinglePoint) {
    EXPECT_EQ(KdTree({}).nearest({0, 0, 0}), -1);
    EXPECT_EQ(KdTree({Eigen::Vector3d(3, 4, 5)}).nearest({-9, 0, 0}), 0);
}
