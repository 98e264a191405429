#include "voxel/crossings.hpp"

#include "voxel/topology.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <limits>
#include <numbers>
#include <optional>
#include <tuple>
#include <utility>

namespace skelseg {
namespace {

// A crossing of grid line `lower` (the lines along `axis` numbered by their other two
// coordinates) at index coordinate t along the axis; `sign` is +1 where the line enters the
// object travelling in +axis, −1 where it leaves it.
struct Crossing {
    std::size_t lower;
    int axis;
    double t;
    int sign;
};

// A point on an edge of the projected triangle belongs to it only when the edge is a "top-left"
// one (the tie rule of rasterizers): of two triangles sharing the edge from opposite sides,
// exactly one counts a line through it.
bool owns_edge(double db, double dc) {
    return dc > 0.0 || (dc == 0.0 && db < 0.0);
}

// The change of χ of the voxel complex when background voxel (i, j, k) joins the interior: the
// voxel, its edges to interior face neighbours, the squares and cubes it completes.
int euler_change(const GridGeometry& g, const std::vector<std::uint8_t>& inside, int i, int j, int k) {
    auto in = [&](int a, int b, int c) {
        return g.contains(i + a, j + b, k + c) && inside[g.index(i + a, j + b, k + c)] != 0;
    };
    int edges = 0, squares = 0, cubes = 0;
    for (const auto& d : kFaceNeighbours) edges += in(d[0], d[1], d[2]);
    for (int s1 = -1; s1 <= 1; s1 += 2)
        for (int s2 = -1; s2 <= 1; s2 += 2) {
            squares += in(s1, 0, 0) && in(0, s2, 0) && in(s1, s2, 0);
            squares += in(s1, 0, 0) && in(0, 0, s2) && in(s1, 0, s2);
            squares += in(0, s1, 0) && in(0, 0, s2) && in(0, s1, s2);
        }
    for (int a = -1; a <= 1; a += 2)
        for (int b = -1; b <= 1; b += 2)
            for (int c = -1; c <= 1; c += 2)
                cubes += in(a, 0, 0) && in(0, b, 0) && in(0, 0, c) && in(a, b, 0) && in(a, 0, c) && in(0, b, c) &&
                         in(a, b, c);
    return 1 - edges + squares - cubes;
}

// Whether every interior face neighbour of (i, j, k) is of one component (a voxel added there
// joins no two components); `label` is the topology's, −1 for voxels added since.
bool one_component_around(const GridGeometry& g, const std::vector<int>& label, int i, int j, int k) {
    int seen = -1;
    for (const auto& d : kFaceNeighbours) {
        const int a = i + d[0], b = j + d[1], c = k + d[2];
        if (!g.contains(a, b, c)) continue;
        const int l = label[g.index(a, b, c)];
        if (l < 0) continue;
        if (seen >= 0 && l != seen) return false;
        seen = l;
    }
    return seen >= 0;
}

int total_genus(const VoxelTopology& t) {
    int s = 0;
    for (const auto& c : t.components) s += c.genus;
    return s;
}

int total_cavities(const VoxelTopology& t) {
    int n = 0;
    for (const auto& c : t.components) n += c.cavities;
    return n;
}

// What fill_perforations works on: the interior it changes and the topology before.
struct Perforations {
    const GridGeometry& g;
    std::vector<std::uint8_t>& inside;
    const VoxelTopology& before;
    const std::function<double(std::size_t)>& outside_distance;

