#include "voxel/topology.hpp"

#include "core/union_find.hpp"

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

// Components: 6-connected interior voxels, numbered in order of their first voxel; their
// bounding boxes.
std::vector<Box> label_components(const GridGeometry& g, const std::vector<std::uint8_t>& inside, VoxelTopology& t) {
    std::vector<Box> boxes;
    std::deque<std::array<int, 3>> queue;
    auto flood = [&](std::array<int, 3> seed, int id) {
        queue.push_back(seed);
        while (!queue.empty()) {
            const auto [a, b, c] = queue.front();
            queue.pop_front();
            ++t.components.back().voxels;
            grow(boxes.back(), a, b, c);
            for (const auto& d : kFaceNeighbours) {
                const int x = a + d[0], y = b + d[1], z = c + d[2];
                if (!g.contains(x, y, z) || inside[g.index(x, y, z)] == 0) continue;
                int& l = t.label[g.index(x, y, z)];
                if (l < 0) l = id, queue.push_back({x, y, z});
            }
        }
    };
    for (std::size_t v = 0; v < g.size(); ++v) {
        if (!inside[v] || t.label[v] >= 0) continue;
        const int id = static_cast<int>(t.components.size());
        t.components.emplace_back();
        boxes.push_back(empty_box());
        t.label[v] = id;
        flood(g.coords(v), id);
    }
    return boxes;
}

// χ = V − E + F − C, each cell counted for the component of its lowest corner.
void add_euler_characteristics(const GridGeometry& g, const std::vector<std::uint8_t>& inside, VoxelTopology& t) {
    auto in = [&](int i, int j, int k) { return g.contains(i, j, k) && inside[g.index(i, j, k)] != 0; };
    for (std::size_t v = 0; v < g.size(); ++v) {
        if (!inside[v]) continue;
        const auto [i, j, k] = g.coords(v);
        const bool x = in(i + 1, j, k), y = in(i, j + 1, k), z = in(i, j, k + 1);
        const bool xy = x && y && in(i + 1, j + 1, k), xz = x && z && in(i + 1, j, k + 1),
                   yz = y && z && in(i, j + 1, k + 1);
        const bool xyz = xy && xz && yz && in(i + 1, j + 1, k + 1);
        const long chi = 1 - (long{x} + long{y} + long{z}) + (long{xy} + long{xz} + long{yz}) - long{xyz};
        t.components[static_cast<std::size_t>(t.label[v])].euler += chi;
    }
}

// One 26-connected background component.
struct Background {
    bool border = false;  // reaches the grid's border (beyond which all is background)
    Box box = empty_box();
    std::vector<int> touching;  // interior components face-adjacent to it (only for cavities)
};

Background flood_background(const GridGeometry& g, const std::vector<std::uint8_t>& inside, const VoxelTopology& t,
                            std::size_t seed, int id, std::vector<int>& back) {
    Background bg;
    back[seed] = id;
    std::vector<std::array<int, 3>> stack(1, g.coords(seed));
    while (!stack.empty()) {
        const auto [a, b, c] = stack.back();
        stack.pop_back();
        grow(bg.box, a, b, c);
        bg.border =
            bg.border || a == 0 || b == 0 || c == 0 || a + 1 == g.dims[0] || b + 1 == g.dims[1] || c + 1 == g.dims[2];
        for (const auto& d : kAllNeighbours) {
            const int x = a + d[0], y = b + d[1], z = c + d[2];
            if (!g.contains(x, y, z)) continue;
            const std::size_t w = g.index(x, y, z);
            if (inside[w]) {
                // Only a cavity needs its owners: the outer background touches everything.
                if (!bg.border && std::abs(d[0]) + std::abs(d[1]) + std::abs(d[2]) == 1)
                    bg.touching.push_back(t.label[w]);
                continue;
            }
            if (back[w] < 0) back[w] = id, stack.push_back({x, y, z});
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
    std::vector<int> back(g.size(), -1);
    int next = 0;
    for (std::size_t s = 0; s < g.size(); ++s) {
        if (inside[s] || back[s] >= 0) continue;
        const Background bg = flood_background(g, inside, t, s, next++, back);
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
