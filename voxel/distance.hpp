#pragma once
//! Distance from interior voxels to the object's surface, for inscribed-ball radii (the sweep's
//! exclusion spheres and cut zones).

#include "voxel/grid.hpp"

#include <Eigen/Core>

#include <vector>

namespace skelseg {

//! Distances (voxels) closer than this are one distance where a decision compares them: the fast
//! sweep's rounding stays far below it (its floats lie within 2e-5 of OpenVDB's fogToSdf on the
//! test shapes), so no segmentation turns on the distances' last bits.
constexpr double kDistanceTolerance = 1e-4;

//! Per voxel of mask.geom: the distance in voxels from an interior voxel's centre to the
//! boundary of the voxelized object (the iso-surface halfway between inside and outside voxel
//! centres); 0 outside. Zhao's fast sweeping of the eikonal equation (Godunov's upwind update,
//! the eight octant orders, three rounds), in voxel units: the same floats at any voxel size.
std::vector<float> interior_distance(const InteriorMask& mask);

//! The distance (as interior_distance gives it) at the voxel nearest p (continuous index
//! coordinates); 0 outside the grid.
double distance_at(const GridGeometry& geom, const std::vector<float>& distance, const Eigen::Vector3d& p);

//! The distance (as interior_distance gives it) interpolated trilinearly between the eight voxel
//! centres around p (continuous index coordinates; voxels beyond the grid count 0): continuous
//! where distance_at steps, so points in one voxel are told apart.
double interpolated_distance(const GridGeometry& geom, const std::vector<float>& distance, const Eigen::Vector3d& p);

}  // namespace skelseg
