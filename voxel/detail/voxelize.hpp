#pragma once
//! Internals of voxel/voxelize.hpp, declared for its tests and benchmarks; not part of the installed API.

#include "voxel/voxelize.hpp"

namespace skelseg::detail {

//! How the level set voxelize uses (voxel/level_set.hpp) differs from OpenVDB's meshToLevelSet
//! for the soup (its triangles in voxelize's order) at this voxel size and half width: voxels of
//! the box round the soup (the band and three voxels beyond) whose value (bit for bit) or active
//! state differ, and either grid's leaf and active voxel counts. For the tests.
struct LevelSetDifference {
    std::size_t voxels = 0;     //!< voxels compared
    std::size_t differing = 0;  //!< of them, with another value or active state
    std::size_t leaves = 0, openvdb_leaves = 0;
    std::size_t active = 0, openvdb_active = 0;
};
LevelSetDifference level_set_against_openvdb(const TriangleSoup& soup, double voxel_size, float half_width);

}  // namespace skelseg::detail
