#pragma once
//! Internals of voxel/section.hpp, declared for its tests and benchmarks; not part of the installed API.

#include "voxel/section.hpp"

namespace skelseg::detail {

//! cross_section_area by a cell-by-cell flood (a set of visited cells), for tests.
double cross_section_area_reference(const InteriorMask& mask, const Eigen::Vector3d& p, const Eigen::Vector3d& n);

}  // namespace skelseg::detail
