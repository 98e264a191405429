#include "voxel/volume.hpp"

#include "core/clock.hpp"
#include "voxel/distance.hpp"

#include <tbb/parallel_for.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <stdexcept>

namespace skelseg {

InteriorVolume interior_volume(const InteriorMask& mask, std::optional<VoxelTopology> topology) {
    InteriorVolume v;
    v.mask = mask;
    auto t = Clock::now();
    v.distance = interior_distance(mask);
    v.seconds_distance = seconds_since(t);
    t = Clock::now();
    v.topology = topology ? std::move(*topology) : voxel_topology(mask.geom, mask.inside);
    v.seconds_topology = seconds_since(t);
    return v;
}

double InteriorVolume::radius(const Eigen::Vector3d& p) const {
    return distance_at(mask.geom, distance, p);
}

namespace {

// The medial radius at p (index coordinates) along unit n: see medial_radius.
double medial_radius_at(const InteriorVolume& volume, const Eigen::Vector3d& p, const Eigen::Vector3d& n,
                        double reach) {
    constexpr double kStep = 0.25;
    constexpr double kBehind = 0.8;  // the fast-sweeping distances run up to about 10% short deep inside
    const auto steps = static_cast<int>(reach / kStep);
    double best = 0.0;
    bool entered = false;
    for (int k = 0; k <= steps; ++k) {
        const double s = k * kStep;
        const double d = distance_at(volume.mask.geom, volume.distance, p + s * n);
        if (d <= 0.0) {
            if (entered) break;
            continue;
        }
        entered = true;
        best = std::max(best, std::min(d, s + 0.5));
        // Past the first ball centre on the ray (the local medial radius), or D behind the depth:
        // a ball centred farther would pass here, so holds p only where D ≥ s (less the
        // distances' underestimate); down a fin's plane from its tip D stays at the fin's half
        // thickness and the ray does not run on into the body.
        if (d < best - kDistanceTolerance || d < kBehind * s - 1.0) break;
    }
    return best;
}

}  // namespace

std::vector<double> medial_radius(const InteriorVolume& volume, const std::vector<Eigen::Vector3d>& points,
                                  const std::vector<Eigen::Vector3d>& inward) {
    if (points.size() != inward.size()) throw std::invalid_argument("medial_radius: one normal per point");
    const GridGeometry& geom = volume.mask.geom;
    // No ray goes farther than the grid's diagonal.
    const double reach = Eigen::Vector3d(geom.dims[0], geom.dims[1], geom.dims[2]).norm();
    std::vector<double> radius(points.size(), 0.0);
    tbb::parallel_for(std::size_t{0}, points.size(), [&](std::size_t q) {
        radius[q] = medial_radius_at(volume, geom.to_index(points[q]), inward[q], reach);
    });
    return radius;
}

std::vector<double> triangle_medial_radius(const InteriorVolume& volume, const std::vector<Eigen::Vector3d>& points,
                                           const std::vector<std::array<int, 3>>& triangles, double orientation,
                                           const std::vector<std::uint8_t>& which) {
    if (!which.empty() && which.size() != triangles.size())
        throw std::invalid_argument("triangle_medial_radius: one flag per triangle");
    std::vector<std::size_t> measured;
    std::vector<Eigen::Vector3d> centre, inward;
    for (std::size_t t = 0; t < triangles.size(); ++t) {
        if (!which.empty() && !which[t]) continue;
        const auto& c = triangles[t];
        const Eigen::Vector3d& a = points[static_cast<std::size_t>(c[0])];
        const Eigen::Vector3d& b = points[static_cast<std::size_t>(c[1])];
        const Eigen::Vector3d& d = points[static_cast<std::size_t>(c[2])];
        const Eigen::Vector3d n = (b - a).cross(d - a);
        if (!(n.norm() > 0)) continue;  // a degenerate triangle: no normal, no radius
        measured.push_back(t);
        centre.push_back((a + b + d) / 3.0);
        inward.push_back(-orientation * n.normalized());
    }
    const std::vector<double> r = medial_radius(volume, centre, inward);
    std::vector<double> out(triangles.size(), 0.0);
    for (std::size_t q = 0; q < measured.size(); ++q) out[measured[q]] = r[q];
    return out;
}

}  // namespace skelseg
