#include "voxel/level_set.hpp"

#include <openvdb/math/Proximity.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/Prune.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>

// The steps after the voxelization are OpenVDB 10's meshToVolume, called in its order; another
// major version may change them, so it gets OpenVDB's own function.
#if OPENVDB_LIBRARY_MAJOR_VERSION_NUMBER == 10
#define SKELSEG_DENSE_VOXELIZATION 1
#else
#define SKELSEG_DENSE_VOXELIZATION 0
#endif

namespace skelseg {
namespace {

using openvdb::Coord;
using openvdb::Int32;
using openvdb::Vec3d;
using openvdb::Vec3I;
using openvdb::Vec3s;
using FloatTree = openvdb::FloatTree;
using Int32Tree = FloatTree::ValueConverter<Int32>::Type;
using FloatLeaf = FloatTree::LeafNodeType;
using Mesh = openvdb::tools::QuadAndTriangleDataAdapter<Vec3s, Vec3I>;

const Int32 kNoPrim = Int32(openvdb::util::INVALID_IDX);
constexpr float kFar = std::numeric_limits<float>::max();
// OpenVDB's limits: polygons are subdivided in meshes under this many, and a triangle spans
// 2 × (leaf width) voxels per subdivision.
constexpr std::size_t kPolygonLimit = 1000;
constexpr double kSubdivisionSpan = 2.0 * FloatLeaf::DIM;
// A voxel within √0.75 of a triangle (squared distance, voxel units) spreads its flood.
constexpr double kSpread = 0.75;
// Triangles per block: each block floods into arrays over its own bounding box.
constexpr std::size_t kBlock = 2048;
// Boxes above this many voxels (2 GiB of join arrays) go to OpenVDB's sparse voxelization.
constexpr std::size_t kMostVoxels = std::size_t{1} << 28;

struct Triangle {
    Vec3d a, b, c;
    Int32 index;
};

// A box of voxels, x fastest; `lo` its lowest corner.
struct DenseBox {
    Coord lo;
    std::array<std::int64_t, 3> n{};

    std::size_t size() const { return static_cast<std::size_t>(n[0] * n[1] * n[2]); }
    std::size_t at(const Coord& c) const {
        return static_cast<std::size_t>((c.x() - lo.x()) + n[0] * ((c.y() - lo.y()) + n[1] * (c.z() - lo.z())));
    }
};

// The voxels within reach of points [first, last) of the index-space triangles: a flood's
// voxels lie within √0.75 of its triangle or are face, edge or corner neighbours of such voxels
// (or of the seed, a corner of the voxel cell holding the first vertex): 3 voxels cover both.
DenseBox box_around(const Mesh& mesh, std::size_t first, std::size_t last) {
    Vec3d lo(std::numeric_limits<double>::max()), hi(std::numeric_limits<double>::lowest());
    for (std::size_t f = first; f < last; ++f)
        for (std::size_t v = 0; v < 3; ++v) {
            Vec3d p;
            mesh.getIndexSpacePoint(f, v, p);
            for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
        }
    DenseBox box;
    box.lo = Coord(static_cast<int>(std::floor(lo.x())) - 3, static_cast<int>(std::floor(lo.y())) - 3,
                   static_cast<int>(std::floor(lo.z())) - 3);
    for (int a = 0; a < 3; ++a)
        box.n[static_cast<std::size_t>(a)] = static_cast<std::int64_t>(std::ceil(hi[a])) + 3 - box.lo[a] + 1;
    return box;
}

// What the floods of some triangles left: per voxel the smallest squared distance and the lowest
// index of the triangles at it (kNoPrim: not reached).
struct Reached {
    DenseBox box;
    std::vector<float> dist;
    std::vector<Int32> prim;

