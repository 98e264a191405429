#include "voxel/field_direct.hpp"

#include <cmath>

namespace skelseg::detail {
namespace {

// x^N by squaring, unrolled at compile time (a loop here would keep the caller from vectorising).
template <int N>
[[gnu::always_inline]] inline double ipow(double x) {
    if constexpr (N == 0) {
        return 1.0;
    } else if constexpr (N % 2 == 0) {
        const double h = ipow<N / 2>(x);
        return h * h;
    } else {
        return x * ipow<N - 1>(x);
    }
}

template <int M>
[[gnu::always_inline]] inline void sum(const double* cx, const double* cy, const double* cz, std::size_t n, double rx,
                                       double ry, double rz, double out[3]) {
    double sx = 0.0, sy = 0.0, sz = 0.0;
#pragma omp simd reduction(+ : sx, sy, sz)
    for (std::size_t s = 0; s < n; ++s) {
        const double dx = rx - cx[s], dy = ry - cy[s], dz = rz - cz[s];
        const double r2 = dx * dx + dy * dy + dz * dz;
        // Branch-free so the loop vectorises: a charge at r itself gets weight 0.
        const double on = r2 > 0.0 ? 1.0 : 0.0;
        const double inv = 1.0 / std::sqrt(r2 > 0.0 ? r2 : 1.0);
        const double w = on * ipow<M + 1>(inv);  // |d|^-(M+1)
        sx += dx * w;
        sy += dy * w;
        sz += dz * w;
    }
    out[0] += sx;
    out[1] += sy;
    out[2] += sz;
}

}  // namespace

// One version per instruction set, chosen at load time by an ifunc resolver; under
// ThreadSanitizer that resolver is instrumented and runs before the sanitizer's runtime exists
// (every program of the Tsan build crashed at load), so that build has the default version only.
#if defined(__SANITIZE_THREAD__)
#define SKELSEG_DIRECT_CLONES
#else
#define SKELSEG_DIRECT_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#endif
SKELSEG_DIRECT_CLONES void direct_force(int m, const double* cx, const double* cy, const double* cz, std::size_t n,
                                        double rx, double ry, double rz, double out[3]) {
    switch (m) {
        case 1:
            sum<1>(cx, cy, cz, n, rx, ry, rz, out);
            return;
        case 2:
            sum<2>(cx, cy, cz, n, rx, ry, rz, out);
            return;
        case 3:
            sum<3>(cx, cy, cz, n, rx, ry, rz, out);
            return;
        case 4:
            sum<4>(cx, cy, cz, n, rx, ry, rz, out);
            return;
        case 5:
            sum<5>(cx, cy, cz, n, rx, ry, rz, out);
            return;
        case 6:
            sum<6>(cx, cy, cz, n, rx, ry, rz, out);
            return;
        case 7:
            sum<7>(cx, cy, cz, n, rx, ry, rz, out);
            return;
        case 8:
            sum<8>(cx, cy, cz, n, rx, ry, rz, out);
            return;
        case 9:
            sum<9>(cx, cy, cz, n, rx, ry, rz, out);
            return;
        case 10:
            sum<10>(cx, cy, cz, n, rx, ry, rz, out);
            return;
        case 11:
            sum<11>(cx, cy, cz, n, rx, ry, rz, out);
            return;
        case 12:
            sum<12>(cx, cy, cz, n, rx, ry, rz, out);
            return;
        default:
            return;
    }
}

}  // namespace skelseg::detail
