// The segmentation's hierarchy (each part segmented again), the creases and the part count.
#include "pipeline/segment.hpp"

#include "core/clock.hpp"
#include "core/errors.hpp"
#include "core/mesh_info.hpp"
#include "graphcut/crease.hpp"
#include "graphcut/curvature.hpp"
#include "pipeline/level.hpp"

#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>
#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <numeric>
#include <optional>

namespace skelseg {
namespace {

long peak_rss_kb() {
    std::ifstream in("/proc/self/status");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
    return 0;
}

// The sub-mesh of the faces with one label, and the maps back.
struct SubMesh {
    TriMesh mesh;
    std::vector<int> face_of;    // sub face -> mesh face
    std::vector<int> vertex_of;  // sub vertex -> mesh vertex
};
SubMesh extract(const TriMesh& mesh, const Labels& labels, int label) {
    TriangleSoup soup;
    SubMesh out;
    std::vector<int> vmap(mesh.n_vertices(), -1);
    for (const auto f : mesh.faces()) {
        if (labels[static_cast<std::size_t>(f.idx())] != label) continue;
        std::array<int, 3> tri{};
        int k = 0;
        for (const auto v : mesh.fv_range(f)) {
            int& m = vmap[static_cast<std::size_t>(v.idx())];
            if (m < 0) {
                m = static_cast<int>(soup.points.size());
                const auto& p = mesh.point(v);
                soup.points.emplace_back(p[0], p[1], p[2]);
            }
            tri[static_cast<std::size_t>(k++)] = m;
        }
        soup.triangles.push_back(tri);
        soup.source_face.push_back(soup.triangles.size() - 1);
        out.face_of.push_back(f.idx());
    }
    soup.faces_in_file = soup.triangles.size();
    out.mesh = build_mesh(soup).tri;
    // The sub-mesh may have split a vertex (two fans of the part meeting there): each sub vertex
    // is the corner of its face's original at the same point.
    out.vertex_of.assign(out.mesh.n_vertices(), -1);
    for (const auto f : out.mesh.faces()) {
        const auto g = mesh.face_handle(out.face_of[static_cast<std::size_t>(f.idx())]);
        for (const auto v : out.mesh.fv_range(f))
            for (const auto w : mesh.fv_range(g))
                if (mesh.point(w) == out.mesh.point(v)) out.vertex_of[static_cast<std::size_t>(v.idx())] = w.idx();
    }
    return out;
}

// A sub-part's cuts index its own mesh: carried over to the mesh it was cut from.
void cuts_to_parent(std::vector<CutRecord>& cuts, std::size_t first, const SubMesh& sub) {
    auto vertex = [&](int& v) { v = sub.vertex_of[static_cast<std::size_t>(v)]; };
    for (std::size_t i = first; i < cuts.size(); ++i) {
        CutRecord& c = cuts[i];
        for (auto& l : c.loops) std::for_each(l.begin(), l.end(), vertex);
        for (auto& e : c.zone_outline) std::for_each(e.begin(), e.end(), vertex);
        for (auto& k : c.contours) std::for_each(k.begin(), k.end(), vertex);
        for (int& f : c.zone_faces) f = sub.face_of[static_cast<std::size_t>(f)];
        std::sort(c.zone_faces.begin(), c.zone_faces.end());
    }
}

// One part's refinement, computed on its own so that the parts of a level run in parallel and
// join the result in label order, as if one after the other.
struct PartRefinement {
    SubMesh sub;
    bool skipped = false;  // too small to refine
    SegmentResult result;  // its levels, cuts, failures and timings, and its parts' below
    Labels labels;         // per sub face
    std::vector<std::vector<int>> paths;
    std::optional<std::string> error;  // the refinement failed: the part stays unsplit
};

void segment_recursive(const TriMesh& mesh, const SegmentOptions& o, int level, int parent, const WholeMesh& whole,
                       SegmentResult& result, Labels& labels, std::vector<std::vector<int>>& paths, UpstreamMemo& memo,
                       const PreparedBoundary& prepared = {});

// A part spans at least this many voxels along its longest side: a smaller one is re-voxelized
// finer than its parent (a finger of a hand at 96³ would otherwise have a few voxels to its skeleton).
constexpr int kMinPartResolution = 32;

// `voxel_size`: the level's own, which its parts keep (hierarchy.same_voxel_size).
void refine_part(const TriMesh& mesh, const Labels& labels, int label, const SegmentOptions& o, int level,
                 const WholeMesh& whole, double voxel_size, UpstreamMemo& memo, PartRefinement& w) {
    w.sub = extract(mesh, labels, label);
    if (w.sub.mesh.n_faces() < 64) {
        w.skipped = true;
        return;
    }
    try {
        // The part is re-voxelized at about the level above's voxel size (the resolution across
        // the part that gives it), not at the full resolution across the part: the same detail,
        // a fraction of the voxels. Exactly the parent's size (voxel.size, on the parent's lattice)
        // was tried: it cut slivers of the parent's flank off near the part's open end (two of the
        // quadruped's legs, the cup), extra parts the rounded size does not make.
        SegmentOptions sub_options = o;
        if (o.hierarchy.same_voxel_size) {
            const double longest = bounding_box(w.sub.mesh).extent().maxCoeff();
            const auto res = static_cast<int>(std::lround(longest / voxel_size));
            sub_options.voxel.size = 0.0;
            sub_options.voxel.resolution = std::max(kMinPartResolution, res);
        }
        segment_recursive(w.sub.mesh, sub_options, level + 1, label, whole, w.result, w.labels, w.paths, memo);
    } catch (const std::exception& e) {
        // Any failure of a sub-part (bad input or not) leaves that part unsplit and is recorded.
        w.error = e.what();
    }
}

// Joins a part's refinement into this level's result: its levels and cuts (carried over to this
// mesh), its failures, and its parts, numbered on from `next`. Returns the new `next`.
int join_part(int level, int label, int next, PartRefinement& w, SegmentResult& result, Labels& labels,
              std::vector<std::vector<int>>& paths) {
    for (auto& f : w.result.part_failures) result.part_failures.push_back(std::move(f));
    result.seconds_prepare += w.result.seconds_prepare;
    if (w.error) {
        // What the failed attempt had recorded goes.
        spdlog::warn("level {} part {}: not refined: {}", level + 1, label, *w.error);
        result.part_failures.push_back({level + 1, label, *w.error});
        return next;
    }
    const std::size_t cuts_before = result.cuts.size(), runs_before = result.levels.size();
    for (auto& c : w.result.cuts) {
        c.run += runs_before;
        result.cuts.push_back(std::move(c));
    }
    for (auto& l : w.result.levels) result.levels.push_back(std::move(l));
    cuts_to_parent(result.cuts, cuts_before, w.sub);
    for (std::size_t f = 0; f < w.labels.size(); ++f)
        if (w.labels[f] > 0) labels[static_cast<std::size_t>(w.sub.face_of[f])] = next + w.labels[f] - 1;
    // The sub-part's label 0 keeps this part's label; its others are numbered on from `next`.
    paths.resize(static_cast<std::size_t>(next + static_cast<int>(w.paths.size()) - 1));
    for (std::size_t s = 0; s < w.paths.size(); ++s) {
        auto& path = paths[s == 0 ? static_cast<std::size_t>(label) : static_cast<std::size_t>(next) + s - 1];
        path = {label};
        path.insert(path.end(), w.paths[s].begin(), w.paths[s].end());
    }
    return next + *std::max_element(w.labels.begin(), w.labels.end());
}

// `whole`: the whole mesh's orientation (surface_orientation), kept by its parts: an open
// part's own faces say little about which way they face; and its area.
// `paths`: per label of `labels`, its hierarchy path from this level down (SegmentResult::paths).
// The parts of a level are refined in parallel, each on its own, and joined in label order: the
// result is the same at any thread count.
void segment_recursive(const TriMesh& mesh, const SegmentOptions& o, int level, int parent, const WholeMesh& whole,
                       SegmentResult& result, Labels& labels, std::vector<std::vector<int>>& paths, UpstreamMemo& memo,
                       const PreparedBoundary& prepared) {
    const auto t_level = Clock::now();
    LevelRun run = segment_level(mesh, whole, o, level, prepared, &memo);
    result.seconds_prepare += run.seconds_prepare;
    // Level 0's own wall time, then its parts' (from here to the return).
    struct PartsPhase {
        SegmentResult* result = nullptr;
        Clock::time_point start = Clock::now();
        ~PartsPhase() {
            if (result) result->wall.emplace_back("parts", seconds_since(start));
        }
    } parts_phase{level == 0 ? &result : nullptr};
    if (level == 0) result.wall.emplace_back("level 0", seconds_between(t_level, parts_phase.start));
    run.level.parent_label = parent;
    labels = run.labels;
    for (auto& c : run.cuts) {
        c.run = result.levels.size();
        result.cuts.push_back(std::move(c));
    }
    const double voxel_size = run.level.geom.voxel_size;
    WholeMesh below = whole;  // the parts' sheets are measured against the whole mesh's body
    if (!(below.medial_radius > 0)) below.medial_radius = run.medial_radius;
    result.levels.push_back(std::move(run.level));
    const int parts = *std::max_element(labels.begin(), labels.end()) + 1;
    paths.assign(static_cast<std::size_t>(parts), {});
    for (int label = 0; label < parts; ++label) paths[static_cast<std::size_t>(label)] = {label};
    if (level + 1 >= o.hierarchy.max_level) return;
    if (parts < 2) return;  // no cutting point: nothing to refine
    std::vector<PartRefinement> work(static_cast<std::size_t>(parts));
    const Labels& level_labels = run.labels;
    for (int label : run.unresolved) work[static_cast<std::size_t>(label)].skipped = true;  // no interior to refine
    tbb::parallel_for(0, parts, [&](int label) {
        if (work[static_cast<std::size_t>(label)].skipped) return;
        refine_part(mesh, level_labels, label, o, level, below, voxel_size, memo,
                    work[static_cast<std::size_t>(label)]);
    });
    int next = parts;
    for (int label = 0; label < parts; ++label) {
        PartRefinement& w = work[static_cast<std::size_t>(label)];
        if (!w.skipped) next = join_part(level, label, next, w, result, labels, paths);
    }
}

}  // namespace

const OptionKeys<SegmentOptions>& segment_keys() {
    using O = SegmentOptions;
    static const auto keys = [] {
        OptionKeys<O> k;
        k.nest(&O::voxel, voxel_keys())
            .nest(&O::field, field_keys())
            .nest(&O::skeleton, skeleton_keys())
            .nest(&O::sweep, sweep_keys())
            .nest(&O::boundary, boundary_keys())
            .nest(&O::weights, weight_keys())
            .nest(&O::cache, cache_keys())
            .nest(&O::salience, salience_keys());
        k.number(
             "hierarchy.max_level", [](auto& o) -> auto& { return o.hierarchy.max_level; }, 1, 4,
             "levels of segmentation (1: no refinement of the parts)")
            .flag(
                "hierarchy.same_voxel_size", [](auto& o) -> auto& { return o.hierarchy.same_voxel_size; },
                "re-voxelize each part at its parent's voxel size (false: voxel.resolution across the part)")
            .flag(
                "crease.enable", [](auto& o) -> auto& { return o.crease.enable; },
                "where the segmentation finds no cut (one part), cut along concave creases: faces below "
                "contour.threshold "
                "divide the surface, regions below salience.min_area and boundaries weaker than "
                "salience.max_boundary_strength are merged")
            .flag(
                "unresolved.enable", [](auto& o) -> auto& { return o.unresolved.enable; },
                "surface the voxels do not hold (thinner than a voxel: no interior, no skeleton, no cut) is a part "
                "of its own, each piece of at least salience.min_area")
            .number(
                "voxel.min_radius", [](auto& o) -> auto& { return o.grid.min_radius; }, 0.0, 100.0,
                "segment: where the faces' area-weighted median medial radius spans fewer voxels than this at "
                "voxel.resolution (a thin frame), segment on a grid that much finer, up to voxel.max_resolution "
                "(0: voxel.resolution as it is; ignored with voxel.size)")
            .number(
                "voxel.max_resolution", [](auto& o) -> auto& { return o.grid.max_resolution; }, 8, 1024,
                "segment: the finest level-0 grid voxel.min_radius and voxel.ring_refine choose")
            .machine()
            .flag(
                "voxel.ring_refine", [](auto& o) -> auto& { return o.grid.ring_refine; },
                "segment: where level 0's skeleton holds fewer rings than the voxels' tunnels (its ring target: a "
                "frame too thin for the grid to follow), segment again on a grid 1.5 times finer, while that is so, "
                "up to voxel.max_resolution (ignored with voxel.size)")
            .flag(
                "sheet.enable", [](auto& o) -> auto& { return o.sheet.enable; },
                "after the skeleton's cuts, cut flat appendages (fins, wings) off what is left: surface whose "
                "medial radius is at most sheet.thin of the largest, cut by the boundary's min cut from the "
                "surface at least sheet.thick of it, and kept when the salience tests pass")
            .number(
                "sheet.thin", [](auto& o) -> auto& { return o.sheet.thin; }, 0.01, 1.0,
                "a face whose medial radius (the largest inscribed ball touching it) is at most this fraction of "
                "the surface's largest lies on a sheet")
            .number(
                "sheet.thick", [](auto& o) -> auto& { return o.sheet.thick; }, 0.01, 1.0,
                "a face whose medial radius is at least this fraction of the surface's largest lies on the body a "
                "sheet is cut from (above sheet.thin)")
            .flag(
                "crease.every_part", [](auto& o) -> auto& { return o.crease.every_part; },
                "with crease.enable, also divide each part of a segmentation of several parts by its own concave "
                "creases "
                "(the same thresholds; regions merge only within their part)")
            .number(
                "segment.parts", [](auto& o) -> auto& { return o.part_count.parts; }, 0, 100000,
                "parts wanted (0: as the salience tests decide): too few, the tests are relaxed in three steps; "
                "too many, parts are merged as segment.merge says")
            .choice(
                "segment.merge", [](auto& o) -> auto& { return o.part_count.merge; },
                {{"hierarchy", MergeRule::Hierarchy},
                 {"concavity", MergeRule::Concavity},
                 {"smallest", MergeRule::Smallest},
                 {"salience", MergeRule::Salience}},
                "with segment.parts: hierarchy undoes the cuts the hierarchy made last first (the finest level's, "
                "crease regions inside parts before them; among those the least salient, as salience says); "
                "concavity merges the two adjacent parts whose shared boundary is the least concave; "
                "smallest merges the smallest part into the neighbour it shares most boundary with; salience the pair "
                "whose boundary's concavity times the product of the two parts' areas is least "
                "(what a wrong merge costs in the Rand index's pairs)")
            .flag(
                "output.grids", [](auto& o) -> auto& { return o.output.grids; },
                "also write the level-0 interior mask (interior.vdb) and field (field.vdb)")
            .machine()
            .flag(
                "output.zones", [](auto& o) -> auto& { return o.output.zones; },
                "also write zones.json: every cut's zone faces, half width, boundary loops and feature contours (used, "
                "kept, dropped)")
            .machine();
        return k;
    }();
    return keys;
}

const ConfigSchema& segment_schema() {
    static const ConfigSchema schema = segment_keys().schema();
    return schema;
}

SegmentOptions segment_options(const Config& config) {
    return segment_keys().read(config);
}

namespace {

// Relabels to 0..n−1 (compact_labels' order) and carries the paths along.
void relabel(SegmentResult& result, const Labels& labels, const std::vector<std::vector<int>>& paths) {
    result.labels = compact_labels(labels);
    result.parts = count_labels(result.labels);
    result.paths.assign(result.parts, {});
    for (std::size_t f = 0; f < labels.size(); ++f)
        result.paths[static_cast<std::size_t>(result.labels[f])] = paths[static_cast<std::size_t>(labels[f])];
}

// Numbers the parts by their geometry, not by where their first face stands in the file: the
// largest first, then by centroid (x, then y, then z). Each key is quantized (area to 1e-6 of the
// mesh's, centroids to 1e-6 of its bounding box's diagonal) from sums over faces in increasing
// order of their values, so that the file's order of faces and of each face's corners, which
// moves their last bits, does not move the numbers.
void number_by_geometry(const TriMesh& mesh, SegmentResult& result) {
    const std::size_t n = result.parts;
    if (n < 2) return;
    std::vector<std::vector<std::array<double, 4>>> faces(n);  // area, area-weighted centre
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (auto fh : mesh.faces()) {
        Eigen::Vector3d centre = Eigen::Vector3d::Zero();
        for (auto vh : mesh.fv_range(fh)) {
            const auto& p = mesh.point(vh);
            const Eigen::Vector3d q(p[0], p[1], p[2]);
            centre += q / 3.0;
            lo = lo.cwiseMin(q);
            hi = hi.cwiseMax(q);
        }
        const double a = face_area(mesh, fh);
        faces[static_cast<std::size_t>(result.labels[static_cast<std::size_t>(fh.idx())])].push_back(
            {a, a * centre.x(), a * centre.y(), a * centre.z()});
    }
    const double diag = std::max((hi - lo).norm(), 1e-300);
    std::vector<std::array<double, 4>> sums(n);
    double total = 0;
    for (std::size_t part = 0; part < n; ++part) {
        for (int k = 0; k < 4; ++k) {
            std::vector<double> v(faces[part].size());
            for (std::size_t i = 0; i < v.size(); ++i) v[i] = faces[part][i][static_cast<std::size_t>(k)];
            std::sort(v.begin(), v.end());
            sums[part][static_cast<std::size_t>(k)] = std::accumulate(v.begin(), v.end(), 0.0);
        }
        total += sums[part][0];
    }
    using Key = std::array<long long, 4>;
    std::vector<std::pair<Key, std::size_t>> keys(n);
    for (std::size_t part = 0; part < n; ++part) {
        const auto& s = sums[part];
        const double a = std::max(s[0], 1e-300);
        keys[part] = {Key{-std::llround(1e6 * s[0] / std::max(total, 1e-300)), std::llround(1e6 * (s[1] / a) / diag),
                          std::llround(1e6 * (s[2] / a) / diag), std::llround(1e6 * (s[3] / a) / diag)},
                      part};
    }
    std::sort(keys.begin(), keys.end());
    std::vector<int> number(n);
    for (std::size_t i = 0; i < n; ++i) number[keys[i].second] = static_cast<int>(i);
    for (int& label : result.labels) label = number[static_cast<std::size_t>(label)];
    std::vector<std::vector<int>> paths(n);
    for (std::size_t part = 0; part < n; ++part) paths[static_cast<std::size_t>(number[part])] = result.paths[part];
    result.paths = std::move(paths);
}

// `whole_mesh`: the whole mesh's boundary data (with `o`'s edge weight), for level 0, the
// creases and the merges.
SegmentResult segment_once(const TriMesh& mesh, const SegmentOptions& o, double orientation,
                           const PreparedBoundary& whole_mesh, UpstreamMemo& memo) {
    SegmentResult result;
    Labels labels;
    std::vector<std::vector<int>> paths;
    segment_recursive(mesh, o, 0, -1, WholeMesh{orientation, mesh_area(mesh)}, result, labels, paths, memo, whole_mesh);
    relabel(result, labels, paths);
    return result;
}

// The crease regions `c` of the parts of `result` (each region inside one part) become its parts,
// one level below their part in the hierarchy.
void take_crease_parts(SegmentResult& result, const CreaseResult& c) {
    std::vector<std::vector<int>> paths(c.parts);
    for (std::size_t f = 0; f < c.labels.size(); ++f) {
        auto& path = paths[static_cast<std::size_t>(c.labels[f])];
        if (!path.empty()) continue;
        path = result.paths[static_cast<std::size_t>(result.labels[f])];
        path.push_back(c.labels[f]);
    }
    relabel(result, c.labels, paths);
    result.crease_parts = c.parts;
}

// The depth at which the hierarchy separated two parts: where their paths first differ.
std::size_t separation_depth(const std::vector<int>& a, const std::vector<int>& b) {
    std::size_t d = 0;
    while (d < a.size() && d < b.size() && a[d] == b[d]) ++d;
    return d;
}

using SharedBoundaries = std::map<std::pair<int, int>, std::pair<double, double>>;  // κ·length, length
using SharedIt = SharedBoundaries::const_iterator;

// The smallest part that touches another, into the neighbour it shares most boundary with.
SharedIt smallest_merge(const SharedBoundaries& shared, std::map<int, double>& area) {
    int small = -1;
    for (const auto& [pair, acc] : shared)
        for (const int l : {pair.first, pair.second})
            if (small < 0 || area[l] < area[small] || (area[l] == area[small] && l < small)) small = l;
    auto touches = [&](SharedIt it) { return it->first.first == small || it->first.second == small; };
    auto best = shared.begin();
    for (auto it = shared.begin(); it != shared.end(); ++it)
        if (touches(it) && (!touches(best) || it->second.second > best->second.second)) best = it;
    return best;
}

// The pair of parts to merge next, by `rule` (see merge_to).
SharedIt chosen_merge(const SegmentResult& result, const SharedBoundaries& shared, std::map<int, double>& area,
                      MergeRule rule) {
    // The salience rule's cost: the cut's concavity (−strength, 0 when convex) times the product
    // of the two parts' areas. The Rand index counts pairs of surface points: merging two parts
    // that people keep apart, or keeping apart two they join, puts their area product of pairs on
    // the wrong side; weak boundaries go first and, among concave ones, the pairs where a wrong
    // merge costs least.
    auto cost = [&](SharedIt it) {
        return std::max(0.0, -it->second.first / it->second.second) * area[it->first.first] * area[it->first.second];
    };
    auto depth = [&](SharedIt it) {
        return separation_depth(result.paths[static_cast<std::size_t>(it->first.first)],
                                result.paths[static_cast<std::size_t>(it->first.second)]);
    };
    auto strength = [](SharedIt it) { return it->second.first / it->second.second; };
    if (rule == MergeRule::Smallest) return smallest_merge(shared, area);
    auto best = shared.begin();
    for (auto it = shared.begin(); it != shared.end(); ++it) {
        const bool better = rule == MergeRule::Salience ? cost(it) < cost(best)
                            : rule == MergeRule::Hierarchy
                                ? depth(it) > depth(best) || (depth(it) == depth(best) && cost(it) < cost(best))
                                : strength(it) > strength(best);
        if (better) best = it;
    }
    return best;
}

// Merges adjacent parts of `result` until `k` are left (or no two parts touch): each time, by
// `rule`, the pair the hierarchy separated last (deepest separation; among those, the least
// salient cut as below), the pair whose shared boundary is the least concave (largest
// length-weighted mean normalized κ_min), the smallest part into its longest neighbour, or the pair
// of least concavity times area product. A merged part's path is the two paths' common start.
// Returns the merges made.
std::size_t merge_to(SegmentResult& result, const BoundaryMesh& bm, std::size_t k, MergeRule rule) {
    std::size_t merges = 0;
    while (result.parts > k) {
        const auto shared = label_boundaries(bm, result.labels);
        if (shared.empty()) break;
        std::map<int, double> area;
        if (rule != MergeRule::Concavity)
            for (std::size_t f = 0; f < result.labels.size(); ++f) area[result.labels[f]] += bm.face_area[f];
        const auto best = chosen_merge(result, shared, area, rule);
        const auto [keep, gone] = best->first;
        auto paths = result.paths;
        paths[static_cast<std::size_t>(keep)].resize(
            separation_depth(paths[static_cast<std::size_t>(keep)], paths[static_cast<std::size_t>(gone)]));
        Labels labels = result.labels;
        for (auto& l : labels)
            if (l == gone) l = keep;
        relabel(result, labels, paths);
        ++merges;
    }
    return merges;
}

// The skeleton's hierarchy, then the concave creases: on a one-part answer they decide; with
// crease.every_part they also divide each part of a several-part answer.
SegmentResult segment_and_crease(const TriMesh& mesh, const SegmentOptions& o, double orientation,
                                 const PreparedBoundary& whole_mesh, UpstreamMemo& memo) {
    SegmentResult result = segment_once(mesh, o, orientation, whole_mesh, memo);
    if (!o.crease.enable) return result;
    const auto t = Clock::now();
    CreaseOptions crease{o.boundary.contour_threshold, o.salience.min_area, o.salience.max_strength};
    if (result.parts == 1) {
        const CreaseResult c = crease_parts(whole_mesh(), crease);
        result.crease_regions = c.regions;
        if (c.parts > 1) take_crease_parts(result, c);
    } else if (o.crease.every_part) {
        // Parts the skeleton left whole that concave creases still divide (a thin limb the voxels
        // lost); a crease region must protrude as a skeleton cut's part must.
        crease.min_protrusion = o.salience.min_protrusion;
        const CreaseResult c = crease_parts(whole_mesh(), crease, &result.labels);
        result.crease_regions = c.regions;
        if (c.parts > result.parts) take_crease_parts(result, c);
    }
    result.wall.emplace_back("crease", seconds_since(t));
    return result;
}

}  // namespace

namespace {

// Whether a skeleton holds fewer rings than its ring target in some voxel component.
bool rings_short(const SkeletonResult& s) {
    for (std::size_t c = 0; c < s.ring_target.size(); ++c)
        if ((c < s.component_rings.size() ? s.component_rings[c] : 0) < s.ring_target[c]) return true;
    return false;
}

// voxel.resolution 1.5 times finer, within voxel.max_resolution and the field's memory; the same
// where neither allows a finer one.
int finer_resolution(const TriMesh& mesh, const SegmentOptions& o) {
    SegmentOptions next = o;
    next.voxel.resolution = std::min(o.grid.max_resolution, (o.voxel.resolution * 3 + 1) / 2);
    if (next.voxel.resolution <= o.voxel.resolution) return o.voxel.resolution;
    try {
        check_grid_memory(mesh, next);
    } catch (const ConfigError&) {
        return o.voxel.resolution;
    }
    return next.voxel.resolution;
}

}  // namespace

SegmentResult segment_mesh(const TriMesh& mesh, const Config& config) {
    return segment_mesh(mesh, segment_options(config));
}

SegmentResult segment_mesh(const TriMesh& mesh, const SegmentOptions& options) {
    if (mesh.n_faces() == 0) throw InputError("segment: the mesh has no faces");
    segment_keys().validate(options);
    const auto t = Clock::now();
    check_grid_memory(mesh, options);  // a grid the field cannot afford is refused before any work
    const double orientation = surface_orientation(mesh);
    // The level-0 grid from the object: finer where its surface is a thin frame.
    GridChoice grid = choose_grid(mesh, orientation, options);
    // The wall time in consecutive phases (SegmentResult::wall).
    std::vector<std::pair<std::string, double>> wall;
    auto last = t;
    auto lap = [&](const char* phase) {
        const auto now = Clock::now();
        wall.emplace_back(phase, seconds_between(last, now));
        last = now;
    };
    lap("grid");
    SegmentOptions o = options;
    o.voxel.resolution = grid.resolution;
    if (grid.finer)
        spdlog::info("segment: median medial radius {:.2f} voxels at voxel.resolution {}: segmenting at {}",
                     grid.median_radius, options.voxel.resolution, grid.resolution);
    // The whole mesh's curvature and edges, for level 0, the creases and the merges: prepared once,
    // when first needed.
    std::optional<BoundaryMesh> whole;
    const PreparedBoundary whole_mesh = [&]() -> const BoundaryMesh& {
        if (!whole)
            whole = prepare_boundary_mesh(mesh, boundary_edge_weight(o.boundary), orientation, o.weights,
                                          curvature_radius(mesh, o));
        return *whole;
    };
    // The reruns below meet level 0 and the parts that come out the same again: their upstream
    // stages are computed once.
    UpstreamMemo memo;
    SegmentResult result = segment_and_crease(mesh, o, orientation, whole_mesh, memo);
    {
        // The first pass's phases, and the hierarchy's own work around them (joins, relabelling).
        const auto now = Clock::now();
        double inner = 0.0;
        for (const auto& [phase, seconds] : result.wall) {
            wall.emplace_back(phase, seconds);
            inner += seconds;
        }
        wall.emplace_back("hierarchy", std::max(0.0, seconds_between(last, now) - inner));
        last = now;
    }
    // A skeleton short of the voxels' rings did not follow a frame the grid holds a voxel or two
    // thick (the rings' cuts then separate nothing): segmented again on a finer grid while so.
    while (o.grid.ring_refine && !(o.voxel.size > 0) && rings_short(result.levels.front().skeleton)) {
        const int finer = finer_resolution(mesh, o);
        if (finer <= o.voxel.resolution) break;
        spdlog::info(
            "segment: the skeleton at voxel.resolution {} holds fewer rings than the voxels' tunnels: "
            "segmenting at {}",
            o.voxel.resolution, finer);
        o.voxel.resolution = finer;
        whole.reset();  // its curvature radius is in voxels
        result = segment_and_crease(mesh, o, orientation, whole_mesh, memo);
        grid.resolution = finer;
        grid.finer = true;
        ++grid.ring_refinements;
    }
    if (grid.ring_refinements > 0) lap("finer grid");
    const auto k = static_cast<std::size_t>(o.part_count.parts);
    if (k > 0) {
        result.parts_requested = k;
        // Too few: the salience tests relaxed step by step (weaker boundaries, smaller and
        // flatter parts) until the hierarchy gives at least k; then the least salient merged.
        static constexpr std::array<std::array<double, 3>, 3> kRelaxed = {
            {{-0.15, 0.05, 0.005}, {-0.05, 0.025, 0.0025}, {100.0, 0.0, 0.001}}};
        for (std::size_t step = 0; step < kRelaxed.size() && result.parts < k; ++step) {
            SegmentOptions relaxed = o;
            relaxed.salience.max_strength = kRelaxed[step][0];
            relaxed.salience.min_protrusion = std::min(kRelaxed[step][1], o.salience.min_protrusion);
            relaxed.salience.min_area = std::min(kRelaxed[step][2], o.salience.min_area);
            SegmentResult more = segment_once(mesh, relaxed, orientation, whole_mesh, memo);
            if (more.parts <= result.parts) continue;
            more.parts_requested = k;
            more.salience_relaxed = static_cast<int>(step) + 1;
            result = std::move(more);
        }
        if (result.parts > k) {
            result.parts_merged = merge_to(result, whole_mesh(), k, o.part_count.merge);
        }
        lap("part count");
    }
    number_by_geometry(mesh, result);
    result.grid = grid;
    result.wall = std::move(wall);
    result.seconds_total = seconds_between(t, last);
    result.peak_rss_kb = peak_rss_kb();
    return result;
}

}  // namespace skelseg
