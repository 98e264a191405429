#pragma once
//! One level of the segmentation on one mesh (docs/method.md §1–7): the upstream stages (or the
//! stage cache), then the cuts branch by branch. The hierarchy (pipeline/segment.cpp) runs it on
//! the mesh and on each part.

#include "graphcut/boundary.hpp"
#include "pipeline/segment.hpp"

#include <functional>

namespace skelseg {

//! A level's labels (0: what is left, 1..: the parts it cut off), cuts and record.
struct LevelRun {
    Labels labels;                 //!< one per face of the level's mesh
    std::vector<CutRecord> cuts;   //!< every cutting point it tried
    SegmentLevel level;            //!< what it computed
    double seconds_prepare = 0.0;  //!< the boundary data (curvature, edge weights)
    std::vector<int> unresolved;   //!< labels of surface the voxels do not hold (not refined: no interior)
};

//! The boundary data of a mesh prepared elsewhere (the whole mesh's, which the creases share), or
//! an empty function: the level prepares its own.
using PreparedBoundary = std::function<const BoundaryMesh&()>;

//! The world radius of the curvature fits on `mesh` (contour.radius voxels of the grid
//! voxel.resolution lays over it), for prepare_boundary_mesh.
double curvature_radius(const TriMesh& mesh, const SegmentOptions& options);

//! Throws ConfigError when the level-0 grid of `mesh` at these options would need more memory for
//! its field than field.max_memory_gb allows, the interior bounded by the whole grid: the check
//! segment_mesh makes before any work (compute_field checks the exact interior again).
void check_grid_memory(const TriMesh& mesh, const SegmentOptions& options);

//! Segments one level of `mesh`. `level_index`: 0 for the mesh, its depth for a part;
//! `orientation`: the whole mesh's (surface_orientation). The boundary data of the mesh (its
//! curvature and edge weights) are prepared, or taken from `prepared`, while the upstream stages
//! run: neither reads the other.
LevelRun segment_level(const TriMesh& mesh, double orientation, const SegmentOptions& options, int level_index,
                       const PreparedBoundary& prepared = {});

}  // namespace skelseg
