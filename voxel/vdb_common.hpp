#pragma once
//! OpenVDB helpers private to voxel/ (.cpp files only: OpenVDB headers are slow to compile).

#include "voxel/grid.hpp"

#include <openvdb/openvdb.h>

#include <filesystem>

namespace skelseg {

//! openvdb::initialize(), once per process.
void init_openvdb();

//! The linear transform that maps index offset + (i, j, k) of geom to its world position.
openvdb::math::Transform::Ptr transform_of(const GridGeometry& geom);

//! openvdb::Coord of dense voxel (i, j, k).
inline openvdb::Coord coord_of(const GridGeometry& g, int i, int j, int k) {
    return {g.offset[0] + i, g.offset[1] + j, g.offset[2] + k};
}

//! Writes grids to a .vdb file atomically.
void write_grids_atomically(const std::filesystem::path& path, const openvdb::GridPtrVec& grids);

}  // namespace skelseg
