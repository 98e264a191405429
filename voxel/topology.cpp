#include "voxel/topology.hpp"

#include "core/union_find.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>
#include <algorithm>
#include <array>
#include <climits>
#include <cmath>

#include <deque>

namespace skelseg {
namespace {

using Box = std::array<int, 6>;  // lo xyz, hi xyz (inclusive)

Box empty_box() {
    return {INT_MAX, INT_MAX, INT_MAX, INT_MIN, INT_MIN, INT_MIN};
}
void grow(Box& b, int i, int j, int k) {
    b[0] = std::min(b[0], i), b[1] = std::min(b[1], j), b[2] = std::min(b[2], k);
    b[3] = std::max(b[3], i), b[4] = std::max(b[4], j), b[5] = std::max(b[5], k);
}
bool holds(const Box& outer, const Box& inner) {
    for (std::size_t a = 0; a < 3; ++a)
        if (inner[a] < outer[a] || inner[a + 3] > outer[a + 3]) return false;
    return true;
}
long volume(const Box& b) {
    return static_cast<long>(b[3] - b[0] + 1) * static_cast<long>(b[4] - b[1] + 1) * static_cast<long>(b[5] - b[2] + 1);
}

}  // namespace

int VoxelTopology::component_at(const GridGeometry& geom, const Eigen::Vector3d& p) const {
    const int i = static_cast<int>(std::lround(p.x())), j = static_cast<int>(std::lround(p.y())),
              k = static_cast<int>(std::lround(p.z()));
    if (geom.contains(i, j, k) && label[geom.index(i, j, k)] >= 0) return label[geom.index(i, j, k)];
    int best = -1;
    double best_d = 2.0;
    for (const auto& n : kFaceNeighbours) {
        const int a = i + n[0], b = j + n[1], c = k + n[2];
        if (!geom.contains(a, b, c) || label[geom.index(a, b, c)] < 0) continue;
        const double d = (Eigen::Vector3d(a, b, c) - p).norm();
        if (d < best_d) best_d = d, best = label[geom.index(a, b, c)];
    }
    return best;
}

namespace {

// Linear offsets of a grid's neighbours, and whether a voxel has all of them in the grid.
struct Offsets {
    std::array<std::ptrdiff_t, 6> face{};
    std::array<std::ptrdiff_t, 26> all{};
    std::array<bool, 26> is_face{};
    std::array<int, 3> dims;

