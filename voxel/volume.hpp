#pragma once
//! The voxelized object as every stage after voxelize reads it, made once per mesh (or part) and
//! shared by the skeleton and the sweep: the interior mask, each interior voxel's distance to
//! the surface (the inscribed radius) and the interior's topology.

#include "voxel/grid.hpp"
#include "voxel/topology.hpp"

#include <Eigen/Core>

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

//! The distance transform and the topology of a mask (`topology`, where given, is the mask's,
//! already counted).
InteriorVolume interior_volume(const InteriorMask& mask, std::optional<VoxelTopology> topology = std::nullopt);

}  // namespace skelseg
