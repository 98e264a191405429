#pragma once
//! Principal curvatures per vertex by local quadric fitting (docs/method.md §7), and the
//! normalized minimal curvature that marks concave feature vertices.
//!
//! At each vertex, the 2-ring neighbours are expressed in a tangent frame of the area-weighted
//! vertex normal and the height field h = a x² + b xy + c y² + d x + e y is fitted by least
//! squares; the principal curvatures are the eigenvalues of the graph's shape operator at the
//! origin. Signs: positive on convex regions of an outward-oriented surface (a sphere of radius r
//! has κ_min = κ_max = 1/r), negative in concave creases. A mesh whose signed volume is negative
//! is treated as inward-oriented and its signs are flipped, so both orientations give the same
//! answer; a part cut from a larger mesh takes that mesh's orientation (see surface_orientation).

#include "core/mesh.hpp"

#include <Eigen/Core>

#include <vector>

namespace skelseg {

//! Principal curvatures per vertex, signed for outward faces.
struct PrincipalCurvatures {
    std::vector<double> kmin;    //!< per vertex, κ_min ≤ κ_max
    std::vector<double> kmax;    //!< per vertex
    double mean_abs = 0.0;       //!< mean of (|κ_min| + |κ_max|) / 2 over the vertices with a fit
    std::size_t fits = 0;        //!< quadric fits made (with a radius, nearby vertices share one)
    std::size_t patch_fits = 0;  //!< of those, fits over the nearby fit centres, not every vertex
};

//! +1 when the faces face outwards, −1 inwards: the sign of the volume enclosed, summed as cones
//! from the area centroid. For a closed mesh that is its signed volume; for an open one it does
//! not depend on where the mesh sits (about the world origin, a convex half-cylinder moved away
//! from it read as inward-facing and concave everywhere).
double surface_orientation(const TriMesh& mesh);

//! Curvatures of every vertex, each from a quadric fit over its neighbourhood: the 2-ring and
//! every vertex within `radius` (world; reached through vertices within it), so that a finer
//! tessellation of the same surface fits the same patch; where the mesh is finer than 3/16 of the
//! radius, a vertex takes the fit of a nearby vertex (its normal within 45°) instead of its own,
//! so the fits grow with the surface's area, not its vertices; where such a shared patch holds 8
//! vertices or more, its fit runs over the patches' centres within the radius instead of every
//! vertex, so each fit's cost is set by the radius, not the tessellation. A vertex with fewer than 5 distinct
//! neighbours (or a degenerate fit) gets 0. `orientation`: ±1 as surface_orientation gives it (a
//! part cut from a mesh passes the mesh's), or 0 to compute it from this mesh.
PrincipalCurvatures principal_curvatures(const TriMesh& mesh, double orientation = 0.0, double radius = 0.0);

//! κ_min divided by the mesh's mean absolute curvature (mean of (|κ_min| + |κ_max|) / 2): scale-free,
//! and stable where most of the surface is cylindrical (κ_min ≈ 0 there, so a mean of |κ_min|
//! alone would turn fitting noise into "features"). 0 on a flat mesh.
std::vector<double> normalized_min_curvature(const PrincipalCurvatures& k);

}  // namespace skelseg
