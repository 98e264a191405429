#include "voxel/topology.hpp"

#include "core/union_find.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>
#include <algorithm>
#include <array>
#include <climits>
#include <cmath>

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

// The runs of a grid: maximal intervals along x of voxels of one kind (interior or background),
// row by row in storage order; row r = j + ny·k holds runs first[r] .. first[r + 1] − 1.
struct Runs {
    std::vector<int> lo, hi;         // x extent, inclusive
    std::vector<std::size_t> first;  // per row, its first run; one past the last at the end

    Runs(const GridGeometry& g, const std::vector<std::uint8_t>& inside, bool interior) {
        const auto nx = static_cast<std::size_t>(g.dims[0]);
        const std::size_t rows = static_cast<std::size_t>(g.dims[1]) * static_cast<std::size_t>(g.dims[2]);
        first.reserve(rows + 1);
        for (std::size_t r = 0; r < rows; ++r) {
            first.push_back(lo.size());
            const std::uint8_t* row = inside.data() + r * nx;
            for (std::size_t i = 0; i < nx;) {
                if ((row[i] != 0) != interior) {
                    ++i;
                    continue;
                }
                const std::size_t a = i;
                while (i < nx && (row[i] != 0) == interior) ++i;
                lo.push_back(static_cast<int>(a));
                hi.push_back(static_cast<int>(i - 1));
            }
        }
        first.push_back(lo.size());
    }
    std::size_t size() const { return lo.size(); }
};

// Unites every run of row a with the runs of row b it touches: x extents that overlap once each
// run of a is grown by `reach` (0: face neighbours, 1: every neighbour).
void unite_rows(const Runs& runs, std::size_t a, std::size_t b, int reach, UnionFind& uf) {
    std::size_t p = runs.first[a], q = runs.first[b];
    const std::size_t pe = runs.first[a + 1], qe = runs.first[b + 1];
    while (p < pe && q < qe) {
        if (runs.hi[p] + reach < runs.lo[q]) {
            ++p;
        } else if (runs.hi[q] < runs.lo[p] - reach) {
            ++q;
        } else {
            uf.unite(p, q);
            // The run ending first can meet nothing further along.
            if (runs.hi[p] < runs.hi[q])
                ++p;
            else
                ++q;
        }
    }
}

// Unites the runs of each row with those of the rows before it that are neighbours: (j − 1, k) and
// (j, k − 1) for face neighbours; also (j − 1, k − 1) and (j + 1, k − 1) for all 26.
void unite_runs(const GridGeometry& g, const Runs& runs, bool all_neighbours, UnionFind& uf) {
    const int ny = g.dims[1], nz = g.dims[2];
    const int reach = all_neighbours ? 1 : 0;
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j) {
            const auto row = [&](int jj, int kk) {
                return static_cast<std::size_t>(jj) + static_cast<std::size_t>(ny) * static_cast<std::size_t>(kk);
            };
            const std::size_t r = row(j, k);
            if (j > 0) unite_rows(runs, r, row(j - 1, k), reach, uf);
            if (k == 0) continue;
            unite_rows(runs, r, row(j, k - 1), reach, uf);
            if (!all_neighbours) continue;
            if (j > 0) unite_rows(runs, r, row(j - 1, k - 1), reach, uf);
            if (j + 1 < ny) unite_rows(runs, r, row(j + 1, k - 1), reach, uf);
        }
}

