#include "skeleton/skeleton.hpp"
#include "skeleton/connect.hpp"
#include "skeleton/smoothing.hpp"

#include "core/atomic_file.hpp"
#include "core/clock.hpp"
#include "core/point_index.hpp"
#include "core/progress.hpp"
#include "core/union_find.hpp"
#include "skeleton/field_sampler.hpp"
#include "voxel/distance.hpp"
#include "voxel/section.hpp"

#include <fmt/format.h>
#include <tbb/parallel_for.h>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <tuple>

namespace skelseg {
namespace {

using Vec = Eigen::Vector3d;
// Points with ids (node ids), for "the nearest point within r" queries.
class NearestIndex {
public:
    void add(const Vec& p, int id) { index_.add(p, id); }
    //! The nearest point closer than r, or −1; of several as near, the lowest id.
    int near(const Vec& p, double r) const {
        int best = -1;
        double best_d = r;
        index_.for_each_within(p, r, [&](int id, const Vec& q) {
            const double d = (q - p).norm();
            if (d < best_d || (d == best_d && best >= 0 && id < best)) {
                best_d = d;
                best = id;
            }
        });
        return best;
    }

    //! Whether any point lies closer than r.
    bool any_within(const Vec& p, double r) const {
        return index_.any_within(p, r, [&](int, const Vec& q) { return (q - p).norm() < r; });
    }

private:
    PointIndex<int> index_;
};

struct Trace {
    std::vector<Vec> points;  // after the start point
    TraceEnd end = TraceEnd::StepLimit;
    int joined_critical = -1;  // CriticalPoint end
    Vec reversal = Vec::Zero();
};

// Moves q within the plane normal to t until the field there is parallel to t (its transverse
// components vanish): Newton on the 2×2 transverse system, at most `limit` far. Near a skeleton
// curve the unit field converges on the curve from the sides far more strongly than it flows
// along it, so plain steps zig-zag across the curve; this corrector keeps the trace on it.
Vec correct(const FieldSampler& s, Vec q, const Vec& t, double limit) {
    const Vec n1 = t.unitOrthogonal(), n2 = t.cross(n1);
    const Vec start = q;
    for (int it = 0; it < 6; ++it) {
        const Vec f = s.at(q);
        const Eigen::Vector2d r(f.dot(n1), f.dot(n2));
        if (r.norm() <= 1e-3 * std::max(f.norm(), 1e-12)) break;
        const Eigen::Matrix3d J = s.jacobian(q, 0.05);
        Eigen::Matrix2d A;
        A << n1.dot(J * n1), n1.dot(J * n2), n2.dot(J * n1), n2.dot(J * n2);
        if (std::fabs(A.determinant()) < 1e-12) break;
        const Eigen::Vector2d x = A.partialPivLu().solve(-r);
        const Vec next = q + x[0] * n1 + x[1] * n2;
        if ((next - start).norm() > limit) break;
        q = next;
    }
    return q;
}

// Follows the field from `start` (excluded from the output) in steps of σ: predictor along the
// current direction, corrector onto the curve where the field is parallel to it.
Trace follow(const FieldSampler& s, const Vec& start, const Vec& first_dir, int seed_critical,
             const NearestIndex& critical_index, const SkeletonOptions& o, double sign = 1.0) {
    Trace t;
    const double h = o.step;
    Vec dir = first_dir.normalized();
    Vec p = correct(s, start + h * dir, dir, 2 * h);
    for (int step = 0; step < o.max_steps; ++step) {
        if (!s.inside(p)) {
            t.end = TraceEnd::LeftObject;
            return t;
        }
        const int c = critical_index.near(p, h);
        if (c >= 0 && c != seed_critical) {
            t.end = TraceEnd::CriticalPoint;
            t.joined_critical = c;
            return t;
        }
        t.points.push_back(p);
        const Vec f = sign * s.at(p);
        const double along = f.dot(dir), across = (f - along * dir).norm();
        // The flow turning back along the trace: it crossed a critical point it did not find.
        // A field that mostly points across the trace means the corrector lost the curve, not a
        // reversal: keep the direction and let the next correction pull the trace back.
        if (f.norm() < 1e-9 || (along < 0 && -along >= across)) {
            t.end = TraceEnd::Reversal;
            t.reversal = t.points.size() >= 2 ? Vec((t.points[t.points.size() - 2] + p) / 2) : p;
            t.points.pop_back();
            return t;
        }
        if (along > 0) dir = f.normalized();
        p = correct(s, p + h * dir, dir, 2 * h);
    }
    t.end = TraceEnd::StepLimit;
    return t;
}

// Whether interior voxel v, away from the border, is a strict 26-neighbour minimum of the
// divergence with every neighbour interior.
bool divergence_minimum(const ForceField& f, int i, int j, int k) {
    const GridGeometry& g = f.geom;
    const std::size_t v = g.index(i, j, k);
    return f.interior[v] && std::ranges::all_of(kAllNeighbours, [&](const auto& d) {
               const std::size_t w = g.index(i + d[0], j + d[1], k + d[2]);
               return f.interior[w] && f.divergence[v] < f.divergence[w];
           });
}

// Strict 26-neighbour minima of divergence away from the boundary, most negative first.
std::vector<Vec> divergence_seeds(const ForceField& f, double percent) {
    const GridGeometry& g = f.geom;
    std::vector<std::pair<float, std::size_t>> minima;
    for (int k = 1; k + 1 < g.dims[2]; ++k)
        for (int j = 1; j + 1 < g.dims[1]; ++j)
            for (int i = 1; i + 1 < g.dims[0]; ++i)
                if (divergence_minimum(f, i, j, k))
                    minima.emplace_back(f.divergence[g.index(i, j, k)], g.index(i, j, k));
    std::stable_sort(minima.begin(), minima.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    const auto keep = static_cast<std::size_t>(std::ceil(percent / 100.0 * static_cast<double>(minima.size())));
    std::vector<Vec> seeds;
    for (std::size_t n = 0; n < std::min(keep, minima.size()); ++n) {
        const auto c = g.coords(minima[n].second);
        seeds.emplace_back(c[0], c[1], c[2]);
    }
    return seeds;
}

using Bridge = std::tuple<double, int, int>;  // length, points

// The shortest pair within `reach` for each pair of components; shortest first.
std::vector<Bridge> bridge_candidates(const SkeletonGraph& g, const std::vector<int>& degree, UnionFind& uf,
                                      double reach) {
    const std::size_t n = g.points.size();
    PointIndex<int> index;
    for (std::size_t i = 0; i < n; ++i)
        if (degree[i] > 0) index.add(g.points[i], static_cast<int>(i));
    std::map<std::pair<std::size_t, std::size_t>, Bridge> best;
    // The shortest pair per pair of components; of pairs as short, the first by (i, j).
    auto consider = [&](std::size_t i, int j) {
        if (static_cast<std::size_t>(j) <= i) return;
        const std::size_t a = uf.find(i), b = uf.find(static_cast<std::size_t>(j));
        if (a == b) return;
        const double d = (g.points[i] - g.points[static_cast<std::size_t>(j)]).norm();
        if (d > reach) return;
        const Bridge bridge{d, static_cast<int>(i), j};
        const auto pair = std::minmax(a, b);
        auto found = best.find(pair);
        if (found == best.end() || bridge < found->second) best[pair] = bridge;
    };
    for (std::size_t i = 0; i < n; ++i)
        if (degree[i] > 0) index.for_each_within(g.points[i], reach, [&](int j, const Vec&) { consider(i, j); });
    std::vector<Bridge> candidates;
    candidates.reserve(best.size());
    for (const auto& [k, v] : best) candidates.push_back(v);
    std::sort(candidates.begin(), candidates.end());
    return candidates;
}

// Joins skeleton components whose nearest points are within `reach` voxels and see each other
// through the object, shortest first (Kruskal), so that gaps left by critical points the search
// did not find are closed. Returns the number of bridges added.
std::size_t bridge_components(const FieldSampler& s, SkeletonGraph& g, double reach) {
    const std::size_t n = g.points.size();
    std::vector<int> degree(n, 0);
    for (const auto& [u, v] : g.edges) {
        ++degree[static_cast<std::size_t>(u)];
        ++degree[static_cast<std::size_t>(v)];
    }
    UnionFind uf(n);
    for (const auto& [u, v] : g.edges) uf.unite(static_cast<std::size_t>(u), static_cast<std::size_t>(v));
    std::size_t added = 0;
    for (const auto& [d, i, j] : bridge_candidates(g, degree, uf, reach)) {
        if (uf.find(static_cast<std::size_t>(i)) == uf.find(static_cast<std::size_t>(j))) continue;
        const Vec a = g.points[static_cast<std::size_t>(i)], b = g.points[static_cast<std::size_t>(j)];
        bool clear = true;
        for (double u = 0; u <= 1.0 && clear; u += 0.5 / std::max(d, 0.5)) clear = s.inside(a + u * (b - a));
        if (!clear) continue;
        g.edges.emplace_back(i, j);
        uf.unite(static_cast<std::size_t>(i), static_cast<std::size_t>(j));
        ++added;
    }
    return added;
}

// Node types and branches without centricity (linear), for the stages that change the graph.
SkeletonAnalysis branch_structure(const SkeletonGraph& g) {
    return analyze_skeleton(g, std::vector<double>(g.points.size(), 0.0));
}

// Terminal branches that lie across a sheet. On a wall a few voxels thick (a cup, a bowl, a
// chair's seat) the traces make a net and the ring rule leaves a tree of it, whose terminal
// branches run a little way over the sheet rather than out of the object. The width of the
// interior across a branch is W = AreaCS / (2 r) at its middle (the median over the samples at
// a quarter, half and three quarters of its length; r the inscribed radius): about 1.6 r in a
// limb, the length of the section's curve on a sheet. The section is a sheet's where it is at
// least `min_aspect` times as long as thick (W ≥ min_aspect · 2r; a limb's is 0.8, a cube's
// across its diagonal about 4, a bowl's at 96³ over 30). A terminal branch across a sheet
// shorter than `scale` × W is pruned, shortest first, as long as its branch node keeps two other
// branches, and again on what is left until none is: a sheet's tree comes down to the paths
// through it.
struct Spur {
    double length;
    std::size_t branch;
};

// The median width and aspect of the sections across a branch at a quarter, half and three
// quarters of its length; its length.
struct BranchSections {
    double length = 0.0;
    double width = 0.0;
    double aspect = 0.0;
};

BranchSections branch_sections(const SkeletonGraph& g, const std::vector<int>& points, const InteriorMask& mask,
                               const std::vector<float>& distance) {
    auto P = [&](std::size_t i) -> const Vec& { return g.points[static_cast<std::size_t>(points[i])]; };
    std::vector<double> along{0.0};
    for (std::size_t i = 1; i < points.size(); ++i) along.push_back(along.back() + (P(i) - P(i - 1)).norm());
    const double length = along.back();
    std::array<double, 3> width{}, aspect{};
    for (std::size_t q = 0; q < 3; ++q) {
        const double at = length * static_cast<double>(q + 1) / 4.0;
        const auto i = static_cast<std::size_t>(std::lower_bound(along.begin(), along.end(), at) - along.begin());
        const std::size_t lo = i >= 2 ? i - 2 : 0, hi = std::min(points.size() - 1, i + 2);
        const Vec& p = P(i);
        Vec tangent = P(hi) - P(lo);
        if (tangent.norm() < 1e-9) tangent = Vec::UnitX();
        const SectionExtent e =
            section_extent(cross_section_area(mask, p, tangent), distance_at(mask.geom, distance, p));
        width[q] = e.width;
        aspect[q] = e.aspect;
    }
    std::sort(width.begin(), width.end());
    std::sort(aspect.begin(), aspect.end());
    return {length, width[1], aspect[1]};
}

// Removes the spurs, shortest first, while the branch node keeps two other branches; how many.
std::size_t remove_spurs(SkeletonGraph& g, const SkeletonAnalysis& a, std::vector<Spur> spurs) {
    std::stable_sort(spurs.begin(), spurs.end(), [](const Spur& x, const Spur& y) { return x.length < y.length; });
    std::vector<int> degree = a.degree;
    std::vector<std::uint8_t> remove(g.points.size(), 0);
    std::size_t now = 0;
    for (const Spur& s : spurs) {
        const auto& br = a.branches[s.branch];
        const bool front_is_terminal = a.degree[static_cast<std::size_t>(br.points.front())] == 1;
        const int node = front_is_terminal ? br.points.back() : br.points.front();
        if (degree[static_cast<std::size_t>(node)] <= 2) continue;
        --degree[static_cast<std::size_t>(node)];
        for (int p : br.points)
            if (p != node) remove[static_cast<std::size_t>(p)] = 1;
        ++now;
    }
    if (now > 0) g = remove_points(g, remove);
    return now;
}

// Terminal branches that lie across a sheet. On a wall a few voxels thick (a cup, a bowl, a
// chair's seat) the traces make a net and the ring rule leaves a tree of it, whose terminal
// branches run a little way over the sheet rather than out of the object. The width of the
// interior across a branch is W = AreaCS / (2 r) at its middle (the median over the samples at
// a quarter, half and three quarters of its length; r the inscribed radius): about 1.6 r in a
// limb, the length of the section's curve on a sheet. The section is a sheet's where it is at
// least `min_aspect` times as long as thick (W ≥ min_aspect · 2r; a limb's is 0.8, a cube's
// across its diagonal about 4, a bowl's at 96³ over 30). A terminal branch across a sheet
// shorter than `scale` × W is pruned, shortest first, as long as its branch node keeps two other
// branches, and again on what is left until none is: a sheet's tree comes down to the paths
// through it.
std::size_t prune_sheet_spurs(SkeletonGraph& g, const ForceField& field, const std::vector<float>& distance,
                              double scale, double min_aspect) {
    InteriorMask mask{field.geom, field.interior, 0};
    std::size_t pruned = 0;
    for (int pass = 0; pass < 256; ++pass) {
        const SkeletonAnalysis a = branch_structure(g);
        std::vector<Spur> spurs;
        for (std::size_t b = 0; b < a.branches.size(); ++b) {
            const auto& br = a.branches[b];
            if (br.type != BranchType::TerminalToBranchNode || br.points.size() < 5) continue;
            const BranchSections sec = branch_sections(g, br.points, mask, distance);
            if (sec.aspect >= min_aspect && sec.length < scale * sec.width) spurs.push_back({sec.length, b});
        }
        const std::size_t now = spurs.empty() ? 0 : remove_spurs(g, a, std::move(spurs));
        if (now == 0) break;
        pruned += now;
    }
    return pruned;
}

}  // namespace

const OptionKeys<SkeletonOptions>& skeleton_keys() {
    using O = SkeletonOptions;
    static const auto keys =
        OptionKeys<O>()
            .number("skeleton.step", &O::step, 0.01, 2.0, "force-following step sigma, in voxels")
            .number("skeleton.max_steps", &O::max_steps, 10, 1000000, "step limit of one trace")
            .number("skeleton.divergence_percent", &O::divergence_percent, 0.0, 100.0,
                    "level-1 skeleton: trace from this percentage of the divergence minima (0: core skeleton only)")
            .number("skeleton.min_segment_points", &O::min_segment_points, 1, 1000,
                    "level-1 segments with fewer points are dropped")
            .number("skeleton.level1_min_distance", &O::level1_min_distance, 0.0, 100.0,
                    "level-1 seeds closer than this (voxels) to the skeleton so far are skipped (they only make spurs)")
            .flag("skeleton.extend_terminals", &O::extend_terminals,
                  "extend terminal attracting nodes against the flow along the limb's axis to its end")
            .number("skeleton.level1_max_traces", &O::level1_max_traces, 0, 100000,
                    "keep at most this many level-1 traces (seeds in order, most negative divergence first)")
            .number("skeleton.level1_spur_scale", &O::level1_spur_scale, 0.0, 100.0,
                    "level-1 seeds closer to the skeleton than this many of their inscribed radii are skipped, and "
                    "level-1 terminal branches ending that close to their branch node pruned (0: never)")
            .number("skeleton.prune_length", &O::prune_length, 0.0, 1000.0,
                    "terminal branches (terminal to branch node) shorter than this, in voxels, are pruned as spurs")
            .number("skeleton.sheet_spur_scale", &O::sheet_spur_scale, 0.0, 100.0,
                    "terminal branches shorter than this times the width of the interior's cross-section across them "
                    "(AreaCS / inscribed diameter) are pruned, repeatedly: on a wall a few voxels thick they run "
                    "across the sheet, not out of it (0: never)")
            .number("skeleton.sheet_aspect", &O::sheet_aspect, 1.0, 1000.0,
                    "a cross-section at least this many times as long as it is thick (AreaCS / inscribed diameter²) is "
                    "a sheet's, for skeleton.sheet_spur_scale")
            .number("skeleton.bridge_distance", &O::bridge_distance, 0.0, 100.0,
                    "join skeleton components whose nearest points are this close (voxels) and see each other inside "
                    "the object (0: never)")
            .number("skeleton.smooth_sigma", &O::smooth_sigma, 0.0, 10.0,
                    "rubber-band smoothing: sleeve radius in voxels around each skeleton point (0: no smoothing)")
            .number(
                "skeleton.merge_distance", [](auto& o) -> auto& { return o.critical.merge_distance; }, 0.0, 2.0,
                "critical points of one type closer than this (voxels) are merged into one")
            .number(
                "skeleton.cell_subdivision", [](auto& o) -> auto& { return o.critical.min_depth; }, 0, 4,
                "levels of each candidate cell subdivided before Newton, so a cell holding several critical points "
                "gives each (0: Newton from the cell's centre first, one point per cell)")
            .flag("skeleton.connect", &O::connect,
                  "join skeleton pieces lying in one connected piece of the interior by medial paths through it (parts "
                  "thinner than the field resolves)")
            .flag("skeleton.break_rings", &O::break_rings,
                  "break skeleton cycles that are not tunnels until each component's rings equal its voxel genus")
            .number(
                "skeleton.tunnel_fraction", [](auto& o) -> auto& { return o.rings.tunnel_fraction; }, 0.0, 1.0,
                "a skeleton cycle whose spanning fan (triangles from its centroid) lies at least this fraction outside "
                "the object encircles a tunnel; other cycles are broken")
            .flag(
                "skeleton.keep_other_rings", [](auto& o) -> auto& { return o.rings.keep_others; },
                "keep cycles that fail the tunnel test where a component has fewer tunnel cycles than its voxel genus");
    return keys;
}

ConfigSchema skeleton_schema() {
    return skeleton_keys().schema();
}

const ConfigSchema& skeleton_command_schema() {
    static const ConfigSchema schema = [] {
        ConfigSchema s = volume_schema();
        s.merge(skeleton_schema());
        return s;
    }();
    return schema;
}

void SkeletonOptions::validate() const {
    skeleton_keys().validate(*this);
    rings.validate();
}

SkeletonOptions skeleton_options(const Config& c) {
    return skeleton_keys().read(c);
}

SkeletonResult compute_skeleton(const ForceField& field, const SkeletonOptions& o) {
    InteriorMask mask{field.geom, field.interior, 0};
    for (std::uint8_t v : field.interior) mask.count += v != 0;
    return compute_skeleton(field, interior_volume(mask), o);
}

namespace {

// The skeleton of one field, step by step (docs/method.md §4): graph nodes at the critical points,
// the core traces from the saddles, the terminals extended to their limbs' ends, the level-1
// traces from divergence minima, the pieces joined, the rings fixed to the object's genus, the
// spurs pruned, then analysis and smoothing.
class SkeletonBuilder {
public:
    SkeletonBuilder(const ForceField& field, const InteriorVolume& volume, const SkeletonOptions& o)
        : field_(field), volume_(volume), o_(o), s_(field), g_(r_.graph) {}

