#pragma once
//! Critical points of the force field (docs/method.md §3).

#include "voxel/field.hpp"

#include <Eigen/Core>

#include <vector>

namespace skelseg {

//! A critical point's kind by its Jacobian's eigenvalues; Reversal: where a trace turned back.
enum class CriticalType { Attracting, Repelling, Saddle, Reversal };
//! The kind's name in outputs.
const char* to_string(CriticalType t);

//! A zero of the force field.
struct CriticalPoint {
    Eigen::Vector3d position;                  //!< voxel-index coordinates
    CriticalType type = CriticalType::Saddle;  //!< its kind
    Eigen::Vector3d eigenvalues;               //!< real parts, ascending
    Eigen::Matrix3d eigenvectors;              //!< columns, unit, matching eigenvalues (real parts)
};

//! How critical points are found and merged (docs/method.md §3).
struct CriticalPointOptions {
    int max_depth = 20;  //!< subdivision depth
    int min_depth = 1;   //!< levels subdivided whatever Newton finds (every point of a cell is kept)
    //! Sub-cells examined per cell at most, in the recursion's fixed order. Where the field's
    //! zero set is a curve or a sheet (the mid-surface of a thin wall), every level of it straddles
    //! and the subdivision doubles along it down to max_depth; the budget ends that.
    int cell_budget = 1024;
    double merge_distance = 0.5;  //!< voxels: points of one type closer than this are one (single linkage)

    //! Throws ConfigError for a field out of its range (find_critical_points calls it): min_depth
    //! at most 4 (8^depth sub-cells per cell whatever Newton finds), max_depth at most 40,
    //! cell_budget at least 1, merge_distance that of skeleton.merge_distance.
    void validate() const;
};

//! Candidate cells (all corners interior, every component changes sign or vanishes), refined by
//! Newton steps with recursive 2×2×2 subdivision, classified by the Jacobian's eigenvalues, and
//! merged within merge_distance. Parallel over cells; the result is in cell order whatever the thread count.
std::vector<CriticalPoint> find_critical_points(const ForceField& field, const CriticalPointOptions& options = {});

}  // namespace skelseg
