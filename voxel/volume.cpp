#include "voxel/volume.hpp"

#include "core/clock.hpp"
#include "voxel/distance.hpp"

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

}  // namespace skelseg
