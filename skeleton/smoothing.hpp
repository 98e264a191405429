#pragma once
//! The rubber band in a sleeve (docs/method.md §4): each branch of the skeleton is replaced by the
//! shortest polyline that stays within a ball of radius σ around each of its points, and every
//! point is moved to its nearest point on that polyline. Feature points (branch ends) stay put,
//! so the graph's topology and every branch's ends are unchanged.

#include "skeleton/skeleton_graph.hpp"

namespace skelseg {

//! What the smoothing did.
struct SmoothingStats {
    std::size_t branches = 0;    //!< branches smoothed
    double max_move = 0.0;       //!< largest point displacement, voxels
    double length_before = 0.0;  //!< total branch length, voxels
    double length_after = 0.0;   //!< total branch length, voxels
};

//! Smooths the branches of `analysis` (computed on `graph`) in place, with sleeve radius
//! `sigma` voxels. Each branch is an independent problem, solved in parallel (the result does
//! not depend on the thread count).
SmoothingStats smooth_skeleton(SkeletonGraph& graph, const SkeletonAnalysis& analysis, double sigma);

}  // namespace skelseg
