#pragma once
//! Distance from interior voxels to the object's surface, for inscribed-ball radii (the sweep's
//! exclusion spheres and cut zones).

#include "voxel/grid.hpp"

#include <Eigen/Core>

#include <vector>

namespace skelseg {

//! Per voxel of mask.geom: the distance in voxels from an interior voxel's centre to the
//! boundary of the voxelized object (the iso-surface halfway between inside and outside voxel
//! centres), solved by OpenVDB's fast sweeping (fogToSdf); 0 outside.
std::vector<float> interior_distance(const InteriorMask& mask);

//! The distance (as interior_distance gives it) at the voxel nearest p (continuous index
//! coordinates); 0 outside the grid.
double distance_at(const GridGeometry& geom, const std::vector<float>& distance, const Eigen::Vector3d& p);

}  // namespace skelseg
