#pragma once
//! Distance from interior voxels to the object's surface, for inscribed-ball radii (the sweep's
//! exclusion spheres and cut zones).

#include "voxel/grid.hpp"

#include <Eigen/Core>

#include <vector>

namespace skelseg {

//! Per voxel of mask.geom: the distance in voxels from an interior voxel's centre to the
//! boundary of the voxelized object (the iso-surface halfway between inside and outside voxel
//! centres); 0 outside. The fast sweeping of OpenVDB's fogToSdf (Zhao's scheme: Godunov's upwind
//! update, four diagonal slice orders each way, three iterations), on the dense grid: the same
//! operations in the same order give the same floats, at a tenth of the sparse tree's cost. One
//! difference: OpenVDB takes a neighbour 1000 world units or more away as not yet known, so in a
//! mesh with large coordinates its distances stop growing past 1000 units; here they do not, and
//! the distances in voxels are the same at any scale.
std::vector<float> interior_distance(const InteriorMask& mask);

//! The distance (as interior_distance gives it) at the voxel nearest p (continuous index
//! coordinates); 0 outside the grid.
double distance_at(const GridGeometry& geom, const std::vector<float>& distance, const Eigen::Vector3d& p);

}  // namespace skelseg
