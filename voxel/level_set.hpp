#pragma once
//! A closed triangle mesh's narrow-band signed distance, as OpenVDB's meshToLevelSet computes it
//! (the same grid, voxel for voxel), with its first step, the polygon voxelization, on dense
//! arrays. Included by voxel/ sources only (it names OpenVDB types).
//!
//! OpenVDB's voxelization floods each triangle's neighbourhood voxel by voxel and marks the
//! voxels it visited in a scratch tree, cleared every hundred triangles: on this project's meshes
//! (tens of thousands of triangles, each smaller than a voxel) that bookkeeping cost more than
//! the distances. Here each block of triangles floods into dense arrays over its own bounding box
//! and marks visits with the triangle's number. The result is OpenVDB's, exactly: each voxel a
//! triangle's flood reaches keeps the smallest squared distance (as a float) of the triangles that
//! reached it and, of those at that distance, the lowest index; the flood visits the same voxels
//! (a voxel of the triangle's seed, then the 26 neighbours of every voxel within √0.75 of it);
//! distances come from the same closest-point routine with its arguments in the same order;
//! triangles of meshes under a thousand are subdivided the same way. The later steps (sign,
//! self-intersection removal, renormalization, trimming) are OpenVDB's own.

#include <openvdb/openvdb.h>

#include <vector>

namespace skelseg {

//! The narrow-band level set of the closed mesh (world-space points, index triples), half width
//! `half_width` voxels each side: openvdb::tools::meshToLevelSet's grid for the same arguments.
//! Half widths above 2 (where OpenVDB also dilates the band) and meshes with non-finite points go
//! to OpenVDB itself.
openvdb::FloatGrid::Ptr mesh_to_level_set(const openvdb::math::Transform& xform,
                                          const std::vector<openvdb::Vec3s>& points,
                                          const std::vector<openvdb::Vec3I>& triangles, float half_width);

}  // namespace skelseg
