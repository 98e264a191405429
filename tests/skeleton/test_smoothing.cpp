#include "noisy_helix.hpp"
#include "skeleton/detail/smoothing.hpp"
#include "skeleton/skeleton_graph.hpp"
#include "skeleton/smoothing.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

using namespace skelseg;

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
