#include "skeleton/smoothing.hpp"
#include "skeleton/detail/smoothing.hpp"

#include <tbb/parallel_for.h>
#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>

namespace skelseg {
namespace {

// The band's energy over the points x_0..x_{n−1} of one branch, the ends fixed: its length
// Σ √(|x_{i+1} − x_i|² + ε) plus the sleeve as a smooth penalty w · Σ max(0, |x_i − p_i| − σ)².
// It is convex, and each term couples at most two neighbours, so its Hessian is block
// tridiagonal: Newton's method (Levenberg–Marquardt damped) takes each step in O(n) and reaches
// the minimum in tens of steps, where a quasi-Newton method needs about n of them.
class Band {
public:
    Band(const std::vector<Eigen::Vector3d>& p, double sigma) : p_(p), sigma_(sigma) {}

    double value(const std::vector<Eigen::Vector3d>& x) const {
        double f = 0.0;
        for (std::size_t i = 0; i + 1 < x.size(); ++i) f += std::sqrt((x[i + 1] - x[i]).squaredNorm() + kEps);
        for (std::size_t i = 1; i + 1 < x.size(); ++i) {
            const double r = (x[i] - p_[i]).norm();
            if (r > sigma_) f += kWeight * (r - sigma_) * (r - sigma_);
        }
        return f;
    }

