#include "voxel/distance.hpp"
#include "voxel/detail/distance.hpp"

#include "voxel/vdb_common.hpp"

#include <openvdb/tools/Dense.h>
#include <openvdb/tools/FastSweeping.h>
#include <openvdb/tools/Morphology.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <utility>

namespace skelseg {

namespace {

// The start value of the voxels to solve for: no distance known yet.
constexpr float kUnknown = std::numeric_limits<float>::max();

// The interior as the sweeps see it: its voxels numbered in storage order, each one's distance
// (world units), and for the voxels the sweeps solve for, the numbers of their six face neighbours
// (all interior: a voxel with a face neighbour outside, or beyond the grid, is a boundary voxel).
// Boundary voxels start at OpenVDB's fog initialisation, h / √(4n) for n axes with a crossing
// (the iso-surface at 0.5 lies half a voxel away along each); the rest at the largest float.
struct SweepDomain {
    std::vector<std::size_t> voxel;                        // per number, its grid index
    std::vector<float> u;                                  // per number
    std::vector<std::uint32_t> solved;                     // the numbers solved for, in storage order
    std::vector<std::array<std::uint32_t, 6>> neighbours;  // per solved voxel: −x, +x, −y, +y, −z, +z
};
SweepDomain sweep_domain(const InteriorMask& mask, float h) {
    const GridGeometry& g = mask.geom;
    SweepDomain d;
    // Only interior entries are written and read: left uninitialised (no pass over the grid).
    const std::unique_ptr<std::uint32_t[]> number(new std::uint32_t[g.size()]);
    for (std::size_t v = 0; v < g.size(); ++v)
        if (mask.inside[v]) {
            number[v] = static_cast<std::uint32_t>(d.voxel.size());
            d.voxel.push_back(v);
        }
    d.u.resize(d.voxel.size());
    auto in = [&](int i, int j, int k) { return g.contains(i, j, k) && mask.inside[g.index(i, j, k)] != 0; };
    for (std::size_t q = 0; q < d.voxel.size(); ++q) {
        const auto [i, j, k] = g.coords(d.voxel[q]);
        const int axes = int{!in(i - 1, j, k) || !in(i + 1, j, k)} + int{!in(i, j - 1, k) || !in(i, j + 1, k)} +
                         int{!in(i, j, k - 1) || !in(i, j, k + 1)};
        if (axes == 0) {
            d.u[q] = kUnknown;
            d.solved.push_back(static_cast<std::uint32_t>(q));
            d.neighbours.push_back({number[g.index(i - 1, j, k)], number[g.index(i + 1, j, k)],
                                    number[g.index(i, j - 1, k)], number[g.index(i, j + 1, k)],
                                    number[g.index(i, j, k - 1)], number[g.index(i, j, k + 1)]});
            continue;
        }
        float sum = 0.0f;  // as OpenVDB sums it: 1 / d² with d = 0.5 per axis
        for (int a = 0; a < axes; ++a) sum += 1.0f / (0.5f * 0.5f);
        d.u[q] = h / std::sqrt(sum);
    }
    return d;
}

// Godunov's upwind update of one voxel from its face neighbours' distances (world units), the
// one-, two- and three-neighbour solutions of Σ [x − dᵢ]₊² = h² tried in that order; the value
// only decreases. The same operations in the same order as OpenVDB's SweepingKernel.
inline void godunov_update(float* u, std::uint32_t self, const std::array<std::uint32_t, 6>& n, float h, float sqrt2h) {
    float d1 = std::min(u[n[0]], u[n[1]]), d2 = std::min(u[n[2]], u[n[3]]), d3 = std::min(u[n[4]], u[n[5]]);
    if (!(d1 < kUnknown || d2 < kUnknown || d3 < kUnknown)) return;  // no neighbour known yet
    float& value = u[self];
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
    SweepDomain d = sweep_domain(mask, h);
    // The solved voxels in each of the four diagonal slice orders i ± j ± k (a voxel's face
    // neighbours lie in the slices either side, so the order within a slice is immaterial), each
    // order with its own copy of the neighbour numbers, read front to back and back to front.
    const int span = g.dims[0] + g.dims[1] + g.dims[2];
    const std::size_t n = d.solved.size();
    struct Step {
        std::uint32_t self;
        std::array<std::uint32_t, 6> n;
    };
    std::vector<std::array<int, 3>> at(n);
    for (std::size_t q = 0; q < n; ++q) at[q] = g.coords(d.voxel[d.solved[q]]);
    std::array<std::vector<Step>, 4> order;
    tbb::parallel_for(0, 4, [&](int kern) {
        const int sj = kern < 2 ? 1 : -1, sk = kern % 2 == 0 ? 1 : -1;
        auto key = [&](std::size_t q) {
            const int slice = at[q][0] + sj * at[q][1] + sk * at[q][2] + span;  // in [0, 2 span]
            return static_cast<std::size_t>(slice);
        };
        std::vector<std::size_t> count(static_cast<std::size_t>(2 * span + 1), 0);
        for (std::size_t q = 0; q < n; ++q) ++count[key(q)];
        std::size_t first = 0;
        for (auto& c : count) first += std::exchange(c, first);
        auto& steps = order[static_cast<std::size_t>(kern)];
        steps.resize(n);
        for (std::size_t q = 0; q < n; ++q) steps[count[key(q)]++] = {d.solved[q], d.neighbours[q]};
    });
    float* u = d.u.data();
    for (int it = 0; it < kSweepIterations; ++it)
        for (const auto& steps : order) {
            for (const Step& s : steps) godunov_update(u, s.self, s.n, h, sqrt2h);
            for (auto s = steps.rbegin(); s != steps.rend(); ++s) godunov_update(u, s->self, s->n, h, sqrt2h);
        }
    for (std::size_t q = 0; q < d.voxel.size(); ++q) out[d.voxel[q]] = static_cast<float>(d.u[q] / g.voxel_size);
    return out;
}

std::vector<float> detail::interior_distance_openvdb(const InteriorMask& mask) {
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
    const int i = nearest_index(p.x()), j = nearest_index(p.y()), k = nearest_index(p.z());
    return geom.contains(i, j, k) ? distance[geom.index(i, j, k)] : 0.0;
}

}  // namespace skelseg
