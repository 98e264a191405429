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

// NOLINTNEXTLINE(readability-function-cognitive-complexity)
VoxelTopology voxel_topology(const GridGeometry& g, const std::vector<std::uint8_t>& inside) {
    VoxelTopology t;
    const std::size_t n = g.size();
    t.label.assign(n, -1);
    auto in = [&](int i, int j, int k) { return g.contains(i, j, k) && inside[g.index(i, j, k)] != 0; };

    // Components: 6-connected interior voxels, numbered in order of their first voxel.
    std::vector<Box> boxes;
    std::deque<std::array<int, 3>> queue;
    for (int k = 0; k < g.dims[2]; ++k)
        for (int j = 0; j < g.dims[1]; ++j)
            for (int i = 0; i < g.dims[0]; ++i) {
                const std::size_t v = g.index(i, j, k);
                if (!inside[v] || t.label[v] >= 0) continue;
                const int id = static_cast<int>(t.components.size());
                t.components.emplace_back();
                boxes.push_back(empty_box());
                t.label[v] = id;
                queue.push_back({i, j, k});
                while (!queue.empty()) {
                    const auto [a, b, c] = queue.front();
                    queue.pop_front();
                    ++t.components.back().voxels;
                    grow(boxes.back(), a, b, c);
                    for (const auto& d : kFaceNeighbours) {
                        const int x = a + d[0], y = b + d[1], z = c + d[2];
                        if (!in(x, y, z)) continue;
                        int& l = t.label[g.index(x, y, z)];
                        if (l < 0) l = id, queue.push_back({x, y, z});
                    }
                }
            }

    // χ = V − E + F − C, each cell counted for the component of its lowest corner.
    for (int k = 0; k < g.dims[2]; ++k)
        for (int j = 0; j < g.dims[1]; ++j)
            for (int i = 0; i < g.dims[0]; ++i) {
                if (!in(i, j, k)) continue;
                const bool x = in(i + 1, j, k), y = in(i, j + 1, k), z = in(i, j, k + 1);
                const bool xy = x && y && in(i + 1, j + 1, k), xz = x && z && in(i + 1, j, k + 1),
                           yz = y && z && in(i, j + 1, k + 1);
                const bool xyz = xy && xz && yz && in(i + 1, j + 1, k + 1);
                long chi = 1 - (long{x} + long{y} + long{z}) + (long{xy} + long{xz} + long{yz}) - long{xyz};
                t.components[static_cast<std::size_t>(t.label[g.index(i, j, k)])].euler += chi;
            }

    // Cavities: 26-connected background components that do not reach the grid's border (beyond
    // which all is background).
    std::vector<int> back(n, -1);
    int next = 0;
    std::vector<std::array<int, 3>> stack;
    for (std::size_t s = 0; s < n; ++s) {
        if (inside[s] || back[s] >= 0) continue;
        const int id = next++;
        back[s] = id;
        const auto sc = g.coords(s);
        stack.assign(1, sc);
        bool border = false;
        Box box = empty_box();
        std::vector<int> touching;
        while (!stack.empty()) {
            const auto [a, b, c] = stack.back();
            stack.pop_back();
            grow(box, a, b, c);
            border =
                border || a == 0 || b == 0 || c == 0 || a + 1 == g.dims[0] || b + 1 == g.dims[1] || c + 1 == g.dims[2];
            for (int dz = -1; dz <= 1; ++dz)
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const int x = a + dx, y = b + dy, z = c + dz;
                        if (!g.contains(x, y, z)) continue;
                        const std::size_t w = g.index(x, y, z);
                        if (inside[w]) {
                            // Only a cavity needs its owners: the outer background touches everything.
                            if (!border && std::abs(dx) + std::abs(dy) + std::abs(dz) == 1)
                                touching.push_back(t.label[w]);
                            continue;
                        }
                        if (back[w] < 0) back[w] = id, stack.push_back({x, y, z});
                    }
        }
        if (border || touching.empty()) continue;
        std::sort(touching.begin(), touching.end());
        touching.erase(std::unique(touching.begin(), touching.end()), touching.end());
        int owner = touching.front();
        if (touching.size() > 1) {
            owner = -1;
            for (int c : touching)
                if (holds(boxes[static_cast<std::size_t>(c)], box) &&
                    (owner < 0 ||
                     volume(boxes[static_cast<std::size_t>(c)]) < volume(boxes[static_cast<std::size_t>(owner)])))
                    owner = c;
            if (owner < 0) owner = touching.front();
        }
        ++t.components[static_cast<std::size_t>(owner)].cavities;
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