    //! The value, and the gradient `g` and Hessian (diagonal blocks `a`, blocks `c[i]` coupling
    //! x_i and x_{i+1}) over all points; the ends' entries are filled but not used.
    double derivatives(const std::vector<Eigen::Vector3d>& x, std::vector<Eigen::Vector3d>& g,
                       std::vector<Eigen::Matrix3d>& a, std::vector<Eigen::Matrix3d>& c) const {
        const std::size_t n = x.size();
        g.assign(n, Eigen::Vector3d::Zero());
        a.assign(n, Eigen::Matrix3d::Zero());
        c.assign(n, Eigen::Matrix3d::Zero());
        double f = 0.0;
        for (std::size_t i = 0; i + 1 < n; ++i) {
            const Eigen::Vector3d d = x[i + 1] - x[i];
            const double len = std::sqrt(d.squaredNorm() + kEps);
            f += len;
            g[i + 1] += d / len;
            g[i] -= d / len;
            const Eigen::Matrix3d k = (Eigen::Matrix3d::Identity() - d * d.transpose() / (len * len)) / len;
            a[i] += k;
            a[i + 1] += k;
            c[i] -= k;
        }
        for (std::size_t i = 1; i + 1 < n; ++i) {
            const Eigen::Vector3d e = x[i] - p_[i];
            const double r = e.norm();
            if (r <= sigma_) continue;
            f += kWeight * (r - sigma_) * (r - sigma_);
            g[i] += 2.0 * kWeight * (r - sigma_) / r * e;
            const Eigen::Matrix3d radial = e * e.transpose() / (r * r);
            a[i] += 2.0 * kWeight * (radial + (r - sigma_) / r * (Eigen::Matrix3d::Identity() - radial));
        }
        return f;
    }

private:
    static constexpr double kEps = 1e-10, kWeight = 100.0;
    const std::vector<Eigen::Vector3d>& p_;
    double sigma_;
};

// Solves (H + μI) s = −g over the interior points 1..n−2 of a block-tridiagonal H (diagonal
// blocks a, coupling blocks c) by block elimination, each pivot a 3×3 Cholesky factorisation.
// False where a pivot is not positive definite (μ too small for the rounding).
bool damped_newton_step(const std::vector<Eigen::Vector3d>& g, const std::vector<Eigen::Matrix3d>& a,
                        const std::vector<Eigen::Matrix3d>& c, double mu,
                        std::vector<Eigen::LLT<Eigen::Matrix3d>>& pivot, std::vector<Eigen::Vector3d>& s) {
    const std::size_t n = g.size();
    pivot.resize(n);
    s.assign(n, Eigen::Vector3d::Zero());
    for (std::size_t i = 1; i + 1 < n; ++i) {
        Eigen::Matrix3d d = a[i] + mu * Eigen::Matrix3d::Identity();
        s[i] = -g[i];
        if (i > 1) {
            const Eigen::Matrix3d w = pivot[i - 1].solve(c[i - 1]);  // D_{i−1}⁻¹ C_{i−1}
            d -= c[i - 1].transpose() * w;
            s[i] -= w.transpose() * s[i - 1];
        }
        pivot[i].compute(d);
        if (pivot[i].info() != Eigen::Success) return false;
    }
    for (std::size_t i = n - 2; i >= 1; --i) {
        if (i + 2 < n) s[i] -= c[i] * s[i + 1];
        s[i] = pivot[i].solve(s[i]);
    }
    return true;
}

}  // namespace

namespace detail {

double band_energy(const std::vector<Eigen::Vector3d>& p, double sigma, const std::vector<Eigen::Vector3d>& x) {
    return Band(p, sigma).value(x);
}

std::vector<Eigen::Vector3d> band_gradient(const std::vector<Eigen::Vector3d>& p, double sigma,
                                           const std::vector<Eigen::Vector3d>& x) {
    std::vector<Eigen::Vector3d> g;
    std::vector<Eigen::Matrix3d> a, c;
    Band(p, sigma).derivatives(x, g, a, c);
    g.front().setZero();
    g.back().setZero();
    return g;
}

// Damped Newton steps (Levenberg–Marquardt, with Nielsen's update of the damping μ from the
// ratio of the actual to the predicted decrease). They stop where a step's predicted decrease
// is below the energy's rounding, where no point moves by more than `kStepTolerance` voxels, or
// where a decrease needs damping beyond `kMaxDamping`.
std::vector<Eigen::Vector3d> shortest_band(const std::vector<Eigen::Vector3d>& p, double sigma) {
    if (p.size() < 3) return p;
    constexpr double kStepTolerance = 1e-9, kRelativeDecrease = 1e-13, kMaxDamping = 1e12;
    constexpr int kMaxSteps = 500;
    const Band band(p, sigma);
    std::vector<Eigen::Vector3d> x = p, trial, g, s;
    std::vector<Eigen::Matrix3d> a, c;
    std::vector<Eigen::LLT<Eigen::Matrix3d>> pivot;
    double mu = 1e-3, nu = 2.0;
    double f = band.derivatives(x, g, a, c);
    for (int step = 0; step < kMaxSteps && mu <= kMaxDamping; ++step) {
        if (!damped_newton_step(g, a, c, mu, pivot, s)) {
            mu *= nu;
            nu *= 2.0;
            continue;
        }
        double predicted = 0.0, largest = 0.0;
        trial = x;
        for (std::size_t i = 1; i + 1 < x.size(); ++i) {
            predicted += 0.5 * (mu * s[i].squaredNorm() - g[i].dot(s[i]));
            largest = std::max(largest, s[i].cwiseAbs().maxCoeff());
            trial[i] += s[i];
        }
        if (predicted <= kRelativeDecrease * f || largest <= kStepTolerance) break;
        const double rho = (f - band.value(trial)) / predicted;
        if (rho > 0) {
            x.swap(trial);
            f = band.derivatives(x, g, a, c);
            mu *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
            nu = 2.0;
        } else {
            mu *= nu;
            nu *= 2.0;
        }
    }
    return x;
}

}  // namespace detail

namespace {

Eigen::Vector3d nearest_on_polyline(const std::vector<Eigen::Vector3d>& line, const Eigen::Vector3d& q) {
    Eigen::Vector3d best = line.front();
    double bd = (q - best).squaredNorm();
    for (std::size_t i = 0; i + 1 < line.size(); ++i) {
        const Eigen::Vector3d& a = line[i];
        const Eigen::Vector3d ab = line[i + 1] - a;
        const double len2 = ab.squaredNorm();
        const double t = len2 > 0 ? std::clamp((q - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
        const Eigen::Vector3d c = a + t * ab;
        const double d = (q - c).squaredNorm();
        if (d < bd) {
            bd = d;
            best = c;
        }
    }
    return best;
}

double length_of(const std::vector<Eigen::Vector3d>& line) {
    double l = 0;
    for (std::size_t i = 0; i + 1 < line.size(); ++i) l += (line[i + 1] - line[i]).norm();
    return l;
}

}  // namespace

SmoothingStats smooth_skeleton(SkeletonGraph& graph, const SkeletonAnalysis& analysis, double sigma) {
    SmoothingStats stats;
    if (sigma <= 0) return stats;
    const auto& branches = analysis.branches;
    std::vector<std::vector<Eigen::Vector3d>> moved(branches.size());
    std::vector<double> before(branches.size(), 0.0), after(branches.size(), 0.0), shift(branches.size(), 0.0);
    tbb::parallel_for(std::size_t{0}, branches.size(), [&](std::size_t b) {
        const auto& ids = branches[b].points;
        if (ids.size() < 3) return;
        std::vector<Eigen::Vector3d> p;
        p.reserve(ids.size());
        for (int id : ids) p.push_back(graph.points[static_cast<std::size_t>(id)]);
        const std::vector<Eigen::Vector3d> x = detail::shortest_band(p, sigma);
        before[b] = length_of(p);
        after[b] = length_of(x);
        moved[b].resize(p.size());
        for (std::size_t i = 0; i < p.size(); ++i) {
            const bool end = i == 0 || i + 1 == p.size();
            moved[b][i] = end ? p[i] : nearest_on_polyline(x, p[i]);
            shift[b] = std::max(shift[b], (moved[b][i] - p[i]).norm());
        }
    });
    // Write back in branch order (a point belongs to one branch unless it is a feature point,
    // and feature points do not move).
    for (std::size_t b = 0; b < branches.size(); ++b) {
        if (moved[b].empty()) continue;
        ++stats.branches;
        for (std::size_t i = 1; i + 1 < moved[b].size(); ++i)
            graph.points[static_cast<std::size_t>(branches[b].points[i])] = moved[b][i];
        stats.length_before += before[b];
        stats.length_after += after[b];
        stats.max_move = std::max(stats.max_move, shift[b]);
    }
    return stats;
}

}  // namespace skelseg
