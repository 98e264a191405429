#pragma once
//! Internals of graphcut/curvature.hpp, declared for its tests and benchmarks; not part of the installed API.

#include "graphcut/curvature.hpp"

namespace skelseg::detail {

//! The fit's rank test: degenerate where R's σ_min < kRankTolerance · σ_max.
inline constexpr double kRankTolerance = 1e-9;
//! A certificate that the upper-triangular R passes the rank test without its SVD:
//! σ_max / σ_min ≤ ‖R‖_F ‖R⁻¹‖_F below half the test's limit. False says nothing (the SVD decides).
bool clearly_full_rank(const Eigen::Matrix<double, 5, 5>& R);

}  // namespace skelseg::detail