    SkeletonResult build() {
        auto t = Clock::now();
        critical_nodes();
        r_.seconds_critical = seconds_since(t);
        t = Clock::now();
        core_traces();
        r_.seconds_core = seconds_since(t);
        if (o_.extend_terminals) extend_terminals(false);
        t = Clock::now();
        const std::size_t core_points = g_.points.size();  // later points come from level-1 traces
        if (o_.divergence_percent > 0) level1_traces();
        level1_point_.assign(g_.points.size(), 0);
        for (std::size_t i = core_points; i < g_.points.size(); ++i) level1_point_[i] = 1;
        if (o_.extend_terminals && core_points < g_.points.size()) extend_terminals(true);
        r_.seconds_level1 = seconds_since(t);
        t = Clock::now();
        join_pieces();
        r_.seconds_topology = volume_.seconds_topology;
        for (const auto& c : volume_.topology.components) r_.voxel_components.push_back(c);
        const VoxelTopology target = ring_target();
        for (const auto& c : target.components) r_.ring_target.push_back(c.genus);
        if (o_.break_rings) fix_rings(target);
        prune_spurs();
        if (o_.sheet_spur_scale > 0)
            r_.sheet_spurs = prune_sheet_spurs(g_, field_, volume_.distance, o_.sheet_spur_scale, o_.sheet_aspect);
        // Centricity (hop counts: the graph, not the positions) once the graph is final.
        r_.analysis = analyze_skeleton(g_);
        r_.seconds_graph = seconds_since(t);
        t = Clock::now();
        if (o_.smooth_sigma > 0) {
            const SmoothingStats st = smooth_skeleton(g_, r_.analysis, o_.smooth_sigma);
            r_.smoothing_max_move = st.max_move;
            r_.smoothing_length_before = st.length_before;
            r_.smoothing_length_after = st.length_after;
        }
        r_.seconds_smooth = seconds_since(t);
        r_.component_rings = rings_per_component(g_, volume_.topology, field_.geom);
        return std::move(r_);
    }

private:
    // A terminal to extend against the flow: its node and the directions to try.
    struct End {
        int node;
        std::vector<Vec> dirs;
    };

