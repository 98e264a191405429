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

namespace detail {

//! The band's energy at x for the branch p (same size, the same ends): its length
//! Σ √(|x_{i+1} − x_i|² + 10⁻¹⁰) plus the sleeve as the penalty 100 · Σ max(0, |x_i − p_i| − σ)²
//! over the interior points.
double band_energy(const std::vector<Eigen::Vector3d>& p, double sigma, const std::vector<Eigen::Vector3d>& x);

//! The gradient of `band_energy` at x (zero at the fixed ends).
std::vector<Eigen::Vector3d> band_gradient(const std::vector<Eigen::Vector3d>& p, double sigma,
                                           const std::vector<Eigen::Vector3d>& x);

//! The minimum of `band_energy` over the interior points, from x = p (damped Newton steps on
//! the energy's block-tridiagonal Hessian).
std::vector<Eigen::Vector3d> shortest_band(const std::vector<Eigen::Vector3d>& p, double sigma);

}  // namespace detail

}  // namespace skelseg
