#include "voxel/distance.hpp"
#include "voxel/detail/distance.hpp"

#include "voxel/vdb_common.hpp"

#include <openvdb/tools/Dense.h>
#include <openvdb/tools/FastSweeping.h>
#include <openvdb/tools/Morphology.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <utility>

namespace skelseg {

namespace {

// Fast sweeping (Zhao, "A fast sweeping method for Eikonal equations", 2005) on the interior
// voxels, in voxel units: the distance u to the iso-surface solves |∇u| = 1 by Godunov's upwind
// discretisation, relaxed voxel by voxel (Gauss–Seidel) in the eight octant orders of the grid.
// Working in voxels rather than world units keeps the floats the same at any voxel size, and a
// wall's centres at exact half-integers (0.5, 1.5, ...).
//
// Voxels with a face neighbour outside (or beyond the grid) are fixed: the iso-surface crosses
// each of their n axes with a crossing half a voxel away, so the surface near them is the plane
// through those n crossings, at (1/2)/√n from the centre. The others start unknown and only ever
// decrease.

// A solved voxel: its number and its six face neighbours' numbers (−x, +x, −y, +y, −z, +z).
struct Solved {
    std::uint32_t self;
    std::array<std::uint32_t, 6> n;
};

// The interior numbered in storage order, each number's distance, and the solved voxels in
// storage order with the range of them in each grid row (j, k).
struct SweepDomain {
    std::vector<std::size_t> voxel;  // per number, its grid index
    std::vector<float> u;            // per number
    std::vector<Solved> solved;      // in storage order
    std::vector<std::size_t> row;    // solved voxels of row j + ny·k: [row[r], row[r + 1])
};

SweepDomain sweep_domain(const InteriorMask& mask) {
    const GridGeometry& g = mask.geom;
    SweepDomain d;
    // Only interior entries are written and read: left uninitialised (no pass over the grid).
    const std::unique_ptr<std::uint32_t[]> number(new std::uint32_t[g.size()]);
    d.voxel.reserve(mask.count);
    for (std::size_t v = 0; v < g.size(); ++v)
        if (mask.inside[v]) {
            number[v] = static_cast<std::uint32_t>(d.voxel.size());
            d.voxel.push_back(v);
        }
    d.u.assign(d.voxel.size(), 0.0f);
    const std::size_t rows = static_cast<std::size_t>(g.dims[1]) * static_cast<std::size_t>(g.dims[2]);
    d.row.assign(rows + 1, 0);
    auto in = [&](int i, int j, int k) { return g.contains(i, j, k) && mask.inside[g.index(i, j, k)] != 0; };
    for (std::size_t q = 0; q < d.voxel.size(); ++q) {
        const auto [i, j, k] = g.coords(d.voxel[q]);
        int crossed = 0;  // axes with a neighbour outside
        crossed += !in(i - 1, j, k) || !in(i + 1, j, k);
        crossed += !in(i, j - 1, k) || !in(i, j + 1, k);
        crossed += !in(i, j, k - 1) || !in(i, j, k + 1);
        if (crossed > 0) {
            d.u[q] = 0.5f / std::sqrt(static_cast<float>(crossed));
            continue;
        }
        d.u[q] = std::numeric_limits<float>::infinity();
        d.solved.push_back(
            {static_cast<std::uint32_t>(q),
             {number[g.index(i - 1, j, k)], number[g.index(i + 1, j, k)], number[g.index(i, j - 1, k)],
              number[g.index(i, j + 1, k)], number[g.index(i, j, k - 1)], number[g.index(i, j, k + 1)]}});
        ++d.row[static_cast<std::size_t>(j) + static_cast<std::size_t>(g.dims[1]) * static_cast<std::size_t>(k) + 1];
    }
    for (std::size_t r = 0; r < rows; ++r) d.row[r + 1] += d.row[r];
    return d;
}

// The upwind solution at a voxel from the smaller known value along each axis: with those values
// sorted, a ≤ b ≤ c, the root x of Σ (x − aᵢ)² = 1 over the first m of them, for the least m
// whose root does not exceed the next value (the characteristic comes from those m axes only).
// For m = 1 the root is a + 1.
inline float upwind(float a, float b, float c) {
    if (b < a) std::swap(a, b);
    if (c < b) std::swap(b, c);
    if (b < a) std::swap(a, b);
    const float one = a + 1.0f;
    if (one <= b) return one;
    // The root over m axes is (Σaᵢ + √D) / m with D = m − Σ_{i<j} (aᵢ − aⱼ)², the discriminant
    // written by differences: it does not cancel where the values are close.
    const float ab = a - b, ac = a - c, bc = b - c;
    const float two = (a + b + std::sqrt(std::max(2.0f - ab * ab, 0.0f))) / 2.0f;
    if (two <= c) return two;
    return (a + b + c + std::sqrt(std::max(3.0f - (ab * ab + ac * ac + bc * bc), 0.0f))) / 3.0f;
}

// One sweep: the solved voxels relaxed in the octant order (sx, sy, sz) (+1 ascending along an
// axis, −1 descending): rows by k then j in their directions, each row's voxels along x in its
// own. Each voxel then sees this sweep's values from the neighbours behind it on every axis.
void sweep(SweepDomain& d, const GridGeometry& g, std::array<int, 3> sign) {
    float* u = d.u.data();
    auto relax = [&](const Solved& s) {
        const float a = std::min(u[s.n[0]], u[s.n[1]]), b = std::min(u[s.n[2]], u[s.n[3]]),
                    c = std::min(u[s.n[4]], u[s.n[5]]);
        // The root exceeds the smallest neighbour's value: none below the voxel's, no change.
        if (!(std::min({a, b, c}) < u[s.self])) return;
        u[s.self] = std::min(u[s.self], upwind(a, b, c));
    };
    const int ny = g.dims[1], nz = g.dims[2];
    for (int kk = 0; kk < nz; ++kk) {
        const int k = sign[2] > 0 ? kk : nz - 1 - kk;
        for (int jj = 0; jj < ny; ++jj) {
            const int j = sign[1] > 0 ? jj : ny - 1 - jj;
            const std::size_t r =
                static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * static_cast<std::size_t>(k);
            const std::size_t first = d.row[r], last = d.row[r + 1];
            if (sign[0] > 0)
                for (std::size_t q = first; q < last; ++q) relax(d.solved[q]);
            else
                for (std::size_t q = last; q-- > first;) relax(d.solved[q]);
        }
    }
}

// Three rounds of the eight octant orders, each followed by its opposite, converge on the shapes
// segmented here (a characteristic that turns more than that many times is rare in a solid).
constexpr int kSweepRounds = 3;

// A fog volume, 1 inside and 0 outside, active on the interior and one voxel around it (OpenVDB's
// fast sweeping solves on the active voxels only): the mask copied in (1 inside), then the ring of
// zeros made active by one dilation over the 26 neighbours.
openvdb::FloatGrid::Ptr interior_fog(const InteriorMask& mask) {
    const GridGeometry& g = mask.geom;
    auto fog = openvdb::FloatGrid::create(0.0f);
    fog->setTransform(transform_of(g));
    const openvdb::CoordBBox box(coord_of(g, 0, 0, 0), coord_of(g, g.dims[0] - 1, g.dims[1] - 1, g.dims[2] - 1));
    const openvdb::tools::Dense<const std::uint8_t, openvdb::tools::LayoutXYZ> dense(box, mask.inside.data());
    openvdb::tools::copyFromDense(dense, *fog, 0.0f);
    // Whole leaves of interior become tiles in the copy; they are voxels again, as the sweep needs.
    openvdb::tools::dilateActiveValues(fog->tree(), 1, openvdb::tools::NN_FACE_EDGE_VERTEX,
                                       openvdb::tools::EXPAND_TILES);
    fog->tree().voxelizeActiveTiles();
    return fog;
}

}  // namespace

std::vector<float> interior_distance(const InteriorMask& mask) {
    const GridGeometry& g = mask.geom;
    std::vector<float> out(g.size(), 0.0f);
    if (mask.count == 0) return out;
    SweepDomain d = sweep_domain(mask);
    static constexpr std::array<std::array<int, 3>, 8> kOctants{
        {{1, 1, 1}, {-1, -1, -1}, {1, 1, -1}, {-1, -1, 1}, {1, -1, 1}, {-1, 1, -1}, {1, -1, -1}, {-1, 1, 1}}};
    for (int round = 0; round < kSweepRounds; ++round)
        for (const auto& octant : kOctants) sweep(d, g, octant);
    for (std::size_t q = 0; q < d.voxel.size(); ++q) out[d.voxel[q]] = d.u[q];
    return out;
}

std::vector<float> detail::interior_distance_openvdb(const InteriorMask& mask) {
    init_openvdb();
    const GridGeometry& g = mask.geom;
    std::vector<float> out(g.size(), 0.0f);
    if (mask.count == 0) return out;
    const auto sdf = openvdb::tools::fogToSdf(*interior_fog(mask), 0.5f, kSweepRounds);
    const auto sacc = sdf->getConstAccessor();
    for (std::size_t v = 0; v < g.size(); ++v) {
        if (!mask.inside[v]) continue;
        const auto [i, j, k] = g.coords(v);
        const float d = std::abs(sacc.getValue(coord_of(g, i, j, k)));
        out[v] = std::isfinite(d) ? static_cast<float>(d / g.voxel_size) : 0.0f;
    }
    return out;
}

double distance_at(const GridGeometry& geom, const std::vector<float>& distance, const Eigen::Vector3d& p) {
    const int i = nearest_index(p.x()), j = nearest_index(p.y()), k = nearest_index(p.z());
    return geom.contains(i, j, k) ? distance[geom.index(i, j, k)] : 0.0;
}

double interpolated_distance(const GridGeometry& geom, const std::vector<float>& distance, const Eigen::Vector3d& p) {
    const Eigen::Vector3d lo = p.array().floor();
    const Eigen::Vector3d f = p - lo;
    double sum = 0.0;
    for (int c = 0; c < 8; ++c) {
        const std::array<int, 3> at{static_cast<int>(lo.x()) + (c & 1), static_cast<int>(lo.y()) + ((c >> 1) & 1),
                                    static_cast<int>(lo.z()) + ((c >> 2) & 1)};
        if (!geom.contains(at[0], at[1], at[2])) continue;
        const double w = ((c & 1) != 0 ? f.x() : 1.0 - f.x()) * ((c & 2) != 0 ? f.y() : 1.0 - f.y()) *
                         ((c & 4) != 0 ? f.z() : 1.0 - f.z());
        sum += w * static_cast<double>(distance[geom.index(at[0], at[1], at[2])]);
    }
    return sum;
}

}  // namespace skelseg