    // Inscribed radius (voxels) at a point.
    double radius_at(const Vec& p) const { return distance_at(field_.geom, volume_.distance, p); }
    // The level-1 spur rule: a seed closer to the skeleton than level1_spur_scale times its
    // distance to the surface, or a level-1 terminal branch ending that close to its branch node,
    // lies in a round part the skeleton already crosses (a sphere's divergence minima all trace
    // to its centre), not in a limb it misses.
    bool spur_rule() const { return o_.level1_spur_scale > 0 && o_.divergence_percent > 0; }

    // Graph nodes for every critical point first; traces add their points after.
    void critical_nodes() {
        r_.critical_points = find_critical_points(field_, o_.critical);
        for (std::size_t c = 0; c < r_.critical_points.size(); ++c) {
            g_.points.push_back(r_.critical_points[c].position);
            g_.critical_point.push_back(static_cast<int>(c));
            critical_index_.add(r_.critical_points[c].position, static_cast<int>(c));
        }
    }

    int add_point(const Vec& p) {
        const int id = static_cast<int>(g_.points.size());
        g_.points.push_back(p);
        g_.critical_point.push_back(-1);
        return id;
    }
    void count_end(TraceEnd end) { ++r_.trace_ends[static_cast<std::size_t>(end)]; }

    // The node a trace that reversed ends at: a known critical point in the surrounding cell, else
    // the reversal point becomes one (and later traces reversing nearby join it).
    int reversal_node(const Vec& at, std::vector<int>& ids) {
        int node = critical_index_.near(at, 1.0);
        if (node < 0) node = reversal_index_.near(at, 1.0);
        if (node >= 0) return node;
        CriticalPoint cp;
        cp.position = at;
        cp.type = CriticalType::Reversal;
        cp.eigenvalues.setZero();
        cp.eigenvectors.setZero();
        r_.critical_points.push_back(cp);
        node = static_cast<int>(g_.points.size());
        g_.points.push_back(at);
        g_.critical_point.push_back(static_cast<int>(r_.critical_points.size()) - 1);
        reversal_index_.add(at, node);
        ids.push_back(node);
        return node;
    }

