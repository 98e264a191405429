#pragma once
//! The voxelized object as every stage after voxelize reads it, made once per mesh (or part) and
//! shared by the skeleton and the sweep: the interior mask, each interior voxel's distance to
//! the surface (the inscribed radius) and the interior's topology.

#include "voxel/grid.hpp"
#include "voxel/topology.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

namespace skelseg {

//! The interior with what the skeleton and the sweep read of it, computed once per level.
struct InteriorVolume {
    InteriorMask mask;              //!< the voxels inside
    std::vector<float> distance;    //!< per voxel of mask.geom, voxels (interior_distance); 0 outside
    VoxelTopology topology;         //!< voxel_topology of the mask
    double seconds_distance = 0.0;  //!< seconds of the distances
    double seconds_topology = 0.0;  //!< seconds of the topology

    //! Inscribed radius at p (continuous index coordinates): the distance of the nearest voxel.
    double radius(const Eigen::Vector3d& p) const;
};

//! The medial radius, in voxels, at each surface point: the radius of the largest ball inside
//! the object that touches the surface there. Read along the inward normal as the largest
//! min(D(p + s·n), s + ½) over the depths s (steps of a quarter voxel), D the interior distance:
//! the ball centred s deep holds p while D there is at least s (the half voxel allows for the
//! surface lying between voxel centres). The ray stops where D first falls below the best so far
//! (past the centre of the ball), where D falls behind the depth (D < 0.8 s − 1: no ball centred
//! farther holds p; down a fin's plane from its tip the ray does not run on into the body), or
//! where it leaves the interior. About half the thickness on a sheet or a limb, the radius on a
//! blob (as D gives it: about 10% under the true distance 12 voxels deep).
//! `points`: world; `inward`: unit world normals pointing into the object, one per point.
std::vector<double> medial_radius(const InteriorVolume& volume, const std::vector<Eigen::Vector3d>& points,
                                  const std::vector<Eigen::Vector3d>& inward);

//! medial_radius at each triangle's centroid along its inward normal, in voxels; 0 for a
//! degenerate triangle and for the triangles `which` leaves out (when not empty: one flag per
//! triangle). `points`: world; `orientation`: +1 when the triangles face outwards, −1 inwards.
std::vector<double> triangle_medial_radius(const InteriorVolume& volume, const std::vector<Eigen::Vector3d>& points,
                                           const std::vector<std::array<int, 3>>& triangles, double orientation,
                                           const std::vector<std::uint8_t>& which = {});

//! The distance transform and the topology of a mask (`topology`, where given, is the mask's,
//! already counted).
InteriorVolume interior_volume(const InteriorMask& mask, std::optional<VoxelTopology> topology = std::nullopt);

}  // namespace skelseg