    void reset(const DenseBox& b) {
        box = b;
        dist.assign(b.size(), kFar);
        prim.assign(b.size(), kNoPrim);
    }
    // A triangle's squared distance at voxel v: OpenVDB's update of its distance and index trees.
    void update(std::size_t v, float d, Int32 index) {
        if (d < dist[v]) {
            dist[v] = d;
            prim[v] = index;
        } else if (d == dist[v]) {
            prim[v] = std::min(prim[v], index);
        }
    }
    // Joins the floods of another block (its box inside this one's), as OpenVDB joins the
    // threads' trees: the smaller distance, the lower index at equal ones.
    void merge(const Reached& other) {
        const DenseBox& b = other.box;
        std::size_t from = 0;
        for (std::int64_t z = 0; z < b.n[2]; ++z)
            for (std::int64_t y = 0; y < b.n[1]; ++y) {
                const std::size_t to =
                    box.at(Coord(b.lo.x(), static_cast<int>(b.lo.y() + y), static_cast<int>(b.lo.z() + z)));
                for (std::int64_t x = 0; x < b.n[0]; ++x, ++from)
                    if (other.prim[from] != kNoPrim)
                        update(to + static_cast<std::size_t>(x), other.dist[from], other.prim[from]);
            }
    }
};

// A lower bound of the squared distance from a point to a triangle: the larger of the distance to
// its plane and the distance to the ball round its centroid through its farthest vertex, both
// shrunk by far more than their rounding.
class Bound {
public:
    Bound() = default;
    explicit Bound(const Triangle& t) : centre_((t.a + t.b + t.c) / 3.0) {
        radius_ = std::sqrt(
            std::max({(t.a - centre_).lengthSqr(), (t.b - centre_).lengthSqr(), (t.c - centre_).lengthSqr()}));
        radius_ = radius_ * (1.0 + 1e-9) + 1e-9;
        const Vec3d n = (t.b - t.a).cross(t.c - t.a);
        const double len = n.length();
        if (len > 1e-12 * (1.0 + radius_ * radius_)) {
            normal_ = n / len;
            offset_ = normal_.dot(t.a);
        }
    }
    double below(const Vec3d& p) const {
        const double to_ball = std::max(0.0, (p - centre_).length() - radius_);
        const double to_plane = std::max(0.0, std::abs(normal_.dot(p) - offset_) * (1.0 - 1e-9) - 1e-9);
        const double d = std::max(to_ball, to_plane);
        return d * d;
    }

private:
    Vec3d centre_{0.0}, normal_{0.0};
    double radius_ = 0.0, offset_ = 0.0;
};

// One thread's floods of a block of triangles, OpenVDB's VoxelizePolygons on dense arrays.
class Flood {
public:
    void reset(const DenseBox& box) {
        reached_.reset(box);
        visited_.assign(box.size(), 0);
        stamp_ = 0;
        const auto nx = box.n[0], nxy = box.n[0] * box.n[1];
        std::size_t k = 0;
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                    if (dx != 0 || dy != 0 || dz != 0) {
                        step_[k] = dx + nx * dy + nxy * dz;
                        offset_[k++] = Coord(dx, dy, dz);
                    }
    }
    const Reached& reached() const { return reached_; }

    // OpenVDB's evalTriangle: triangles of small meshes spanning more than 16 voxels are split
    // at their edges' midpoints, each quarter flooded on its own (same index).
    void triangle(const Triangle& t, std::size_t polygons) {
        const int subdivisions = polygons < kPolygonLimit ? subdivision_count(t) : 0;
        if (subdivisions <= 0)
            flood(t);
        else
            split(t, subdivisions, polygons);
    }

private:
    static int subdivision_count(const Triangle& t) {
        double span = 0.0;
        for (int a = 0; a < 3; ++a)
            span =
                std::max(span, std::max(t.a[a], std::max(t.b[a], t.c[a])) - std::min(t.a[a], std::min(t.b[a], t.c[a])));
        return static_cast<int>(span / kSubdivisionSpan);
    }

    void split(const Triangle& t, int subdivisions, std::size_t polygons) {
        subdivisions -= 1;
        polygons *= 4;
        const Vec3d ac = (t.a + t.c) * 0.5, bc = (t.b + t.c) * 0.5, ab = (t.a + t.b) * 0.5;
        const std::array<Triangle, 4> parts{Triangle{t.a, ab, ac, t.index}, Triangle{ab, bc, ac, t.index},
                                            Triangle{ab, t.b, bc, t.index}, Triangle{ac, bc, t.c, t.index}};
        for (const Triangle& p : parts)
            if (subdivisions <= 0 || polygons >= kPolygonLimit)
                flood(p);
            else
                split(p, subdivisions, polygons);
    }