    // Appends a trace from node `from`, joining existing skeleton points it comes within σ of.
    // `require_join`: a trace that joins nothing, or joins within min_segment_points, is dropped.
    void accept(int from, const Trace& tr, bool require_join) {
        int join = -1;
        std::size_t n = 0;
        for (; n < tr.points.size(); ++n) {
            const int q = n >= 1 ? skeleton_index_.near(tr.points[n], o_.step) : -1;
            if (q >= 0 && q != from) {
                join = q;
                break;
            }
        }
        const bool joined = join >= 0 || tr.end == TraceEnd::CriticalPoint;
        if (require_join && (!joined || static_cast<int>(n) < o_.min_segment_points)) {
            count_end(TraceEnd::Dropped);
            return;
        }
        std::vector<int> ids;
        int prev = from;
        for (std::size_t i = 0; i < n; ++i) {
            const int id = add_point(tr.points[i]);
            g_.edges.emplace_back(prev, id);
            ids.push_back(id);
            prev = id;
        }
        if (join >= 0) {
            g_.edges.emplace_back(prev, join);
            count_end(TraceEnd::Segment);
        } else if (tr.end == TraceEnd::CriticalPoint) {
            g_.edges.emplace_back(prev, tr.joined_critical);  // critical point c is node c
            count_end(TraceEnd::CriticalPoint);
        } else if (tr.end == TraceEnd::Reversal) {
            g_.edges.emplace_back(prev, reversal_node(tr.reversal, ids));
            count_end(TraceEnd::Reversal);
        } else {
            count_end(tr.end);
        }
        for (int id : ids) skeleton_index_.add(g_.points[static_cast<std::size_t>(id)], id);
        skeleton_index_.add(g_.points[static_cast<std::size_t>(from)], from);
    }

