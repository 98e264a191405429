#pragma once
//! The topology of a voxelized object: connected components, cavities, Euler characteristic and
//! genus of each component, counted on the voxel complex the skeleton lives in.

#include "voxel/grid.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace skelseg {

struct VoxelComponent {
    std::size_t voxels = 0;
    long euler = 0;    //!< χ of the component's cubical complex
    int cavities = 0;  //!< enclosed background components (b2)
    int genus = 0;     //!< tunnels (b1) = 1 + cavities − χ
};

struct VoxelTopology {
    std::vector<int> label;                  //!< per voxel of the grid: its component, −1 outside
    std::vector<VoxelComponent> components;  //!< in the order of their first voxel (x fastest)

    //! The component of the interior voxel nearest p (continuous index coordinates; a point in a
    //! background voxel takes its nearest interior face neighbour's), or −1.
    int component_at(const GridGeometry& geom, const Eigen::Vector3d& p) const;
};

//! The cubical complex whose vertices are the interior voxel centres, with an edge between face
//! neighbours, a square where 4 voxels of a 2×2 square are interior and a cube where all 8 of a
//! 2×2×2 block are: the domain where every corner of the force field's trilinear cells is
//! interior. Its components are the 6-connected components of the interior, its cavities the
//! bounded 26-connected components of the background (the connectivity pair (6, 26)); χ =
//! V − E + F − C per component, and genus = b0 + b2 − χ with b0 = 1. A cavity touching several
//! components belongs to the smallest whose bounding box holds the cavity's.
VoxelTopology voxel_topology(const GridGeometry& geom, const std::vector<std::uint8_t>& inside);
inline VoxelTopology voxel_topology(const InteriorMask& mask) { return voxel_topology(mask.geom, mask.inside); }

}  // namespace skelseg
