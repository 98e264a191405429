#include "voxel/distance.hpp"

#include "voxel/vdb_common.hpp"

#include <openvdb/tools/Dense.h>
#include <openvdb/tools/FastSweeping.h>
#include <openvdb/tools/Morphology.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

namespace skelseg {

namespace {

// The interior's voxels by their face neighbours: boundary voxels (one of the six outside, or
// beyond the grid) with the distance OpenVDB's fog initialisation gives them, h / √(4n) for n axes
// with a crossing (the iso-surface at 0.5 lies half a voxel away along each), and the rest, which
// the sweeps solve for, at the largest float.
struct SweepStart {
    std::vector<float> u;         // per voxel, world units; 0 outside
    std::vector<std::size_t> at;  // the voxels to solve for, in storage order
};
SweepStart sweep_start(const InteriorMask& mask, float h) {
    const GridGeometry& g = mask.geom;
    SweepStart s;
    s.u.assign(g.size(), 0.0f);
    auto in = [&](int i, int j, int k) { return g.contains(i, j, k) && mask.inside[g.index(i, j, k)] != 0; };
    for (int k = 0; k < g.dims[2]; ++k)
        for (int j = 0; j < g.dims[1]; ++j)
            for (int i = 0; i < g.dims[0]; ++i) {
                const std::size_t v = g.index(i, j, k);
                if (!mask.inside[v]) continue;
                const int axes = int{!in(i - 1, j, k) || !in(i + 1, j, k)} + int{!in(i, j - 1, k) || !in(i, j + 1, k)} +
                                 int{!in(i, j, k - 1) || !in(i, j, k + 1)};
                if (axes == 0) {
                    s.u[v] = std::numeric_limits<float>::max();
                    s.at.push_back(v);
                    continue;
                }
                float sum = 0.0f;  // as OpenVDB sums it: 1 / d² with d = 0.5 per axis
                for (int a = 0; a < axes; ++a) sum += 1.0f / (0.5f * 0.5f);
                s.u[v] = h / std::sqrt(sum);
            }
    return s;
}

// Godunov's upwind update of one voxel from its face neighbours' distances (world units), the
// one-, two- and three-neighbour solutions of Σ [x − dᵢ]₊² = h² tried in that order; the value
// only decreases. The same operations in the same order as OpenVDB's SweepingKernel.
inline void godunov_update(float* u, std::size_t v, std::ptrdiff_t sy, std::ptrdiff_t sz, float h, float sqrt2h) {
    const auto at = [&](std::ptrdiff_t d) { return u[static_cast<std::size_t>(static_cast<std::ptrdiff_t>(v) + d)]; };
    float d1 = std::min(at(-1), at(1)), d2 = std::min(at(-sy), at(sy)), d3 = std::min(at(-sz), at(sz));
    if (!(d1 < 1000.0f || d2 < 1000.0f || d3 < 1000.0f)) return;  // OpenVDB's test for a known neighbour
    float& value = u[v];
    if (d2 < d1) std::swap(d1, d2);
    if (d3 < d2) std::swap(d2, d3);
    if (d2 < d1) std::swap(d1, d2);
    float update = d1 + h;
    if (update <= d2) {
        value = std::min(value, update);
        return;
    }
    if (d2 <= sqrt2h + d1) {
        const float D = 2.0f * h * h - (d1 - d2) * (d1 - d2);
        update = 0.5f * (d1 + d2 + std::sqrt(D));
        if (update > d2 && update <= d3) {
            value = std::min(value, update);
            return;
        }
    }
    const float d123 = d1 + d2 + d3;
    const float D = d123 * d123 - 3.0f * (d1 * d1 + d2 * d2 + d3 * d3 - h * h);
    if (D >= 0.0f) value = std::min(value, static_cast<float>(1.0 / 3.0) * (d123 + std::sqrt(D)));
}

// A fog volume, 1 inside and 0 outside, active on the interior and one voxel around it (fast
// sweeping solves on the active voxels only): the mask copied in (in parallel, 1 inside), then
// the ring of zeros made active by one dilation over the 26 neighbours.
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

constexpr int kSweepIterations = 3;

}  // namespace

std::vector<float> interior_distance(const InteriorMask& mask) {
    const GridGeometry& g = mask.geom;
    std::vector<float> out(g.size(), 0.0f);
    if (mask.count == 0) return out;
    const auto h = static_cast<float>(g.voxel_size);
    const float sqrt2h = std::sqrt(2.0f) * h;
    SweepStart s = sweep_start(mask, h);
    // The voxels to solve for sorted by each of the four diagonal slice keys i ± j ± k (a voxel's
    // face neighbours lie in the slices either side, so the order within a slice is immaterial).
    const int span = g.dims[0] + g.dims[1] + g.dims[2];
    const auto n = s.at.size();
    std::vector<std::size_t> order(4 * n);
    std::vector<std::size_t> count(static_cast<std::size_t>(2 * span + 1));
    for (int kern = 0; kern < 4; ++kern) {
        const int sj = kern < 2 ? 1 : -1, sk = kern % 2 == 0 ? 1 : -1;
        auto key = [&](std::size_t v) {
            const auto c = g.coords(v);
            const int slice = c[0] + sj * c[1] + sk * c[2] + span;  // in [0, 2 span]
            return static_cast<std::size_t>(slice);
        };
        std::fill(count.begin(), count.end(), 0);
        for (const std::size_t v : s.at) ++count[key(v)];
        std::size_t first = 0;
        for (auto& c : count) first += std::exchange(c, first);
        std::size_t* slot = order.data() + static_cast<std::size_t>(kern) * n;
        for (const std::size_t v : s.at) slot[count[key(v)]++] = v;
    }
    const auto sy = static_cast<std::ptrdiff_t>(g.dims[0]), sz = sy * g.dims[1];
    for (int it = 0; it < kSweepIterations; ++it)
        for (int kern = 0; kern < 4; ++kern) {
            const std::size_t* slot = order.data() + static_cast<std::size_t>(kern) * n;
            for (std::size_t q = 0; q < n; ++q) godunov_update(s.u.data(), slot[q], sy, sz, h, sqrt2h);
            for (std::size_t q = n; q-- > 0;) godunov_update(s.u.data(), slot[q], sy, sz, h, sqrt2h);
        }
    for (std::size_t v = 0; v < g.size(); ++v)
        if (mask.inside[v]) out[v] = static_cast<float>(s.u[v] / g.voxel_size);
    return out;
}

std::vector<float> interior_distance_openvdb(const InteriorMask& mask) {
    init_openvdb();
    const GridGeometry& g = mask.geom;
    std::vector<float> out(g.size(), 0.0f);
    if (mask.count == 0) return out;
    const auto sdf = openvdb::tools::fogToSdf(*interior_fog(mask), 0.5f, kSweepIterations);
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
    const int i = static_cast<int>(std::lround(p.x())), j = static_cast<int>(std::lround(p.y())),
              k = static_cast<int>(std::lround(p.z()));
    return geom.contains(i, j, k) ? distance[geom.index(i, j, k)] : 0.0;
}

}  // namespace skelseg