    // Core skeleton: from each saddle along ± every outflow eigenvector, traced in parallel and
    // accepted in seed order.
    void core_traces() {
        struct Seed {
            int critical;
            Vec dir;
        };
        std::vector<Seed> seeds;
        for (std::size_t c = 0; c < r_.critical_points.size(); ++c) {
            const auto& cp = r_.critical_points[c];
            if (cp.type != CriticalType::Saddle) continue;
            for (int q = 0; q < 3; ++q)
                if (cp.eigenvalues[q] > 0)
                    for (double sign : {1.0, -1.0})
                        seeds.push_back({static_cast<int>(c), sign * cp.eigenvectors.col(q)});
        }
        std::vector<Trace> traces(seeds.size());
        {
            Progress progress("skeleton (core)", seeds.size());
            tbb::parallel_for(std::size_t{0}, seeds.size(), [&](std::size_t i) {
                const auto& seed = seeds[i];
                traces[i] = follow(s_, r_.critical_points[static_cast<std::size_t>(seed.critical)].position, seed.dir,
                                   seed.critical, critical_index_, o_);
                progress.advance();
            });
        }
        for (std::size_t i = 0; i < seeds.size(); ++i) accept(seeds[i].critical, traces[i], false);
        r_.core_traces = seeds.size();
    }

    std::vector<std::vector<int>> adjacency() const {
        std::vector<std::vector<int>> adjacent(g_.points.size());
        for (const auto& [u, v] : g_.edges) {
            adjacent[static_cast<std::size_t>(u)].push_back(v);
            adjacent[static_cast<std::size_t>(v)].push_back(u);
        }
        return adjacent;
    }

    // The branch's direction at terminal i: from the point a few steps along it (a level-1
    // trace's first point lies on its seed).
    Vec outward(const std::vector<std::vector<int>>& adjacent, std::size_t i) const {
        std::size_t prev = i, cur = static_cast<std::size_t>(adjacent[i][0]);
        for (int k = 1; k < 5 && adjacent[cur].size() == 2; ++k) {
            const auto next = static_cast<std::size_t>(adjacent[cur][0]) == prev ? adjacent[cur][1] : adjacent[cur][0];
            prev = cur;
            cur = static_cast<std::size_t>(next);
        }
        return Vec(g_.points[i] - g_.points[cur]);
    }

    // ± each eigenvector of a critical point that does not turn back against dirs.front().
    static void add_eigen_directions(const CriticalPoint& cp, std::vector<Vec>& dirs) {
        for (int q = 0; q < 3; ++q)
            for (double sign : {1.0, -1.0}) {
                const Vec d = sign * cp.eigenvectors.col(q);
                if (d.norm() > 0 && d.normalized().dot(dirs.front()) > -0.5) dirs.push_back(d.normalized());
            }
    }

    // The terminals to extend: attracting nodes, or (from_seeds) the seeds of level-1 traces (a
    // divergence minimum lies inside a limb, short of its end; it has no eigenvectors: its
    // branch's direction only). The limb need not continue the branch: at an L's corner the
    // branch comes down the upright and the foot leaves sideways; at a T's top both arms of the
    // crossbar do. So every direction that does not turn back into the branch (the branch's own,
    // ± each eigenvector of the node) is tried.
    std::vector<End> terminal_ends(bool from_seeds) const {
        const auto adjacent = adjacency();
        std::vector<End> ends;
        for (std::size_t i = 0; i < g_.points.size(); ++i) {
            const int c = g_.critical_point[i];
            if (adjacent[i].size() != 1) continue;
            const bool attracting =
                c >= 0 && r_.critical_points[static_cast<std::size_t>(c)].type == CriticalType::Attracting;
            if (from_seeds ? (c >= 0 || !level1_point_[i]) : !attracting) continue;
            const Vec out = outward(adjacent, i);
            if (out.norm() == 0) continue;
            End e{static_cast<int>(i), {out.normalized()}};
            if (c >= 0) add_eigen_directions(r_.critical_points[static_cast<std::size_t>(c)], e.dirs);
            ends.push_back(std::move(e));
        }
        return ends;
    }

