#pragma once
// The direct sum's inner loop, private to voxel/ (compiled with -fopenmp-simd, cloned for AVX2).

#include <cstddef>

namespace skelseg::detail {

//! out += Σ_s (r − c_s) / |r − c_s|^(m+1) over n charges given as coordinate arrays; a charge at
//! r itself contributes nothing. m in [1, 12].
void direct_force(int m, const double* cx, const double* cy, const double* cz, std::size_t n, double rx, double ry,
                  double rz, double out[3]);

}  // namespace skelseg::detail
