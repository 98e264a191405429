#pragma once
//! Internals of voxel/distance.hpp, declared for its tests and benchmarks; not part of the installed API.

#include "voxel/distance.hpp"

#include <vector>

namespace skelseg::detail {

//! The same distance by OpenVDB's fogToSdf (a fog volume of the mask, iso-value 0.5, three
//! iterations), in voxels: the reference interior_distance is tested and benchmarked against
//! (where distances stay below 1000 world units).
std::vector<float> interior_distance_openvdb(const InteriorMask& mask);

}  // namespace skelseg::detail
