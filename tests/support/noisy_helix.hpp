#pragma once
// A skeleton branch for the smoothing's tests and bench: a helix of radius 3 and pitch 0.4 per
// unit of its parameter, points 0.3 voxels apart along the parameter, each coordinate jittered
// uniformly by up to `jitter` voxels.

#include <Eigen/Core>

#include <cmath>
#include <random>
#include <vector>

namespace skelseg::test {

inline std::vector<Eigen::Vector3d> noisy_helix(std::size_t n, double jitter, std::mt19937& rng) {
    std::uniform_real_distribution<double> offset(-jitter, jitter);
    std::vector<Eigen::Vector3d> p;
    p.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
        const double t = 0.3 * static_cast<double>(i);
        p.emplace_back(3.0 * std::cos(t / 3.0) + offset(rng), 3.0 * std::sin(t / 3.0) + offset(rng),
                       0.4 * t + offset(rng));
    }
    return p;
}

}  // namespace skelseg::test