    // The traces against the flow from one terminal that are limbs: the one reaching farthest,
    // and any other reaching at least half as far and twice as far as the nearest wall (the
    // shortest trace), ending away from the limbs already taken.
    std::vector<Trace> limb_traces(const End& end) const {
        static const NearestIndex none;
        const Vec& from = g_.points[static_cast<std::size_t>(end.node)];
        struct Tried {
            double reach;
            bool straight;  // the branch's own direction (tried first)
            Trace trace;
        };
        std::vector<Tried> tried;
        for (const Vec& d : end.dirs) {
            Trace tr = follow(s_, from, d, -1, none, o_, -1.0);
            const double reach = tr.points.empty() ? 0.0 : (tr.points.back() - from).norm();
            tried.push_back({reach, tried.empty(), std::move(tr)});
        }
        std::stable_sort(tried.begin(), tried.end(), [](const Tried& a, const Tried& b) { return a.reach > b.reach; });
        std::vector<Trace> limbs;
        if (tried.empty() || tried.front().reach <= 0.0) return limbs;
        const double best = tried.front().reach, wall = tried.back().reach;
        // A round end (a sphere, a cap) reaches its wall about as far in every direction, up to
        // the voxel staircase: there the branch goes on straight rather than sideways where
        // round-off happens to reach a little farther. A limb leaving sideways (an L's foot, a
        // T's arms) reaches many voxels farther than the wall ahead.
        const auto straight = std::ranges::find_if(tried, &Tried::straight);
        if (straight->reach >= best - std::max(1.0, 0.05 * best)) std::rotate(tried.begin(), straight, straight + 1);
        for (auto& [reach, is_straight, tr] : tried) {
            if (!limbs.empty()) {
                if (reach < 0.5 * best || reach < 2.0 * wall) break;
                bool apart = true;
                for (const Trace& taken : limbs) apart &= (taken.points.back() - tr.points.back()).norm() > best;
                if (!apart) continue;
            }
            limbs.push_back(std::move(tr));
        }
        return limbs;
    }

    // Limbs end in an attracting node short of their tip (the field flows in along the limb's
    // axis); each such terminal is extended against the flow, on the axis, to the limb's end.
    // Called for the attracting nodes before the level-1 traces (which may then join the
    // extensions) and for the level-1 seeds after them.
    void extend_terminals(bool from_seeds) {
        const std::vector<End> ends = terminal_ends(from_seeds);
        std::vector<std::vector<Trace>> ext(ends.size());
        tbb::parallel_for(std::size_t{0}, ends.size(), [&](std::size_t i) { ext[i] = limb_traces(ends[i]); });
        level1_point_.resize(g_.points.size(), 0);
        const std::uint8_t born = from_seeds ? 1 : 0;
        for (std::size_t i = 0; i < ends.size(); ++i)
            for (const Trace& tr : ext[i]) {
                int prev = ends[i].node;
                const std::size_t first = g_.points.size();
                for (const Vec& p : tr.points) {
                    if (skeleton_index_.near(p, o_.step) >= 0 && prev != ends[i].node) break;
                    const int id = add_point(p);
                    g_.edges.emplace_back(prev, id);
                    level1_point_.push_back(born);
                    prev = id;
                }
                for (std::size_t q = first; q < g_.points.size(); ++q)
                    skeleton_index_.add(g_.points[q], static_cast<int>(q));
                ++r_.extensions;
            }
    }

    // Level-1: from divergence minima until they meet the skeleton; at most level1_max_traces.
    void level1_traces() {
        const auto starts = divergence_seeds(field_, o_.divergence_percent);
        r_.level1_seeds = starts.size();
        std::vector<Trace> l1(starts.size());
        Progress progress("skeleton (level 1)", starts.size());
        tbb::parallel_for(std::size_t{0}, starts.size(), [&](std::size_t i) {
            Vec dir = s_.at(starts[i]);
            if (dir.norm() > 0) dir.normalize();
            l1[i] = follow(s_, starts[i] - o_.step * dir, dir, -1, critical_index_, o_);
            progress.advance();
        });
        for (std::size_t i = 0; i < starts.size() && r_.level1_traces < o_.level1_max_traces; ++i) {
            const std::size_t before_points = g_.points.size(), before_edges = g_.edges.size();
            // A seed near the skeleton lies in a part the skeleton already reaches: it would only
            // add a spur.
            const double keep_off =
                std::max(o_.level1_min_distance, spur_rule() ? o_.level1_spur_scale * radius_at(starts[i]) : 0.0);
            if (skeleton_index_.any_within(starts[i], keep_off)) {
                count_end(TraceEnd::Dropped);
                continue;
            }
            const int id = add_point(starts[i]);  // the seed point becomes the trace's first node
            const std::size_t dropped = r_.trace_ends[static_cast<std::size_t>(TraceEnd::Dropped)];
            accept(id, l1[i], true);
            if (r_.trace_ends[static_cast<std::size_t>(TraceEnd::Dropped)] != dropped) {
                g_.points.resize(before_points);
                g_.critical_point.resize(before_points);
                g_.edges.resize(before_edges);
            } else {
                ++r_.level1_traces;
            }
        }
    }

    // Components close together joined, pieces in one piece of the interior joined through it,
    // repeated edges removed.
    void join_pieces() {
        if (o_.bridge_distance > 0) r_.bridges = bridge_components(s_, g_, o_.bridge_distance);
        if (o_.connect) {
            const Connection c = connect_through_interior(g_, field_.geom, field_.interior, volume_.distance);
            r_.connections = c.joins;
            r_.connection_points = c.points_added;
        }
        level1_point_.resize(g_.points.size(), 0);
        r_.duplicate_edges = simplify_edges(g_);
    }

    // The ring target: the voxel genus, capped by the surface's; where the interior fell into
    // several pieces, the cap goes to the largest pieces first.
    VoxelTopology ring_target() const {
        VoxelTopology target = volume_.topology;
        if (o_.genus_cap < 0) return target;
        std::vector<std::size_t> order(target.components.size());
        std::iota(order.begin(), order.end(), std::size_t{0});
        std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
            return target.components[a].voxels > target.components[b].voxels;
        });
        long left = o_.genus_cap;
        for (std::size_t c : order) {
            auto& genus = target.components[c].genus;
            genus = static_cast<int>(std::min<long>(genus, left));
            left -= genus;
        }
        return target;
    }

