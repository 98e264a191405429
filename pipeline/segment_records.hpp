#pragma once
//! What one level run of a segmentation records: each cutting point it tried and what it
//! computed (docs/cli.md: cutting_points.csv, profiles.csv, report.json).

#include "graphcut/boundary.hpp"
#include "skeleton/skeleton.hpp"
#include "sweep/sweep.hpp"
#include "voxel/field.hpp"
#include "voxel/grid.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace skelseg {

//! One cutting point and what became of it.
struct CutRecord {
    int level = 0;                 //!< depth in the hierarchy (several level runs share one)
    std::size_t run = 0;           //!< index into SegmentResult::levels: the level run whose profile it is on
    std::size_t profile = 0;       //!< index into that level run's profiles (none for kind Sheet)
    std::size_t sample = 0;        //!< the profile's sample it lies at (none for kind Sheet)
    CutKind kind = CutKind::Peak;  //!< which rule made it
    Eigen::Vector3d position;      //!< world
    Eigen::Vector3d to_part;       //!< unit
    bool accepted = false;         //!< its cut was kept
    std::string reason;            //!< why not, when rejected
    std::string paired_with;       //!< an accepted pair of lone ring cuts: the other one ("profile P sample S")
    int label = -1;                //!< the part's label, when accepted
    double part_area = 0.0;        //!< the part's area, world units²
    double cut_length = 0.0;       //!< the boundary's length, world units
    double strength = 0.0;         //!< mean normalized κ_min on the boundary (negative: concave)
    double protrusion = 0.0;       //!< part area / cut length²
    //! Indices below are of the input mesh's vertices and faces, at every level.
    std::vector<std::vector<int>> loops;           //!< the boundary's vertex loops
    std::vector<std::uint8_t> loop_open;           //!< per loop: 1 for an open path ending on the part's border
    std::vector<std::array<int, 2>> zone_outline;  //!< zone outline edges as vertex pairs
    double zone_half_width = 0.0;                  //!< d of the zones, world
    std::vector<int> zone_faces;                   //!< faces of the zones (sorted)
    //! The zones' concave feature contours (thinned vertex sets) and what became of each: 0
    //! dropped by the angle test, 1 kept, 2 the one the boundary followed.
    std::vector<std::vector<int>> contours;  //!< the contours' vertices
    std::vector<int> contour_state;          //!< per contour: 0 dropped, 1 kept, 2 followed
};

//! One level run: one part (or the mesh) segmented at one depth, with what it computed.
struct SegmentLevel {
    int level = 0;                           //!< depth in the hierarchy
    int parent_label = -1;                   //!< the part of the level above it refines (−1: the mesh)
    GridGeometry geom;                       //!< the part's voxel grid
    SkeletonResult skeleton;                 //!< the part's skeleton
    std::vector<BranchProfile> profiles;     //!< every swept branch, in processing order
    std::vector<Eigen::Vector3d> cut_world;  //!< accepted cutting points, world
    std::size_t volume_pieces = 1;           //!< pieces of the mesh apart in the volume (each a part of its own)
    bool upstream_cached = false;  //!< voxelize, field and skeleton from the stage cache (cache.dir) or an earlier run
                                   //!< of the same segmentation
    std::shared_ptr<const InteriorMask> mask;  //!< kept with output.grids (level 0 only)
    std::shared_ptr<const ForceField> field;   //!< kept with output.grids (level 0 only)
    double seconds_voxelize = 0;               //!< seconds voxelizing
    double seconds_field = 0;                  //!< seconds computing the field
    double seconds_skeleton = 0;               //!< seconds extracting the skeleton
    double seconds_sweep = 0;                  //!< seconds sweeping branches
    double seconds_boundary = 0;               //!< seconds finding boundaries
    double seconds_graph = 0;                  //!< seconds re-analyzing the skeleton between branches
    double seconds_sheet = 0;                  //!< seconds of the sheet cuts (medial radii and their min cuts)
};

}  // namespace skelseg
