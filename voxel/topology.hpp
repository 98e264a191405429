#pragma once
//! The topology of a voxelized object: connected components, cavities, Euler characteristic and
//! genus of each component, counted on the voxel complex the skeleton lives in.

#include "voxel/grid.hpp"

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <vector>

namespace skelseg {

//! One 6-connected interior component and its topology.
struct VoxelComponent {
    std::size_t voxels = 0;  //!< its voxels
    long euler = 0;          //!< χ of the component's cubical complex
    int cavities = 0;        //!< enclosed background components (b2)
    int genus = 0;           //!< tunnels (b1) = 1 + cavities − χ
};

//! The interior's components and their topology (docs/method.md §1).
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

//! The connected pieces of a surface (triangles sharing a vertex) and the interior component
//! each lies in: the one most of its triangle centroids fall in or next to (ties: the lower).
struct SurfacePieces {
    std::vector<int> piece;              //!< per triangle: its piece, numbered in order of first triangle
    std::vector<int> volume;             //!< per piece: its interior component, −1 where none is near
    std::vector<std::size_t> triangles;  //!< per piece: its triangle count
    std::size_t volumes = 0;             //!< distinct interior components the pieces lie in
};
//! `triangles` as vertex indices (vertices 0..vertex_count−1), `centroids` one per triangle, world.
SurfacePieces surface_pieces(const std::vector<std::array<int, 3>>& triangles, std::size_t vertex_count,
                             const std::vector<Eigen::Vector3d>& centroids, const GridGeometry& geom,
                             const VoxelTopology& topology);
//! The topology of a mask.
inline VoxelTopology voxel_topology(const InteriorMask& mask) {
    return voxel_topology(mask.geom, mask.inside);
}

}  // namespace skelseg