    // Cycles that are not tunnels broken; the tunnels the traces missed compete with the cycles
    // kept: closed and threaded up to twice the target, then broken back to it, shortest tunnels
    // kept. A loop round a cup's rim passes the fan test (its fan spans the cup's opening) though
    // it contracts through the bottom; the handle's loop, which the traces leave open, is shorter
    // and wins.
    void fix_rings(const VoxelTopology& target) {
        const auto& distance = volume_.distance;
        r_.ring_breaking = break_false_rings(g_, target, field_.geom, distance, o_.rings);
        RingOptions ro = o_.rings;
        ro.step = o_.step;
        VoxelTopology room = target;
        for (auto& c : room.components) c.genus *= 2;
        r_.ring_breaking.tunnels_closed = close_missing_tunnels(g_, room, field_.geom, distance, ro);
        r_.ring_breaking.tunnels_threaded =
            thread_missing_tunnels(g_, room, field_.geom, field_.interior, distance, ro);
        if (r_.ring_breaking.tunnels_closed + r_.ring_breaking.tunnels_threaded > 0) {
            const RingBreaking again = break_false_rings(g_, target, field_.geom, distance, o_.rings);
            r_.ring_breaking.edges_removed += again.edges_removed;
            r_.ring_breaking.tunnels_kept = again.tunnels_kept;
            r_.ring_breaking.others_kept = again.others_kept;
            r_.ring_breaking.rings_after = again.rings_after;
        }
        level1_point_.resize(g_.points.size(), 0);
    }

    // Whether a terminal branch is a spur: shorter than prune_length, or (the level-1 spur rule)
    // a level-1 tip ending within level1_spur_scale inscribed radii of its branch node.
    bool is_spur(const SkeletonBranch& b) const {
        double len = 0;
        for (std::size_t i = 1; i < b.points.size(); ++i)
            len += (g_.points[static_cast<std::size_t>(b.points[i])] -
                    g_.points[static_cast<std::size_t>(b.points[i - 1])])
                       .norm();
        const bool front_is_terminal = r_.analysis.degree[static_cast<std::size_t>(b.points.front())] == 1;
        const auto tip = static_cast<std::size_t>(front_is_terminal ? b.points.front() : b.points.back());
        const auto node = static_cast<std::size_t>(front_is_terminal ? b.points.back() : b.points.front());
        const bool level1_spur =
            spur_rule() && level1_point_[tip] &&
            (g_.points[tip] - g_.points[node]).norm() < o_.level1_spur_scale * radius_at(g_.points[node]);
        return len < o_.prune_length || level1_spur;
    }

    // Marks a terminal branch's points for removal, all but its branch node.
    void mark_all_but_branch_node(const SkeletonBranch& b, std::vector<std::uint8_t>& remove) const {
        const bool front_is_terminal = r_.analysis.degree[static_cast<std::size_t>(b.points.front())] == 1;
        for (std::size_t i = 0; i < b.points.size(); ++i) {
            const bool branch_end = front_is_terminal ? i + 1 == b.points.size() : i == 0;
            if (!branch_end) remove[static_cast<std::size_t>(b.points[i])] = 1;
        }
    }

    // Prunes spurs (terminal branch to branch node), up to three passes.
    void prune_spurs() {
        r_.analysis = branch_structure(g_);
        for (int pass = 0; pass < 3 && (o_.prune_length > 0 || spur_rule()); ++pass) {
            std::vector<std::uint8_t> remove(g_.points.size(), 0);
            bool any = false;
            for (const auto& b : r_.analysis.branches) {
                if (b.type != BranchType::TerminalToBranchNode || !is_spur(b)) continue;
                mark_all_but_branch_node(b, remove);
                any = true;
                ++r_.pruned;
            }
            if (!any) break;
            std::vector<std::uint8_t> still;
            for (std::size_t i = 0; i < g_.points.size(); ++i)
                if (!remove[i]) still.push_back(level1_point_[i]);
            level1_point_ = std::move(still);
            g_ = remove_points(g_, remove);
            r_.analysis = branch_structure(g_);
        }
    }

    const ForceField& field_;
    const InteriorVolume& volume_;
    const SkeletonOptions& o_;
    const FieldSampler s_;
    SkeletonResult r_;
    SkeletonGraph& g_;
    NearestIndex critical_index_, skeleton_index_, reversal_index_;  // critical_index_ ids are node ids
    std::vector<std::uint8_t> level1_point_;  // per point: added by a level-1 trace (or its extension)
};

}  // namespace

SkeletonResult compute_skeleton(const ForceField& field, const InteriorVolume& volume, const SkeletonOptions& o) {
    SKELSEG_ASSERT(volume.mask.geom.dims == field.geom.dims && volume.distance.size() == field.interior.size(),
                   "the volume of the field's own grid");
    o.validate();
    return SkeletonBuilder(field, volume, o).build();
}

nlohmann::json topology_json(const SkeletonResult& s) {
    nlohmann::json comps = nlohmann::json::array();
    long genus = 0, rings = 0, target = 0;
    bool match = true, on_target = true;
    for (std::size_t c = 0; c < s.voxel_components.size(); ++c) {
        const auto& v = s.voxel_components[c];
        const long k = c < s.component_rings.size() ? s.component_rings[c] : 0;
        const long aim = c < s.ring_target.size() ? s.ring_target[c] : v.genus;
        comps.push_back({{"voxels", v.voxels},
                         {"euler", v.euler},
                         {"cavities", v.cavities},
                         {"genus", v.genus},
                         {"rings", k},
                         {"ring_target", aim}});
        genus += v.genus;
        rings += k;
        target += aim;
        match = match && k == v.genus;
        on_target = on_target && k == aim;
    }
    const auto& b = s.ring_breaking;
    return {{"voxel_components", comps},
            {"voxel_genus", genus},
            {"rings", rings},
            {"rings_match_genus", match},
            {"ring_target", target},
            {"rings_match_target", on_target},
            {"duplicate_edges_removed", s.duplicate_edges},
            {"ring_breaking",
             {{"rings_before", b.rings_before},
              {"rings_after", b.rings_after},
              {"edges_removed", b.edges_removed},
              {"tunnels_kept", b.tunnels_kept},
              {"others_kept", b.others_kept},
              {"tunnels_closed", b.tunnels_closed},
              {"tunnels_threaded", b.tunnels_threaded}}}};
}