    explicit Offsets(const GridGeometry& g) : dims(g.dims) {
        // Index differences: the grid's index is linear in (i, j, k).
        const auto origin = static_cast<std::ptrdiff_t>(g.index(1, 1, 1));
        auto linear = [&](const std::array<int, 3>& d) {
            return static_cast<std::ptrdiff_t>(g.index(1 + d[0], 1 + d[1], 1 + d[2])) - origin;
        };
        for (std::size_t n = 0; n < 6; ++n) face[n] = linear(kFaceNeighbours[n]);
        for (std::size_t n = 0; n < 26; ++n) {
            all[n] = linear(kAllNeighbours[n]);
            is_face[n] =
                std::abs(kAllNeighbours[n][0]) + std::abs(kAllNeighbours[n][1]) + std::abs(kAllNeighbours[n][2]) == 1;
        }
    }
    //! On the grid's border: some neighbour lies outside it.
    bool on_border(const std::array<int, 3>& c) const {
        return c[0] == 0 || c[1] == 0 || c[2] == 0 || c[0] + 1 == dims[0] || c[1] + 1 == dims[1] || c[2] + 1 == dims[2];
    }
};

// Components: 6-connected interior voxels, numbered in order of their first voxel; their
// bounding boxes.
std::vector<Box> label_components(const GridGeometry& g, const std::vector<std::uint8_t>& inside, VoxelTopology& t) {
    const Offsets off(g);
    std::vector<Box> boxes;
    std::vector<std::size_t> queue;
    auto visit = [&](std::size_t w, int id) {
        if (inside[w] == 0 || t.label[w] >= 0) return;
        t.label[w] = id;
        queue.push_back(w);
    };
    for (std::size_t v = 0; v < g.size(); ++v) {
        if (!inside[v] || t.label[v] >= 0) continue;
        const int id = static_cast<int>(t.components.size());
        t.components.emplace_back();
        boxes.push_back(empty_box());
        t.label[v] = id;
        queue.assign(1, v);
        for (std::size_t head = 0; head < queue.size(); ++head) {
            const std::size_t u = queue[head];
            const auto c = g.coords(u);
            grow(boxes.back(), c[0], c[1], c[2]);
            if (!off.on_border(c)) {
                for (const std::ptrdiff_t d : off.face)
                    visit(static_cast<std::size_t>(static_cast<std::ptrdiff_t>(u) + d), id);
                continue;
            }
            for (const auto& d : kFaceNeighbours)
                if (g.contains(c[0] + d[0], c[1] + d[1], c[2] + d[2]))
                    visit(g.index(c[0] + d[0], c[1] + d[1], c[2] + d[2]), id);
        }
        t.components.back().voxels = queue.size();
    }
    return boxes;
}

// χ = V − E + F − C, each cell counted for the component of its lowest corner; slices of the grid
// in parallel (integer sums: the same at any thread count).
void add_euler_characteristics(const GridGeometry& g, const std::vector<std::uint8_t>& inside, VoxelTopology& t) {
    auto in = [&](int i, int j, int k) { return g.contains(i, j, k) && inside[g.index(i, j, k)] != 0; };
    const std::size_t nc = t.components.size();
    const std::vector<long> euler = tbb::parallel_reduce(
        tbb::blocked_range<int>(0, g.dims[2]), std::vector<long>(nc, 0),
        [&](const tbb::blocked_range<int>& r, std::vector<long> acc) {
            for (int k = r.begin(); k < r.end(); ++k)
                for (int j = 0; j < g.dims[1]; ++j)
                    for (int i = 0; i < g.dims[0]; ++i) {
                        const std::size_t v = g.index(i, j, k);
                        if (!inside[v]) continue;
                        const bool x = in(i + 1, j, k), y = in(i, j + 1, k), z = in(i, j, k + 1);
                        const bool xy = x && y && in(i + 1, j + 1, k), xz = x && z && in(i + 1, j, k + 1),
                                   yz = y && z && in(i, j + 1, k + 1);
                        const bool xyz = xy && xz && yz && in(i + 1, j + 1, k + 1);
                        acc[static_cast<std::size_t>(t.label[v])] +=
                            1 - (long{x} + long{y} + long{z}) + (long{xy} + long{xz} + long{yz}) - long{xyz};
                    }
            return acc;
        },
        [](std::vector<long> a, const std::vector<long>& b) {
            for (std::size_t c = 0; c < a.size(); ++c) a[c] += b[c];
            return a;
        });
    for (std::size_t c = 0; c < nc; ++c) t.components[c].euler += euler[c];
}

// One 26-connected background component.
struct Background {
    bool border = false;  // reaches the grid's border (beyond which all is background)
    Box box = empty_box();
    std::vector<int> touching;  // interior components face-adjacent to it (only for cavities)
};

// Floods the background component of `seed`. Once it reaches the border it is not a cavity: its
// box and the components it touches are no longer gathered.
Background flood_background(const GridGeometry& g, const Offsets& off, const std::vector<std::uint8_t>& inside,
                            const VoxelTopology& t, std::size_t seed, int id, std::vector<int>& back,
                            std::vector<std::size_t>& stack) {
    Background bg;
    back[seed] = id;
    stack.assign(1, seed);
    auto visit = [&](std::size_t w, bool face) {
        if (inside[w]) {
            if (!bg.border && face) bg.touching.push_back(t.label[w]);
        } else if (back[w] < 0) {
            back[w] = id;
            stack.push_back(w);
        }
    };
    while (!stack.empty()) {
        const std::size_t u = stack.back();
        stack.pop_back();
        const auto c = g.coords(u);
        const bool border = off.on_border(c);
        bg.border = bg.border || border;
        if (!bg.border) grow(bg.box, c[0], c[1], c[2]);
        if (!border) {
            for (std::size_t n = 0; n < 26; ++n)
                visit(static_cast<std::size_t>(static_cast<std::ptrdiff_t>(u) + off.all[n]), off.is_face[n]);
            continue;
        }
        for (std::size_t n = 0; n < 26; ++n) {
            const auto& d = kAllNeighbours[n];
            if (g.contains(c[0] + d[0], c[1] + d[1], c[2] + d[2]))
                visit(g.index(c[0] + d[0], c[1] + d[1], c[2] + d[2]), off.is_face[n]);
        }
    }
    return bg;
}

// A cavity touching several components belongs to the smallest whose box holds it.
int cavity_owner(std::vector<int> touching, const Box& box, const std::vector<Box>& boxes) {
    std::sort(touching.begin(), touching.end());
    touching.erase(std::unique(touching.begin(), touching.end()), touching.end());
    if (touching.size() == 1) return touching.front();
    int owner = -1;
    for (int c : touching) {
        const Box& cb = boxes[static_cast<std::size_t>(c)];
        if (holds(cb, box) && (owner < 0 || volume(cb) < volume(boxes[static_cast<std::size_t>(owner)]))) owner = c;
    }
    return owner < 0 ? touching.front() : owner;
}

}  // namespace

VoxelTopology voxel_topology(const GridGeometry& g, const std::vector<std::uint8_t>& inside) {
    VoxelTopology t;
    t.label.assign(g.size(), -1);
    const std::vector<Box> boxes = label_components(g, inside, t);
    add_euler_characteristics(g, inside, t);
    // Cavities: background components that do not reach the grid's border.
    const Offsets off(g);
    std::vector<int> back(g.size(), -1);
    std::vector<std::size_t> stack;
    int next = 0;
    for (std::size_t s = 0; s < g.size(); ++s) {
        if (inside[s] || back[s] >= 0) continue;
        const Background bg = flood_background(g, off, inside, t, s, next++, back, stack);
        if (bg.border || bg.touching.empty()) continue;
        ++t.components[static_cast<std::size_t>(cavity_owner(bg.touching, bg.box, boxes))].cavities;
    }
    for (auto& c : t.components) c.genus = static_cast<int>(1 + c.cavities - c.euler);
    return t;
}

SurfacePieces surface_pieces(const std::vector<std::array<int, 3>>& triangles, std::size_t vertex_count,
                             const std::vector<Eigen::Vector3d>& centroids, const GridGeometry& geom,
                             const VoxelTopology& topology) {
    UnionFind uf(vertex_count);
    for (const auto& t : triangles) {
        uf.unite(static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[1]));
        uf.unite(static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[2]));
    }
    SurfacePieces out;
    out.piece.assign(triangles.size(), -1);
    std::vector<int> id(vertex_count, -1);
    std::vector<std::vector<std::size_t>> votes;  // per piece, per component
    for (std::size_t f = 0; f < triangles.size(); ++f) {
        int& p = id[uf.find(static_cast<std::size_t>(triangles[f][0]))];
        if (p < 0) {
            p = static_cast<int>(out.triangles.size());
            out.triangles.push_back(0);
            votes.emplace_back(topology.components.size(), 0);
        }
        out.piece[f] = p;
        ++out.triangles[static_cast<std::size_t>(p)];
        const int c = topology.component_at(geom, geom.to_index(centroids[f]));
        if (c >= 0) ++votes[static_cast<std::size_t>(p)][static_cast<std::size_t>(c)];
    }
    std::vector<std::uint8_t> used(topology.components.size(), 0);
    for (const auto& v : votes) {
        int best = -1;
        std::size_t most = 0;
        for (std::size_t c = 0; c < v.size(); ++c)
            if (v[c] > most) most = v[c], best = static_cast<int>(c);
        out.volume.push_back(best);
        if (best >= 0 && !used[static_cast<std::size_t>(best)]) used[static_cast<std::size_t>(best)] = 1, ++out.volumes;
    }
    return out;
}

}  // namespace skelseg
