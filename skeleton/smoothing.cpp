#include "skeleton/smoothing.hpp"

#include <ceres/ceres.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace skelseg {
namespace {

// The band's length Σ √(|x_{i+1} − x_i|² + ε) plus the sleeve as a smooth penalty
// w · Σ max(0, |x_i − p_i| − σ)², over the interior points (the ends are fixed). Its gradient is
// analytic; Ceres' line-search solver (L-BFGS) minimises it. A Gauss–Newton least-squares form
// would minimise the sum of squared link lengths instead, which is a spring, not a rubber band.
class Band final : public ceres::FirstOrderFunction {
public:
    Band(const std::vector<Eigen::Vector3d>& p, double sigma) : p_(p), sigma_(sigma) {}
    int NumParameters() const override { return 3 * static_cast<int>(p_.size() - 2); }
    bool Evaluate(const double* x, double* cost, double* gradient) const override {
        const std::size_t n = p_.size();
        auto point = [&](std::size_t i) -> Eigen::Vector3d {
            if (i == 0 || i + 1 == n) return p_[i];
            return Eigen::Vector3d(x[3 * (i - 1)], x[3 * (i - 1) + 1], x[3 * (i - 1) + 2]);
        };
        auto add_grad = [&](std::size_t i, const Eigen::Vector3d& g) {
            if (!gradient || i == 0 || i + 1 == n) return;
            for (int k = 0; k < 3; ++k) gradient[3 * (i - 1) + static_cast<std::size_t>(k)] += g[k];
        };
        if (gradient) std::fill(gradient, gradient + NumParameters(), 0.0);
        double f = 0.0;
        for (std::size_t i = 0; i + 1 < n; ++i) {
            const Eigen::Vector3d d = point(i + 1) - point(i);
            const double len = std::sqrt(d.squaredNorm() + kEps);
            f += len;
            add_grad(i + 1, d / len);
            add_grad(i, -d / len);
        }
        for (std::size_t i = 1; i + 1 < n; ++i) {
            const Eigen::Vector3d d = point(i) - p_[i];
            const double r = d.norm();
            if (r <= sigma_) continue;
            f += kWeight * (r - sigma_) * (r - sigma_);
            add_grad(i, 2.0 * kWeight * (r - sigma_) / r * d);
        }
        *cost = f;
        return true;
    }

private:
    static constexpr double kEps = 1e-10, kWeight = 100.0;
    const std::vector<Eigen::Vector3d>& p_;
    double sigma_;
};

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
        std::vector<double> params;
        for (std::size_t i = 1; i + 1 < p.size(); ++i) params.insert(params.end(), {p[i].x(), p[i].y(), p[i].z()});
        ceres::GradientProblem problem(new Band(p, sigma));
        ceres::GradientProblemSolver::Options options;
        options.max_num_iterations = 1000;
        options.logging_type = ceres::SILENT;
        options.function_tolerance = 1e-12;
        options.gradient_tolerance = 1e-10;
        ceres::GradientProblemSolver::Summary summary;
        ceres::Solve(options, problem, params.data(), &summary);
        std::vector<Eigen::Vector3d> x = p;
        for (std::size_t i = 1; i + 1 < p.size(); ++i)
            x[i] = Eigen::Vector3d(params[3 * (i - 1)], params[3 * (i - 1) + 1], params[3 * (i - 1) + 2]);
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