    // The squared distance from voxel centre ijk to t, as OpenVDB computes it; true where it
    // spreads the flood.
    bool update(const Coord& ijk, std::size_t v, const Triangle& t) {
        Vec3d uvw;
        const Vec3d centre(ijk[0], ijk[1], ijk[2]);
        // Where the triangle is surely farther than both the voxel's distance so far and the
        // spreading radius, its distance would change nothing: neither computed nor stored.
        const float known = std::max(reached_.dist[v], static_cast<float>(kSpread));
        if (bound_.below(centre) > static_cast<double>(known) * (1.0 + 1e-5) + 1e-9) return false;
        const auto d = static_cast<float>(
            (centre - openvdb::math::closestPointOnTriangleToPoint(t.a, t.c, t.b, centre, uvw)).lengthSqr());
        if (std::isnan(d)) return false;
        reached_.update(v, d, t.index);
        return !(d > kSpread);
    }

    // The flood from the seed, the voxel at the first vertex's cell corner: every voxel reached
    // gets its distance; those within √0.75 pass the flood to their 26 neighbours.
    void flood(const Triangle& t) {
        ++stamp_;
        bound_ = Bound(t);
        const DenseBox& box = reached_.box;
        const Coord seed = Coord::floor(t.a);
        const std::size_t s = box.at(seed);
        update(seed, s, t);
        visited_[s] = stamp_;
        stack_.clear();
        stack_.emplace_back(seed, s);
        while (!stack_.empty()) {
            const auto [ijk, v] = stack_.back();
            stack_.pop_back();
            for (std::size_t k = 0; k < 26; ++k) {
                const auto u = static_cast<std::size_t>(static_cast<std::int64_t>(v) + step_[k]);
                if (visited_[u] == stamp_) continue;
                visited_[u] = stamp_;
                const Coord n = ijk + offset_[k];
                if (update(n, u, t)) stack_.emplace_back(n, u);
            }
        }
    }

    Bound bound_;
    Reached reached_;
    std::vector<std::uint32_t> visited_;
    std::uint32_t stamp_ = 0;
    std::array<std::int64_t, 26> step_{};
    std::array<Coord, 26> offset_{};
    std::vector<std::pair<Coord, std::size_t>> stack_;
};

// The floods of every triangle, in blocks of consecutive triangles on the threads, joined.
Reached flood_triangles(const Mesh& mesh, const DenseBox& around) {
    const std::size_t n = mesh.polygonCount();
    Reached all;
    all.reset(around);
    std::mutex joining;
    tbb::enumerable_thread_specific<Flood> floods;
    const std::size_t blocks = (n + kBlock - 1) / kBlock;
    tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t b) {
        const std::size_t first = b * kBlock, last = std::min(n, first + kBlock);
        Flood& flood = floods.local();
        flood.reset(box_around(mesh, first, last));
        for (std::size_t f = first; f < last; ++f) {
            Triangle t{};
            t.index = static_cast<Int32>(f);
            mesh.getIndexSpacePoint(f, 0, t.a);
            mesh.getIndexSpacePoint(f, 1, t.b);
            mesh.getIndexSpacePoint(f, 2, t.c);
            flood.triangle(t, n);
        }
        const std::lock_guard lock(joining);
        all.merge(flood.reached());
    });
    return all;
}

// The distance and index trees OpenVDB's voxelization and its join of the threads' trees give:
// a leaf wherever a flood reached a voxel, the voxels reached active with their squared distance
// and triangle, the others at the background.
void voxelize_polygons(const Mesh& mesh, const DenseBox& around, FloatTree& dist, Int32Tree& index) {
    const Reached all = flood_triangles(mesh, around);
    openvdb::tree::ValueAccessor<FloatTree> dacc(dist);
    openvdb::tree::ValueAccessor<Int32Tree> iacc(index);
    const DenseBox& box = all.box;
    std::size_t v = 0;
    for (std::int64_t z = 0; z < box.n[2]; ++z)
        for (std::int64_t y = 0; y < box.n[1]; ++y)
            for (std::int64_t x = 0; x < box.n[0]; ++x, ++v) {
                if (all.prim[v] == kNoPrim) continue;
                const Coord c(static_cast<int>(box.lo.x() + x), static_cast<int>(box.lo.y() + y),
                              static_cast<int>(box.lo.z() + z));
                dacc.setValue(c, all.dist[v]);
                iacc.setValue(c, all.prim[v]);
            }
}