void write_skeleton(const std::filesystem::path& dir, const SkeletonResult& s, const GridGeometry& geom,
                    const nlohmann::json& extra) {
    const auto& g = s.graph;
    const auto& a = s.analysis;
    // Only points on the skeleton (an edge, or a lone critical point when there is no edge).
    std::vector<int> out_id(g.points.size(), -1);
    std::vector<int> kept;
    for (std::size_t i = 0; i < g.points.size(); ++i)
        if (a.degree[i] > 0 || (g.edges.empty() && g.critical_point[i] >= 0)) {
            out_id[i] = static_cast<int>(kept.size());
            kept.push_back(static_cast<int>(i));
        }
    std::string obj = "# skelseg skeleton: vertices and line segments, world coordinates\n", cg;
    cg = fmt::format("# D:3 NV:{} NE:{}\n", kept.size(), g.edges.size());
    for (int i : kept) {
        const Vec w = geom.world(g.points[static_cast<std::size_t>(i)]);
        obj += fmt::format("v {} {} {}\n", w.x(), w.y(), w.z());
        cg += fmt::format("v {} {} {}\n", w.x(), w.y(), w.z());
    }
    for (const auto& [u, v] : g.edges) {
        obj +=
            fmt::format("l {} {}\n", out_id[static_cast<std::size_t>(u)] + 1, out_id[static_cast<std::size_t>(v)] + 1);
        cg +=
            fmt::format("e {} {}\n", out_id[static_cast<std::size_t>(u)] + 1, out_id[static_cast<std::size_t>(v)] + 1);
    }
    write_text_atomically(dir / "skeleton.obj", obj);
    write_text_atomically(dir / "skeleton.cg", cg);

    std::string cp = "id,type,x,y,z,eigenvalue0,eigenvalue1,eigenvalue2,on_skeleton\n";
    std::vector<std::uint8_t> on(s.critical_points.size(), 0);
    for (std::size_t i = 0; i < g.points.size(); ++i)
        if (g.critical_point[i] >= 0 && a.degree[i] > 0) on[static_cast<std::size_t>(g.critical_point[i])] = 1;
    for (std::size_t c = 0; c < s.critical_points.size(); ++c) {
        const auto& p = s.critical_points[c];
        const Vec w = geom.world(p.position);
        cp += fmt::format("{},{},{},{},{},{},{},{},{}\n", c, to_string(p.type), w.x(), w.y(), w.z(), p.eigenvalues[0],
                          p.eigenvalues[1], p.eigenvalues[2], on[c]);
    }
    write_text_atomically(dir / "critical_points.csv", cp);

    std::string br = "id,type,ring,points,length,priority,start_point,end_point\n";
    for (std::size_t b = 0; b < a.branches.size(); ++b) {
        const auto& x = a.branches[b];
        double len = 0;
        for (std::size_t i = 1; i < x.points.size(); ++i)
            len +=
                (g.points[static_cast<std::size_t>(x.points[i])] - g.points[static_cast<std::size_t>(x.points[i - 1])])
                    .norm();
        br += fmt::format("{},{},{},{},{},{},{},{}\n", b, static_cast<int>(x.type), x.ring ? 1 : 0, x.points.size(),
                          len * geom.voxel_size, x.priority, out_id[static_cast<std::size_t>(x.points.front())] + 1,
                          out_id[static_cast<std::size_t>(x.points.back())] + 1);
    }
    write_text_atomically(dir / "branches.csv", br);

    std::size_t by_type[4] = {0, 0, 0, 0}, crit[4] = {0, 0, 0, 0};
    for (int i : kept) ++by_type[static_cast<int>(a.node_type[static_cast<std::size_t>(i)])];
    for (const auto& p : s.critical_points) ++crit[static_cast<int>(p.type)];
    nlohmann::json report = extra;
    report["critical_points"] = {
        {"attracting", crit[0]}, {"repelling", crit[1]}, {"saddle", crit[2]}, {"reversal", crit[3]}};
    report["skeleton"] = {{"points", kept.size()},      {"edges", g.edges.size()},    {"terminal_nodes", by_type[1]},
                          {"common_nodes", by_type[2]}, {"branch_nodes", by_type[3]}, {"branches", a.branches.size()},
                          {"rings", a.rings},           {"components", a.components}};
    report["topology"] = topology_json(s);
    report["bridges"] = s.bridges;
    report["sheet_spurs"] = s.sheet_spurs;
    report["connections"] = {{"joins", s.connections}, {"points", s.connection_points}};
    report["terminal_extensions"] = s.extensions;
    report["pruned_spurs"] = s.pruned;
    report["traces"] = {{"core", s.core_traces},
                        {"level1_seeds", s.level1_seeds},
                        {"level1_kept", s.level1_traces},
                        {"ended_at_critical_point", s.trace_ends[0]},
                        {"joined_segment", s.trace_ends[1]},
                        {"reversal", s.trace_ends[2]},
                        {"left_object", s.trace_ends[3]},
                        {"step_limit", s.trace_ends[4]},
                        {"dropped", s.trace_ends[5]}};
    report["seconds"]["topology"] = s.seconds_topology;
    report["seconds"]["critical_points"] = s.seconds_critical;
    report["seconds"]["core_skeleton"] = s.seconds_core;
    report["seconds"]["level1_skeleton"] = s.seconds_level1;
    report["seconds"]["graph"] = s.seconds_graph;
    report["seconds"]["smooth"] = s.seconds_smooth;
    report["smoothing"] = {{"sigma_max_move_voxels", s.smoothing_max_move},
                           {"length_before_voxels", s.smoothing_length_before},
                           {"length_after_voxels", s.smoothing_length_after}};
    write_text_atomically(dir / "report.json", report.dump(2) + "\n");
}

}  // namespace skelseg
