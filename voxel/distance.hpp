#pragma once
//! Distance from interior voxels to the object's surface, for inscribed-ball radii (the sweep's
//! exclusion spheres and cut zones).

#include "voxel/grid.hpp"

#include <vector>

namespace skelseg {

//! Per voxel of mask.geom: the distance in voxels from an interior voxel's centre to the
//! boundary of the voxelized object (the iso-surface halfway between inside and outside voxel
//! centres), solved by OpenVDB's fast sweeping (fogToSdf); 0 outside.
std::vector<float> interior_distance(const InteriorMask& mask);

}  // namespace skelseg
