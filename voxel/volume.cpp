#include "voxel/volume.hpp"

#include "voxel/distance.hpp"

#include <chrono>

namespace skelseg {

InteriorVolume interior_volume(const InteriorMask& mask, std::optional<VoxelTopology> topology) {
    using Clock = std::chrono::steady_clock;
    InteriorVolume v;
    v.mask = mask;
    auto t = Clock::now();
    v.distance = interior_distance(mask);
    v.seconds_distance = std::chrono::duration<double>(Clock::now() - t).count();
    t = Clock::now();
    v.topology = topology ? std::move(*topology) : voxel_topology(mask.geom, mask.inside);
    v.seconds_topology = std::chrono::duration<double>(Clock::now() - t).count();
    return v;
}

double InteriorVolume::radius(const Eigen::Vector3d& p) const {
    return distance_at(mask.geom, distance, p);
}

}  // namespace skelseg
