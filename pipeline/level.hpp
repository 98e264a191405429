#pragma once
//! One level of the segmentation on one mesh (ALGORITHM.md §1–7): the upstream stages (or the
//! stage cache), then the cuts branch by branch. The hierarchy (pipeline/segment.cpp) runs it on
//! the mesh and on each part.

#include "graphcut/boundary.hpp"
#include "pipeline/segment.hpp"

namespace skelseg {

//! A level's labels (0: what is left, 1..: the parts it cut off), cuts and record.
struct LevelRun {
    Labels labels;
    std::vector<CutRecord> cuts;
    SegmentLevel level;
};

//! Segments one level of `mesh`, whose boundary data `bm` is. `level_index`: 0 for the mesh,
//! its depth for a part.
LevelRun segment_level(const TriMesh& mesh, const BoundaryMesh& bm, const SegmentOptions& options, int level_index);

}  // namespace skelseg