// Components: 6-connected interior voxels, numbered in order of their first voxel; their
// bounding boxes. Connected by runs along x (a union-find over the runs of neighbouring rows), so
// the cost is the grid's scan plus the runs, not a visit of every voxel's neighbours.
std::vector<Box> label_components(const GridGeometry& g, const std::vector<std::uint8_t>& inside, VoxelTopology& t) {
    const Runs runs(g, inside, true);
    UnionFind uf(runs.size());
    unite_runs(g, runs, false, uf);
    std::vector<int> id(runs.size(), -1);  // per root run, its component
    std::vector<Box> boxes;
    const auto nx = static_cast<std::size_t>(g.dims[0]);
    const std::size_t rows = runs.first.size() - 1;
    for (std::size_t r = 0; r < rows; ++r) {
        const int j = static_cast<int>(r % static_cast<std::size_t>(g.dims[1]));
        const int k = static_cast<int>(r / static_cast<std::size_t>(g.dims[1]));
        for (std::size_t q = runs.first[r]; q < runs.first[r + 1]; ++q) {
            int& c = id[uf.find(q)];
            if (c < 0) {
                // Runs come in storage order: a component's first run holds its first voxel.
                c = static_cast<int>(t.components.size());
                t.components.emplace_back();
                boxes.push_back(empty_box());
            }
            auto& comp = t.components[static_cast<std::size_t>(c)];
            comp.voxels += static_cast<std::size_t>(runs.hi[q] - runs.lo[q] + 1);
            Box& b = boxes[static_cast<std::size_t>(c)];
            grow(b, runs.lo[q], j, k);
            grow(b, runs.hi[q], j, k);
            std::fill(t.label.begin() + static_cast<std::ptrdiff_t>(r * nx + static_cast<std::size_t>(runs.lo[q])),
                      t.label.begin() + static_cast<std::ptrdiff_t>(r * nx + static_cast<std::size_t>(runs.hi[q]) + 1),
                      c);
        }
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

// The background's 26-connected components that do not reach the grid's border (beyond which all
// is background), each with its box and the interior components face-adjacent to it; by runs
// along x, as the components.
struct Cavity {
    Box box = empty_box();
    std::vector<int> touching;
};
std::vector<Cavity> cavities(const GridGeometry& g, const std::vector<std::uint8_t>& inside, const VoxelTopology& t) {
    const Runs runs(g, inside, false);
    UnionFind uf(runs.size());
    unite_runs(g, runs, true, uf);
    const int nx = g.dims[0], ny = g.dims[1], nz = g.dims[2];
    const std::size_t rows = runs.first.size() - 1;
    auto row_of = [&](std::size_t r) {
        return std::array<int, 2>{static_cast<int>(r % static_cast<std::size_t>(ny)),
                                  static_cast<int>(r / static_cast<std::size_t>(ny))};
    };
    std::vector<std::uint8_t> border(runs.size(), 0);  // per root run
    for (std::size_t r = 0; r < rows; ++r) {
        const auto [j, k] = row_of(r);
        const bool edge_row = j == 0 || k == 0 || j + 1 == ny || k + 1 == nz;
        for (std::size_t q = runs.first[r]; q < runs.first[r + 1]; ++q)
            if (edge_row || runs.lo[q] == 0 || runs.hi[q] + 1 == nx) border[uf.find(q)] = 1;
    }
    std::vector<int> id(runs.size(), -1);  // per root run, its cavity
    std::vector<Cavity> out;
    auto touch = [&](Cavity& c, int i, int j, int k) {
        const int l = t.label[g.index(i, j, k)];
        if (l >= 0) c.touching.push_back(l);
    };
    for (std::size_t r = 0; r < rows; ++r) {
        const auto [j, k] = row_of(r);
        for (std::size_t q = runs.first[r]; q < runs.first[r + 1]; ++q) {
            const std::size_t root = uf.find(q);
            if (border[root]) continue;
            int& c = id[root];
            if (c < 0) {
                c = static_cast<int>(out.size());
                out.emplace_back();
            }
            Cavity& cav = out[static_cast<std::size_t>(c)];
            grow(cav.box, runs.lo[q], j, k);
            grow(cav.box, runs.hi[q], j, k);
            // A run that does not reach the border has all its face neighbours in the grid.
            touch(cav, runs.lo[q] - 1, j, k);
            touch(cav, runs.hi[q] + 1, j, k);
            for (int i = runs.lo[q]; i <= runs.hi[q]; ++i) {
                touch(cav, i, j - 1, k);
                touch(cav, i, j + 1, k);
                touch(cav, i, j, k - 1);
                touch(cav, i, j, k + 1);
            }
        }
    }
    return out;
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
    for (const Cavity& c : cavities(g, inside, t))
        if (!c.touching.empty())
            ++t.components[static_cast<std::size_t>(cavity_owner(c.touching, c.box, boxes))].cavities;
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