    // A background voxel whose addition joins no two components and changes χ by `change`.
    bool fills(std::size_t v, int change) const {
        const auto [i, j, k] = g.coords(v);
        return !inside[v] && one_component_around(g, before.label, i, j, k) &&
               euler_change(g, inside, i, j, k) == change;
    }
    // Such voxels, nearest the surface first.
    std::vector<std::pair<double, std::size_t>> candidates(int change) const {
        std::vector<std::pair<double, std::size_t>> found;
        for (std::size_t v = 0; v < g.size(); ++v)
            if (fills(v, change)) found.emplace_back(outside_distance(v), v);
        std::sort(found.begin(), found.end());
        return found;
    }
    // Closes up to `wanted` tunnels by single voxels, nearest the surface first; earlier additions
    // change the neighbourhood, so each candidate is tested again. Returns the tunnels closed.
    std::size_t close_single(std::size_t wanted, std::vector<std::size_t>& added) const {
        std::size_t closed = 0;
        for (const auto& [d, v] : candidates(1)) {
            if (closed == wanted) break;
            if (!fills(v, 1)) continue;
            inside[v] = 1;
            added.push_back(v);
            ++closed;
        }
        return closed;
    }
    // A hole two voxels wide: a voxel that changes nothing alone and a face neighbour that then
    // closes the tunnel. Closes up to `wanted`; returns the tunnels closed.
    std::size_t close_double(std::size_t wanted, std::vector<std::size_t>& added) const {
        std::size_t closed = 0;
        for (const auto& [d, v] : candidates(0)) {
            if (closed == wanted) break;
            if (!fills(v, 0)) continue;
            inside[v] = 1;
            const std::size_t best = closing_neighbour(v);
            if (best == g.size()) {
                inside[v] = 0;
                continue;
            }
            inside[best] = 1;
            added.push_back(v);
            added.push_back(best);
            ++closed;
        }
        return closed;
    }
    // The face neighbour of v nearest the surface whose addition then changes χ by 1, or g.size().
    std::size_t closing_neighbour(std::size_t v) const {
        const auto [i, j, k] = g.coords(v);
        std::size_t best = g.size();
        double best_d = 0.0;
        for (const auto& n : kFaceNeighbours) {
            const int a = i + n[0], b = j + n[1], c = k + n[2];
            if (!g.contains(a, b, c)) continue;
            const std::size_t u = g.index(a, b, c);
            if (inside[u] || euler_change(g, inside, a, b, c) != 1) continue;
            const double du = outside_distance(u);
            if (best == g.size() || du < best_d) best = u, best_d = du;
        }
        return best;
    }
};

}  // namespace

PerforationFill fill_perforations(const GridGeometry& g, std::vector<std::uint8_t>& inside, int surface_genus,
                                  const std::function<double(std::size_t)>& outside_distance, VoxelTopology* topology) {
    PerforationFill out;
    VoxelTopology before = voxel_topology(g, inside);
    out.genus_before = out.genus_after = total_genus(before);
    auto keep = [&](VoxelTopology&& t) {
        if (topology) *topology = std::move(t);
        return out;
    };
    if (out.genus_before <= surface_genus) return keep(std::move(before));

    const Perforations holes{g, inside, before, outside_distance};
    std::vector<std::size_t> added;
    const auto wanted = static_cast<std::size_t>(out.genus_before - surface_genus);
    std::size_t closed = holes.close_single(wanted, added);
    if (closed < wanted) closed += holes.close_double(wanted - closed, added);
    if (added.empty()) return keep(std::move(before));
    VoxelTopology after = voxel_topology(g, inside);
    const bool same =
        after.components.size() == before.components.size() && total_cavities(after) == total_cavities(before);
    if (!same || total_genus(after) != out.genus_before - static_cast<int>(closed)) {
        for (const std::size_t v : added) inside[v] = 0;
        return keep(std::move(before));
    }
    out.voxels = added.size();
    out.genus_after = total_genus(after);
    return keep(std::move(after));
}

namespace {

using Crossings = std::array<std::vector<Crossing>, 3>;

// The edge functions of grid line (jb, jc) against the projected triangle q (orientation s);
// false when the line misses it (by the top-left rule on its edges).
bool edge_functions(const std::array<Eigen::Vector3d, 3>& q, int b, int c, double s, int jb, int jc,
                    std::array<double, 3>& e) {
    for (std::size_t i = 0; i < 3; ++i) {
        const auto& p0 = q[i];
        const auto& p1 = q[(i + 1) % 3];
        const double db = s * (p1[b] - p0[b]), dc = s * (p1[c] - p0[c]);
        e[i] = db * (jc - p0[c]) - dc * (jb - p0[b]);
        if (!(e[i] > 0.0 || (e[i] == 0.0 && owns_edge(db, dc)))) return false;
    }
    return true;
}

// The crossings of triangle q (index coordinates) with the grid lines along axis a.
void triangle_crossings(const std::array<Eigen::Vector3d, 3>& q, int a, double outward, const GridGeometry& g,
                        std::vector<Crossing>& out) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    // Twice the signed area of the projection onto (b, c): the a-component of the normal.
    const double area = (q[1][b] - q[0][b]) * (q[2][c] - q[0][c]) - (q[1][c] - q[0][c]) * (q[2][b] - q[0][b]);
    if (area == 0.0 || !std::isfinite(area)) return;
    const double s = area > 0.0 ? 1.0 : -1.0;
    const int sign = outward * area > 0.0 ? -1 : 1;
    const double lo_b = std::min({q[0][b], q[1][b], q[2][b]}), hi_b = std::max({q[0][b], q[1][b], q[2][b]});
    const double lo_c = std::min({q[0][c], q[1][c], q[2][c]}), hi_c = std::max({q[0][c], q[1][c], q[2][c]});
    const int jb0 = std::max(0, static_cast<int>(std::ceil(lo_b)));
    const int jb1 = std::min(g.dims[static_cast<std::size_t>(b)] - 1, static_cast<int>(std::floor(hi_b)));
    const int jc0 = std::max(0, static_cast<int>(std::ceil(lo_c)));
    const int jc1 = std::min(g.dims[static_cast<std::size_t>(c)] - 1, static_cast<int>(std::floor(hi_c)));
    for (int jc = jc0; jc <= jc1; ++jc)
        for (int jb = jb0; jb <= jb1; ++jb) {
            std::array<double, 3> e{};
            if (!edge_functions(q, b, c, s, jb, jc, e)) continue;
            const double sum = e[0] + e[1] + e[2];
            if (!(sum > 0.0)) continue;
            // The weight of a vertex is the edge function of the edge opposite it.
            const double t = (e[1] * q[0][a] + e[2] * q[1][a] + e[0] * q[2][a]) / sum;
            const auto line =
                static_cast<std::size_t>(jc) * static_cast<std::size_t>(g.dims[static_cast<std::size_t>(b)]) +
                static_cast<std::size_t>(jb);
            out.push_back({line, a, t, sign});
        }
}

// The surface moved off the voxel centres' lattice by this much (voxels, a different irrational
// multiple per axis): a face lying in a plane of centres (a flat bottom at z = 0 on a lattice
// anchored at the origin) would otherwise hold whole rows of centres on it and lose the crossings
// of the lines running in it; moved by far less than any feature, no centre lies on the surface.
const Eigen::Vector3d kOffCentre(-1e-6 * std::numbers::sqrt2, -1e-6 * std::numbers::sqrt3, -1e-6 * std::numbers::phi);

// Every crossing of every grid line through voxel centres, along each axis, sorted by line and
// position; entering before leaving at the same place: a touching pair of sheets is not a gap.
Crossings grid_crossings(const TriangleSoup& soup, const GridGeometry& g) {
    const double outward = signed_volume(soup) < 0.0 ? -1.0 : 1.0;
    Crossings crossings;
    for (const auto& tri : soup.triangles) {
        std::array<Eigen::Vector3d, 3> q;
        for (std::size_t i = 0; i < 3; ++i)
            q[i] = g.to_index(soup.points[static_cast<std::size_t>(tri[i])]) + kOffCentre;
        for (int a = 0; a < 3; ++a) triangle_crossings(q, a, outward, g, crossings[static_cast<std::size_t>(a)]);
    }
    for (auto& xs : crossings)
        std::sort(xs.begin(), xs.end(), [](const Crossing& x, const Crossing& y) {
            return std::tie(x.lower, x.t, y.sign) < std::tie(y.lower, y.t, x.sign);
        });
    return crossings;
}

// Calls visit(axis, voxel(x), first, last, closed) for each line with crossings, [first, last)
// its crossings; `closed`: they close (none lost to rounding at a triangle edge).
template <class Visit>
void each_line(const Crossings& crossings, const GridGeometry& g, Visit&& visit) {
    for (int a = 0; a < 3; ++a) {
        const auto& xs = crossings[static_cast<std::size_t>(a)];
        const int b = (a + 1) % 3, c = (a + 2) % 3;
        const auto nb = static_cast<std::size_t>(g.dims[static_cast<std::size_t>(b)]);
        for (std::size_t i = 0; i < xs.size();) {
            std::size_t j = i;
            int total = 0, low = 0;
            for (; j < xs.size() && xs[j].lower == xs[i].lower; ++j) low = std::min(low, total += xs[j].sign);
            std::array<int, 3> ijk{};
            ijk[static_cast<std::size_t>(b)] = static_cast<int>(xs[i].lower % nb);
            ijk[static_cast<std::size_t>(c)] = static_cast<int>(xs[i].lower / nb);
            auto voxel = [&g, ijk, a](int x) mutable {
                ijk[static_cast<std::size_t>(a)] = x;
                return g.index(ijk[0], ijk[1], ijk[2]);
            };
            visit(a, voxel, xs.begin() + static_cast<std::ptrdiff_t>(i), xs.begin() + static_cast<std::ptrdiff_t>(j),
                  total == 0 && low == 0);
            i = j;
        }
    }
}

// Calls visit(axis, voxel(x), first, last) for each closed line. A line whose crossings do not
// close is not used.
template <class Visit>
void each_closed_line(const Crossings& crossings, const GridGeometry& g, Visit&& visit) {
    each_line(crossings, g, [&](int a, auto voxel, auto first, auto last, bool closed) {
        if (closed) visit(a, voxel, first, last);
    });
}

// Calls visit(v, inside, along) for each centre v of each closed line: whether the line's winding
// number puts it inside, and how far along the line the nearest crossing lies (voxels; infinite
// on a line without one near).
template <class Visit>
void each_line_centre(const Crossings& crossings, const GridGeometry& g, Visit&& visit) {
    each_closed_line(crossings, g, [&](int a, auto voxel, auto first, auto last) {
        int depth = 0;
        auto k = first;
        for (int x = 0; x < g.dims[static_cast<std::size_t>(a)]; ++x) {
            while (k != last && k->t < x) depth += (k++)->sign;
            double along = std::numeric_limits<double>::infinity();
            if (k != last) along = k->t - x;
            if (k != first) along = std::min(along, x - std::prev(k)->t);
            visit(voxel(x), depth > 0, along);
        }
    });
}

// Along each line the crossings give the winding number at every centre exactly, where the level
// set's sign test errs near thin walls: the interior by the crossings is where at least two closed
// lines through a centre agree.
void correct_signs(const Crossings& crossings, const GridGeometry& g, std::vector<std::uint8_t>& inside,
                   CrossingCorrection& out) {
    std::vector<std::uint8_t> votes_in(g.size(), 0), votes(g.size(), 0);
    each_line_centre(crossings, g, [&](std::size_t v, bool in, double) {
        ++votes[v];
        votes_in[v] += in;
    });
    for (std::size_t v = 0; v < g.size(); ++v) {
        const int n = votes[v], in = votes_in[v];
        const bool by_crossings = 2 * in > n;
        if (n < 2 || (n == 2 && in == 1) || by_crossings == (inside[v] != 0)) continue;
        (by_crossings ? out.added : out.removed) += 1;
        inside[v] = by_crossings ? 1 : 0;
    }
}

// Where, between centres x and x + 1 (offsets in [0, 1]), a line at depth `depth` leaves the
// object and enters it again; nullopt when it does not.
template <class It>
std::optional<std::pair<double, double>> gap_between(It k, It last, int depth, int x) {
    double t_leave = -1.0;
    for (auto m = k; m != last && m->t < x + 1; ++m) {
        depth += m->sign;
        if (depth == 0 && t_leave < 0.0) t_leave = m->t - x;
        if (depth > 0 && t_leave >= 0.0) return std::pair{t_leave, m->t - x};
    }
    return std::nullopt;
}

// Gaps: consecutive interior centres of a line between which it leaves and enters again; the
// centre nearer its own crossing lies nearer the surface: it goes.
std::vector<std::size_t> gap_voxels(const Crossings& crossings, const GridGeometry& g,
                                    const std::vector<std::uint8_t>& inside, CrossingCorrection& out) {
    std::vector<std::size_t> removed;
    each_closed_line(crossings, g, [&](int a, auto voxel, auto first, auto last) {
        const int n = g.dims[static_cast<std::size_t>(a)];
        int depth = 0;
        auto k = first;
        for (int x = 0; x + 1 < n; ++x) {
            while (k != last && k->t < x) depth += (k++)->sign;
            if (depth == 0 || !inside[voxel(x)] || !inside[voxel(x + 1)]) continue;
            const auto gap = gap_between(k, last, depth, x);
            if (!gap) continue;
            ++out.edges;
            removed.push_back(gap->first <= 1.0 - gap->second ? voxel(x) : voxel(x + 1));
        }
    });
    std::sort(removed.begin(), removed.end());
    removed.erase(std::unique(removed.begin(), removed.end()), removed.end());
    return removed;
}

}  // namespace