// meshToVolume's steps after the voxelization, for a signed distance whose band is not dilated
// (both widths at most two voxels), in OpenVDB 10's order.
void sign_and_trim(const Mesh& mesh, FloatTree& dist, Int32Tree& index, float voxel_size, float exterior,
                   float interior) {
    namespace internal = openvdb::tools::mesh_to_volume_internal;
    auto leaves = [&dist] {
        std::vector<FloatLeaf*> nodes;
        nodes.reserve(dist.leafCount());
        dist.getNodes(nodes);
        return nodes;
    };
    openvdb::tools::traceExteriorBoundaries(dist);
    {
        auto nodes = leaves();
        const tbb::blocked_range<std::size_t> range(0, nodes.size());
        tbb::parallel_for(range, internal::ComputeIntersectingVoxelSign<FloatTree, Mesh>(nodes, dist, index, mesh));
        tbb::parallel_for(range, internal::ValidateIntersectingVoxels<FloatTree>(dist, nodes));
        tbb::parallel_for(range, internal::RemoveSelfIntersectingSurface<FloatTree>(nodes, dist, index));
        openvdb::tools::pruneInactive(dist, /*threaded=*/true);
        openvdb::tools::pruneInactive(index, /*threaded=*/true);
    }
    if (dist.activeVoxelCount() == 0) {
        dist.clear();
        dist.root().setBackground(exterior, /*updateChildNodes=*/false);
        return;
    }
    {
        auto nodes = leaves();
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nodes.size()),
                          internal::TransformValues<FloatTree>(nodes, voxel_size, false));
    }
    dist.root().setBackground(exterior, /*updateChildNodes=*/false);
    openvdb::tools::signedFloodFillWithValues(dist, exterior, -interior);
    index.clear();
    {
        auto nodes = leaves();
        const tbb::blocked_range<std::size_t> range(0, nodes.size());
        std::unique_ptr<float[]> buffer{new float[FloatLeaf::SIZE * nodes.size()]};
        const auto offset = static_cast<float>(0.8 * voxel_size);
        tbb::parallel_for(range, internal::OffsetValues<FloatTree>(nodes, -offset));
        tbb::parallel_for(range, internal::Renormalize<FloatTree>(dist, nodes, buffer.get(), voxel_size));
        tbb::parallel_for(range, internal::MinCombine<FloatTree>(nodes, buffer.get()));
        tbb::parallel_for(range,
                          internal::OffsetValues<FloatTree>(nodes, offset - internal::Tolerance<float>::epsilon()));
    }
    if (std::min(interior, exterior) < voxel_size * 4.0f) {
        auto nodes = leaves();
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nodes.size()),
                          internal::InactivateValues<FloatTree>(nodes, exterior, interior));
        openvdb::tools::pruneLevelSet(dist, exterior, -interior);
    }
}

bool finite_points(const std::vector<Vec3s>& points) {
    return std::all_of(points.begin(), points.end(), [](const Vec3s& p) {
        return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
    });
}

}  // namespace

openvdb::FloatGrid::Ptr mesh_to_level_set(const openvdb::math::Transform& xform, const std::vector<Vec3s>& points,
                                          const std::vector<Vec3I>& triangles, float half_width) {
    const auto voxel_size = static_cast<float>(xform.voxelSize()[0]);
    const float width = half_width * voxel_size;
    const bool dense = SKELSEG_DENSE_VOXELIZATION && !points.empty() && !triangles.empty() && std::isfinite(width) &&
                       width > 0.0f && !(width > voxel_size * 2.0f) && std::isfinite(voxel_size) &&
                       !openvdb::math::isZero(voxel_size) && finite_points(points);
    auto openvdbs = [&] {
        return openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(xform, points, triangles, half_width);
    };
    if (!dense) return openvdbs();

    // The points in index space, as meshToVolume transforms them (to float again).
    std::vector<Vec3s> local(points.size());
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, points.size()),
        openvdb::tools::mesh_to_volume_internal::TransformPoints<Vec3s>(points.data(), local.data(), xform));
    const Mesh mesh(local.data(), local.size(), triangles.data(), triangles.size());
    // Dense arrays over the mesh's box: 8 bytes a voxel for the join, 12 for each thread's block.
    const DenseBox around = box_around(mesh, 0, triangles.size());
    if (around.size() > kMostVoxels) return openvdbs();

    auto grid = openvdb::FloatGrid::create(kFar);
    grid->setTransform(xform.copy());
    grid->setGridClass(openvdb::GRID_LEVEL_SET);
    Int32Tree index(kNoPrim);
    voxelize_polygons(mesh, around, grid->tree(), index);
    sign_and_trim(mesh, grid->tree(), index, voxel_size, width, width);
    return grid;
}

}  // namespace skelseg
