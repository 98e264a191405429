#pragma once
//! Internals of skeleton/smoothing.hpp, declared for its tests and benchmarks; not part of the installed API.

#include "skeleton/smoothing.hpp"

namespace skelseg::detail {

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

}  // namespace skelseg::detail
