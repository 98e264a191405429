#pragma once
//! Parts bounded by concave creases, for shapes with no narrowing (beyond the paper).
//!
//! A mechanical part, a bearing or a vase has no skeleton narrowing for the short-cut rule, and
//! people cut it along its concave creases. The faces whose mean normalized κ_min is below the
//! feature threshold are the creases; the surface between them falls into regions; regions
//! smaller than the salience area are merged into the neighbour they share most boundary with,
//! and two regions whose shared boundary is weaker than the salience strength are merged, the
//! weakest first. What is left are the parts, each bounded by a concave crease.

#include "core/labels.hpp"
#include "graphcut/boundary.hpp"

#include <cstddef>
#include <map>
#include <utility>

namespace skelseg {

//! The crease regions' thresholds: the feature contours' and the salience tests' own.
struct CreaseOptions {
    double threshold = -1.0;      //!< crease faces: mean normalized κ_min of the corners below this
    double min_area = 0.01;       //!< a part's area at least this fraction of the mesh's
    double max_strength = -0.25;  //!< a boundary's length-weighted mean normalized κ_min at most this
    //! With given parts only: a region must protrude at least this much (0: no test), measured
    //! as 1 / (4π c), c the length of its area-weighted mean normal — area / boundary length²
    //! exactly for a spherical cap. A flat region (c = 1) cannot pass 0.1: the isoperimetric
    //! bound 1/(4π) ≈ 0.08 — a cup's floor, a table's top face.
    double min_protrusion = 0.0;

    //! Throws ConfigError for a field out of its range (crease_parts calls it).
    void validate() const;
};

//! The surface divided along its concave creases.
struct CreaseResult {
    Labels labels;                 //!< one per face, 0..parts−1 (all 0: no crease divides the surface)
    std::size_t parts = 1;         //!< regions left after merging
    std::size_t crease_faces = 0;  //!< faces on a crease
    std::size_t regions = 0;       //!< regions between the creases before merging
};

//! `within` (optional, one label per face): the regions are found inside each of its parts and
//! merged only with regions of the same part, so every part is divided by its own creases (the
//! areas stay fractions of the whole mesh).
CreaseResult crease_parts(const BoundaryMesh& bm, const CreaseOptions& options = {}, const Labels* within = nullptr);

//! The boundaries between labelled regions: per pair of adjacent labels (a < b), the sum over
//! their shared edges of normalized κ_min (mean of the edge's ends) times length, and of length.
//! Their ratio is the boundary's strength, as the salience rule measures it.
std::map<std::pair<int, int>, std::pair<double, double>> label_boundaries(const BoundaryMesh& bm, const Labels& labels);

}  // namespace skelseg