CrossingInterior interior_by_crossings(const TriangleSoup& soup, const GridGeometry& g, bool open_gaps) {
    const Crossings crossings = grid_crossings(soup, g);
    CrossingInterior out;
    const std::size_t n = g.size();
    std::vector<std::uint8_t> votes_in(n, 0), unclosed(n, 0);
    out.surface_distance.assign(n, 0.0f);  // Σ 1 / dₐ² first
    each_line_centre(crossings, g, [&](std::size_t v, bool in, double along) {
        votes_in[v] += in;
        const double d = std::max(along, 1e-6);
        out.surface_distance[v] += static_cast<float>(1.0 / (d * d));
    });
    each_line(crossings, g, [&](int a, auto voxel, auto, auto, bool closed) {
        if (!closed)
            for (int x = 0; x < g.dims[static_cast<std::size_t>(a)]; ++x) ++unclosed[voxel(x)];
    });
    out.inside.assign(n, 0);
    std::vector<std::size_t> undecided;
    for (std::size_t v = 0; v < n; ++v) {
        const int votes = 3 - unclosed[v], in = votes_in[v];
        if (2 * in > votes && votes > 0)
            out.inside[v] = 1;
        else if (votes == 0 || 2 * in == votes)
            undecided.push_back(v);
        const float s = out.surface_distance[v];
        out.surface_distance[v] = s > 0.0f ? 1.0f / std::sqrt(s) : std::numeric_limits<float>::infinity();
    }
    // Centres no closed line decides (rare: crossings lost to rounding on every line through
    // them): by the majority of their face neighbours.
    for (const std::size_t v : undecided) {
        const auto [i, j, k] = g.coords(v);
        int in = 0, known = 0;
        for (const auto& d : kFaceNeighbours) {
            if (!g.contains(i + d[0], j + d[1], k + d[2])) continue;
            ++known;
            in += out.inside[g.index(i + d[0], j + d[1], k + d[2])];
        }
        out.inside[v] = 2 * in > known ? 1 : 0;
    }
    out.undecided = undecided.size();
    if (open_gaps) {
        const std::vector<std::size_t> removed = gap_voxels(crossings, g, out.inside, out.gaps);
        for (const std::size_t v : removed) out.inside[v] = 0;
        out.gaps.voxels = removed.size();
    }
    return out;
}

CrossingCorrection correct_by_crossings(const TriangleSoup& soup, const GridGeometry& g,
                                        std::vector<std::uint8_t>& inside, const CrossingOptions& options) {
    const Crossings crossings = grid_crossings(soup, g);
    CrossingCorrection out;
    if (options.correct_sign) correct_signs(crossings, g, inside, out);
    if (options.open_gaps) {
        const std::vector<std::size_t> removed = gap_voxels(crossings, g, inside, out);
        for (const std::size_t v : removed) inside[v] = 0;
        out.voxels = removed.size();
    }
    return out;
}

}  // namespace skelseg
