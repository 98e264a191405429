#include "pipeline/segment.hpp"

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/mesh_info.hpp"
#include "graphcut/crease.hpp"
#include "graphcut/curvature.hpp"
#include "pipeline/level_cache.hpp"
#include "core/mesh_io.hpp"
#include "core/program_id.hpp"
#include "core/union_find.hpp"
#include "voxel/topology.hpp"
#include "voxel/field.hpp"
#include "voxel/voxelize.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <set>
#include <sstream>
#include <unordered_map>

namespace skelseg {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

long peak_rss_kb() {
    std::ifstream in("/proc/self/status");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
    return 0;
}

// Nearest face centroid of a point, over a uniform bucket grid.
class FaceLocator {
public:
    FaceLocator(const std::vector<Eigen::Vector3d>& centroids, double cell) : c_(centroids), cell_(cell) {
        for (std::size_t f = 0; f < c_.size(); ++f) buckets_[key(cell_of(c_[f]))].push_back(static_cast<int>(f));
    }
    int nearest(const Eigen::Vector3d& p) const {
        const auto c = cell_of(p);
        int best = -1;
        double bd = 0.0;
        for (int r = 0; r < 4096; ++r) {
            for (int dz = -r; dz <= r; ++dz)
                for (int dy = -r; dy <= r; ++dy)
                    for (int dx = -r; dx <= r; ++dx) {
                        if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != r) continue;
                        const auto it = buckets_.find(key({c[0] + dx, c[1] + dy, c[2] + dz}));
                        if (it == buckets_.end()) continue;
                        for (int f : it->second) {
                            const double d = (c_[static_cast<std::size_t>(f)] - p).squaredNorm();
                            if (best < 0 || d < bd || (d == bd && f < best)) {
                                best = f;
                                bd = d;
                            }
                        }
                    }
            if (best >= 0 && std::sqrt(bd) < r * cell_) break;
        }
        return best;
    }

private:
    std::array<int, 3> cell_of(const Eigen::Vector3d& p) const {
        return {static_cast<int>(std::floor(p.x() / cell_)), static_cast<int>(std::floor(p.y() / cell_)),
                static_cast<int>(std::floor(p.z() / cell_))};
    }
    static std::int64_t key(const std::array<int, 3>& c) {
        return (static_cast<std::int64_t>(c[0]) * 73856093) ^ (static_cast<std::int64_t>(c[1]) * 19349663) ^
               (static_cast<std::int64_t>(c[2]) * 83492791);
    }
    const std::vector<Eigen::Vector3d>& c_;
    double cell_;
    std::unordered_map<std::int64_t, std::vector<int>> buckets_;
};

// Pieces of the mesh that lie apart in the volume are parts of their own: no cut joins or
// separates them, so without this a mesh of two separate spheres came out as one part. Each
// connected piece of the surface goes with the interior component most of its face centroids
// fall in (or next to); pieces that overlap into one volume share it and are segmented as that
// volume. Labels are split by volume component, the first component met keeping the label.
void split_volume_pieces(const BoundaryMesh& bm, const GridGeometry& geom, const VoxelTopology& topo, Labels& labels,
                         int& next_label, std::size_t& volume_pieces) {
    volume_pieces = std::max<std::size_t>(1, topo.components.size());
    if (topo.components.size() < 2) return;
    const SurfacePieces pieces = surface_pieces(bm.face_vertices, bm.mesh->n_vertices(), bm.centroid, geom, topo);
    volume_pieces = pieces.volumes;
    if (pieces.volumes < 2) return;
    std::map<std::pair<int, int>, int> relabel;  // (label, volume) -> label
    std::map<int, int> first_volume;
    for (std::size_t f = 0; f < labels.size(); ++f) {
        const int volume = pieces.volume[static_cast<std::size_t>(pieces.piece[f])];
        if (volume < 0) continue;
        const int label = labels[f];
        const auto key = std::make_pair(label, volume);
        auto r = relabel.find(key);
        if (r == relabel.end()) {
            const bool first = first_volume.emplace(label, volume).second;
            r = relabel.emplace(key, first ? label : next_label++).first;
        }
        labels[f] = r->second;
    }
}

// One level of the segmentation on one mesh: everything except the hierarchy.
struct LevelRun {
    Labels labels;
    std::vector<CutRecord> cuts;
    SegmentLevel level;
};

// A cache entry decoded, or nothing (absent or damaged: recomputed).
std::optional<UpstreamLevel> read_upstream(StageCache& cache, const CacheKey& key) {
    const auto bytes = cache.get("level", key);
    if (!bytes) return std::nullopt;
    try {
        return decode_upstream(*bytes);
    } catch (const CacheFormatError& e) {
        spdlog::warn("stage cache: an entry of {} did not decode ({}), recomputed", cache.dir().string(), e.what());
        return std::nullopt;
    }
}

// Voxelize, field and skeleton of a level, or what the stage cache (cache.dir) holds of them for
// this mesh and these upstream parameters (not with output.grids, which needs the field itself).
// Sets the level's grid, skeleton, timings and kept grids; returns the interior volume, which the
// skeleton and the sweep share.
InteriorVolume upstream_stages(const TriMesh& mesh, const SegmentOptions& o, SegmentLevel& lv) {
    auto t = Clock::now();
    const TriangleSoup soup = soup_of(mesh);
    const long genus_cap = surface_genus(mesh).value_or(-1);
    const bool keep_grids = lv.level == 0 && o.output.grids;
    std::optional<StageCache> cache = keep_grids ? std::nullopt : stage_cache(o.cache);
    const std::optional<CacheKey> key =
        cache ? std::optional(upstream_key(soup, o.voxel, o.field, o.skeleton, genus_cap)) : std::nullopt;
    std::optional<UpstreamLevel> up = cache ? read_upstream(*cache, *key) : std::nullopt;
    lv.upstream_cached = up.has_value();
    if (!up) {
        VoxelizeOptions vopt = o.voxel;
        vopt.padding = voxel_padding(o.field.charge_layers, o.voxel.shell);
        up.emplace();
        up->vox = voxelize(soup, vopt);
    }
    lv.seconds_voxelize = since(t);  // from the cache: reading the entry
    const InteriorMask& mask = up->vox.mask;
    lv.geom = mask.geom;
    std::optional<ForceField> field;
    if (!lv.upstream_cached) {
        t = Clock::now();
        field = compute_field(mask, o.field);
        lv.seconds_field = since(t);
    }
    if (keep_grids) {
        lv.mask = std::make_shared<const InteriorMask>(mask);
        lv.field = std::make_shared<const ForceField>(*field);
    }
    InteriorVolume volume = interior_volume(mask);
    lv.seconds_sweep += volume.seconds_distance;  // the inscribed radii serve the sweep first
    if (lv.upstream_cached) {
        lv.skeleton = std::move(up->skeleton);
        lv.seconds_skeleton = volume.seconds_topology;
        return volume;
    }
    t = Clock::now();
    SkeletonOptions sopt = o.skeleton;
    sopt.genus_cap = genus_cap;
    lv.skeleton = compute_skeleton(*field, volume, sopt);
    lv.seconds_skeleton = volume.seconds_topology + since(t);
    if (cache) {
        up->skeleton = lv.skeleton;
        cache->put("level", *key, encode_upstream(*up));
    }
    return volume;
}

// The cuts of one level (ALGORITHM §5–7): the branch of maximal priority is swept, its cutting
// points are tried as cuts (zones, boundary, salience), an accepted cut labels its part and removes
// the part's skeleton, and the branch goes; until no branch is left.
class LevelCutter {
public:
    LevelCutter(const BoundaryMesh& bm, const InteriorVolume& volume, const SegmentOptions& o, LevelRun& run)
        : bm_(bm), volume_(volume), o_(o), run_(run), lv_(run.level), geom_(run.level.geom),
          d_(zone_half_width(o.boundary, geom_.voxel_size, bm.mean_edge)), locator_(bm.centroid, 4.0 * geom_.voxel_size),
          graph_(run.level.skeleton.graph), orig_(identity(graph_.points.size())) {}

    // Every branch in turn; returns the next free label.
    int run() {
        const std::size_t limit = 4 * lv_.skeleton.analysis.branches.size() + 16;
        for (std::size_t iter = 0; iter < limit && !graph_.points.empty(); ++iter) {
            const SkeletonAnalysis analysis = analyse();
            const std::optional<std::size_t> pick = pick_branch(analysis);
            if (!pick) break;
            remove_.assign(graph_.points.size(), 0);
            const SkeletonBranch& br = analysis.branches[*pick];
            if (br.points.size() >= 3) cut_branch(analysis, *pick);
            for (int p : br.points)
                if (analysis.degree[static_cast<std::size_t>(p)] < 3) remove_[static_cast<std::size_t>(p)] = 1;
            drop_removed_points();
        }
        return next_label_;
    }

private:
    // Cuts on a cycle that separated nothing alone, waiting for a partner on the same cycle.
    struct LoneRingCut {
        ZoneRequest zone;
        Eigen::Vector3d position;
        std::size_t profile, sample;
    };
    // One cut to try: its zones and the cutting points they came from.
    struct CutTry {
        std::vector<ZoneRequest> zones;
        std::vector<const CuttingPoint*> points;
    };

    // The skeleton's branches and priorities. ALGORITHM §5 recomputes centricity (avgH) after a
    // part is cut off; after a branch that cut nothing only the branch structure is redone
    // (linear in the graph), with the avgH kept: the cost of a level is O(branches · points +
    // cuts · 512 · points), where a full recomputation per branch made thin-walled models spend
    // minutes here.
    SkeletonAnalysis analyse() {
        const auto t = Clock::now();
        std::vector<double> hops;
        if (recompute_) {
            hops = mean_hops(graph_, 512);
            hops_orig_.assign(lv_.skeleton.graph.points.size(), 0.0);
            for (std::size_t p = 0; p < hops.size(); ++p) hops_orig_[static_cast<std::size_t>(orig_[p])] = hops[p];
            recompute_ = false;
        } else {
            hops.assign(graph_.points.size(), 0.0);
            for (std::size_t p = 0; p < hops.size(); ++p) hops[p] = hops_orig_[static_cast<std::size_t>(orig_[p])];
        }
        SkeletonAnalysis analysis = analyze_skeleton(graph_, hops);
        lv_.seconds_graph += since(t);
        return analysis;
    }

    // The unprocessed branch of maximal priority (ties: the first), marked processed.
    std::optional<std::size_t> pick_branch(const SkeletonAnalysis& analysis) {
        std::optional<std::size_t> pick;
        std::array<int, 3> pick_key{};
        for (std::size_t b = 0; b < analysis.branches.size(); ++b) {
            const auto& br = analysis.branches[b];
            const int a0 = orig_[static_cast<std::size_t>(br.points.front())];
            const int a1 = orig_[static_cast<std::size_t>(br.points.back())];
            const std::array<int, 3> key{std::min(a0, a1), std::max(a0, a1), static_cast<int>(br.points.size())};
            if (processed_.count(key)) continue;
            if (!pick || br.priority > analysis.branches[*pick].priority) {
                pick = b;
                pick_key = key;
            }
        }
        if (pick) processed_.insert(pick_key);
        return pick;
    }

    // Sweeps a branch and tries its cutting points as cuts.
    void cut_branch(const SkeletonAnalysis& analysis, std::size_t branch) {
        const SkeletonBranch& br = analysis.branches[branch];
        auto t = Clock::now();
        BranchProfile prof = sweep_branch(volume_, graph_, analysis, branch, o_.sweep);
        if (br.on_cycle) ring_constraint(prof, br.ring);
        for (int& gp : prof.graph_point) gp = orig_[static_cast<std::size_t>(gp)];
        lv_.seconds_sweep += since(t);
        const std::size_t prof_index = lv_.profiles.size();
        t = Clock::now();
        for (const CutTry& cut : cut_tries(prof, br.on_cycle)) {
            std::vector<Eigen::Vector3d> at;
            for (const auto* c : cut.points) at.push_back(c->position);
            bool leaks = false;
            CutRecord rec = attempt(cut.zones, at, cut.points[0]->sample, cut.points[0]->kind, prof_index, leaks);
            run_.cuts.push_back(std::move(rec));
            if (br.on_cycle && cut.zones.size() == 1 && leaks) pair_lone_ring_cut(cut, at[0], prof_index);
        }
        lv_.seconds_boundary += since(t);
        lv_.profiles.push_back(std::move(prof));
    }

    // The zone of a cutting point. The slab covers [−d, span + d] along the sweep direction from
    // the point; with zone.footprint, the surface around the section: faces projecting within d
    // (plus zone.footprint_margin voxels) of the section's connected piece at the point.
    ZoneRequest zone_request(const CuttingPoint& c, const Eigen::Vector3d& to_part) const {
        const double vs = geom_.voxel_size;
        const Eigen::Vector3d centre = c.position + 0.5 * c.span * c.normal;
        ZoneRequest z{geom_.world(centre), to_part.normalized(), d_ + 0.5 * c.span * vs, volume_.radius(c.position) * vs,
                      c.kind != CutKind::Ring, {}};
        if (o_.boundary.zone_footprint) {
            const double grow = d_ / vs + o_.boundary.footprint_margin;
            auto fp = std::make_shared<const SectionFootprint>(section_footprint(volume_.mask, c.position, c.normal, grow));
            z.around_section = [fp, grow, geom = geom_](const Eigen::Vector3d& w) {
                return fp->distance_to(geom.to_index(w)) <= grow;
            };
        }
        return z;
    }

    // The cuts to try: the first two kept cutting points of a branch on a cycle together (one cut
    // alone does not separate anything), then the rest one by one.
    std::vector<CutTry> cut_tries(const BranchProfile& prof, bool on_cycle) const {
        std::vector<const CuttingPoint*> kept;
        for (const auto& c : prof.candidates)
            if (c.kept) kept.push_back(&c);
        std::vector<CutTry> tries;
        std::size_t first = 0;
        if (on_cycle && kept.size() >= 2) {
            // The part is the thinner side of the two cuts: the samples between them, or the rest
            // of the branch (a handle's loop that runs back over the cup's wall has the wall
            // between its cuts; taken as the part, the wall spreads past every zone).
            double between = 0, outside = 0;
            std::size_t nb = 0, no = 0;
            for (std::size_t q = 0; q < prof.area.size(); ++q) {
                const bool in = q > kept[0]->sample && q < kept[1]->sample;
                (in ? between : outside) += prof.area[q];
                ++(in ? nb : no);
            }
            const bool between_thicker =
                nb && no && between / static_cast<double>(nb) > outside / static_cast<double>(no);
            const double side = between_thicker ? -1.0 : 1.0;
            tries.push_back({{zone_request(*kept[0], side * kept[0]->normal), zone_request(*kept[1], -side * kept[1]->normal)},
                             {kept[0], kept[1]}});
            first = 2;
        }
        for (std::size_t k = first; k < kept.size(); ++k)
            tries.push_back({{zone_request(*kept[k], part_direction(prof, *kept[k]))}, {kept[k]}});
        return tries;
    }

    // One try: the boundary of the zones, the salience tests, and the labels if it passes.
    // `leaks`: the boundary failed because part and rest stay joined (one cut of a ring).
    CutRecord attempt(const std::vector<ZoneRequest>& zones, const std::vector<Eigen::Vector3d>& at, std::size_t sample,
                      CutKind kind, std::size_t profile, bool& leaks) {
        const Boundary bd = find_boundary(bm_, run_.labels, zones, o_.boundary);
        leaks = !bd.ok && bd.leaks;
        CutRecord rec = record_of(bd, zones, sample, kind, profile);
        rec.reason = bd.ok ? salience_failure(bd, bm_.total_area, rec.kind == CutKind::Ring, o_.salience) : bd.reason;
        if (rec.reason.empty()) accept(rec, bd, at);
        return rec;
    }

    CutRecord record_of(const Boundary& bd, const std::vector<ZoneRequest>& zones, std::size_t sample, CutKind kind,
                        std::size_t profile) const {
        CutRecord rec;
        rec.level = lv_.level;
        rec.profile = profile;
        rec.sample = sample;
        rec.kind = kind;
        rec.position = zones[0].center;
        rec.to_part = zones[0].to_part;
        rec.part_area = bd.part_area;
        rec.cut_length = bd.cut_length;
        rec.strength = bd.strength;
        rec.protrusion = protrusion(bd);
        rec.zone_outline = zone_outline(bm_, bd.zones);
        rec.zone_half_width = zones[0].half_width;
        for (const auto& z : bd.zones) {
            rec.zone_faces.insert(rec.zone_faces.end(), z.faces.begin(), z.faces.end());
            for (std::size_t c = 0; c < z.contours.size(); ++c) {
                rec.contours.push_back(z.contours[c]);
                rec.contour_state.push_back(static_cast<int>(c) == z.used_contour ? 2 : z.contour_kept[c]);
            }
        }
        std::sort(rec.zone_faces.begin(), rec.zone_faces.end());
        rec.zone_faces.erase(std::unique(rec.zone_faces.begin(), rec.zone_faces.end()), rec.zone_faces.end());
        return rec;
    }

    // An accepted cut: its part gets a label of its own, and the part's skeleton goes (points
    // whose nearest face is now in the part).
    void accept(CutRecord& rec, const Boundary& bd, const std::vector<Eigen::Vector3d>& at) {
        rec.accepted = true;
        recompute_ = true;
        rec.label = next_label_++;
        rec.loops = bd.loops;
        for (int f : bd.part_faces) run_.labels[static_cast<std::size_t>(f)] = rec.label;
        for (const auto& c : at) lv_.cut_world.push_back(geom_.world(c));
        for (std::size_t p = 0; p < graph_.points.size(); ++p) {
            const int f = locator_.nearest(geom_.world(graph_.points[p]));
            if (f >= 0 && run_.labels[static_cast<std::size_t>(f)] == rec.label) remove_[p] = 1;
        }
    }

    // A cycle split into several branches (a spur joins it) gives each of them one cut, and one
    // cut of a ring separates nothing: a lone cut that leaked is paired with the lone cuts of the
    // branches swept before on a cycle, latest first (ALGORITHM §6's constraint over the cycle, not
    // the branch), or waits for a later one.
    void pair_lone_ring_cut(const CutTry& cut, const Eigen::Vector3d& at, std::size_t prof_index) {
        const std::size_t sample = cut.points[0]->sample;
        for (std::size_t q = pending_.size(), tried = 0; q-- > 0 && tried < 4; ++tried) {
            bool pair_leaks = false;
            CutRecord pair = attempt({pending_[q].zone, cut.zones[0]}, {pending_[q].position, at}, sample, cut.points[0]->kind,
                                     prof_index, pair_leaks);
            if (!pair.accepted) {
                spdlog::debug("lone ring cuts (profile {} sample {}) and (profile {} sample {}) together: {}", pending_[q].profile,
                              pending_[q].sample, prof_index, sample, pair.reason);
                continue;
            }
            pair.paired_with = fmt::format("profile {} sample {}", pending_[q].profile, pending_[q].sample);
            run_.cuts.push_back(std::move(pair));
            pending_.erase(pending_.begin() + static_cast<std::ptrdiff_t>(q));
            return;
        }
        pending_.push_back({cut.zones[0], at, prof_index, sample});
    }

    static std::vector<int> identity(std::size_t n) {
        std::vector<int> ids(n);
        std::iota(ids.begin(), ids.end(), 0);
        return ids;
    }

    // Drops the points marked for removal, keeping the original ids of the rest.
    void drop_removed_points() {
        std::vector<int> kept_orig;
        for (std::size_t p = 0; p < graph_.points.size(); ++p)
            if (!remove_[p]) kept_orig.push_back(orig_[p]);
        graph_ = remove_points(graph_, remove_);
        orig_ = std::move(kept_orig);
    }

    const BoundaryMesh& bm_;
    const InteriorVolume& volume_;
    const SegmentOptions& o_;
    LevelRun& run_;
    SegmentLevel& lv_;
    const GridGeometry& geom_;
    const double d_;  // the zones' half width, world
    const FaceLocator locator_;
    SkeletonGraph graph_;                     // what is left of the skeleton
    std::vector<int> orig_;                   // per point of graph_, its index in the level's skeleton
    std::vector<std::uint8_t> remove_;        // per point of graph_: goes after this branch
    std::set<std::array<int, 3>> processed_;  // branches swept: (end, end, points) in original ids
    std::vector<double> hops_orig_;           // avgH per original point
    bool recompute_ = true;                   // a cut was accepted: avgH again
    std::vector<LoneRingCut> pending_;
    int next_label_ = 1;
};

LevelRun segment_level(const TriMesh& mesh, const BoundaryMesh& bm, const SegmentOptions& o, int level_index) {
    LevelRun run;
    run.level.level = level_index;
    run.labels.assign(mesh.n_faces(), 0);
    const InteriorVolume volume = upstream_stages(mesh, o, run.level);
    int next_label = LevelCutter(bm, volume, o, run).run();
    split_volume_pieces(bm, volume.mask.geom, volume.topology, run.labels, next_label, run.level.volume_pieces);
    return run;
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

// `orientation`: the whole mesh's (surface_orientation), kept by its parts: an open part's own
// faces say little about which way they face.
// `paths`: per label of `labels`, its hierarchy path from this level down (SegmentResult::paths).
void segment_recursive(const TriMesh& mesh, const SegmentOptions& o, int level, int parent, double orientation,
                       SegmentResult& result, Labels& labels, std::vector<std::vector<int>>& paths) {
    const auto t = Clock::now();
    const BoundaryMesh bm = prepare_boundary_mesh(mesh, o.boundary.weight, orientation, o.weights);
    result.seconds_prepare += since(t);
    LevelRun run = segment_level(mesh, bm, o, level);
    run.level.parent_label = parent;
    labels = run.labels;
    for (auto& c : run.cuts) result.cuts.push_back(std::move(c));
    result.levels.push_back(std::move(run.level));
    const int parts = *std::max_element(labels.begin(), labels.end()) + 1;
    paths.assign(static_cast<std::size_t>(parts), {});
    for (int label = 0; label < parts; ++label) paths[static_cast<std::size_t>(label)] = {label};
    if (level + 1 >= o.hierarchy.max_level) return;
    if (parts < 2) return;  // no cutting point: nothing to refine
    int next = parts;
    for (int label = 0; label < parts; ++label) {
        const SubMesh sub = extract(mesh, labels, label);
        if (sub.mesh.n_faces() < 64) continue;
        Labels sub_labels;
        std::vector<std::vector<int>> sub_paths;
        const std::size_t levels_before = result.levels.size(), cuts_before = result.cuts.size();
        try {
            // The part is re-voxelized at the level above's voxel size (not at the full
            // resolution across the part): the same detail, a fraction of the voxels.
            SegmentOptions sub_options = o;
            if (o.hierarchy.same_voxel_size) {
                const double scale = bounding_box(sub.mesh).extent().maxCoeff() / bounding_box(mesh).extent().maxCoeff();
                const auto res = static_cast<int>(std::lround(static_cast<double>(o.voxel.resolution) * scale));
                sub_options.voxel.resolution = std::max(32, std::min(res, o.voxel.resolution));
            }
            segment_recursive(sub.mesh, sub_options, level + 1, label, orientation, result, sub_labels, sub_paths);
        } catch (const std::exception& e) {
            // Any failure of a sub-part (bad input or not) leaves that part unsplit and is
            // recorded; what the failed attempt had recorded goes.
            spdlog::warn("level {} part {}: not refined: {}", level + 1, label, e.what());
            result.levels.resize(levels_before);
            result.cuts.resize(cuts_before);
            result.part_failures.push_back({level + 1, label, e.what()});
            continue;
        }
        cuts_to_parent(result.cuts, cuts_before, sub);
        for (std::size_t f = 0; f < sub_labels.size(); ++f)
            if (sub_labels[f] > 0) labels[static_cast<std::size_t>(sub.face_of[f])] = next + sub_labels[f] - 1;
        // The sub-part's label 0 keeps this part's label; its others are numbered on from `next`.
        paths.resize(static_cast<std::size_t>(next + static_cast<int>(sub_paths.size()) - 1));
        for (std::size_t s = 0; s < sub_paths.size(); ++s) {
            auto& path = paths[s == 0 ? static_cast<std::size_t>(label) : static_cast<std::size_t>(next) + s - 1];
            path = {label};
            path.insert(path.end(), sub_paths[s].begin(), sub_paths[s].end());
        }
        next += *std::max_element(sub_labels.begin(), sub_labels.end());
    }
}

void write_obj_lines(const std::filesystem::path& path, const std::vector<std::vector<Eigen::Vector3d>>& lines, bool closed,
                     const std::string& header) {
    std::ostringstream o;
    o << "# " << header << "\n";
    std::size_t base = 1;
    for (const auto& l : lines) {
        for (const auto& p : l) o << fmt::format("v {:.9g} {:.9g} {:.9g}\n", p.x(), p.y(), p.z());
        if (l.size() >= 2) {
            o << "l";
            for (std::size_t i = 0; i < l.size(); ++i) o << ' ' << base + i;
            if (closed) o << ' ' << base;
            o << "\n";
        }
        base += l.size();
    }
    write_text_atomically(path, o.str());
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
        k.number("hierarchy.max_level", [](auto& o) -> auto& { return o.hierarchy.max_level; }, 1, 4,
                 "levels of segmentation (1: no refinement of the parts)")
            .flag("hierarchy.same_voxel_size", [](auto& o) -> auto& { return o.hierarchy.same_voxel_size; },
                  "re-voxelize each part at its parent's voxel size (false: voxel.resolution across the part)")
            .flag("crease.enable", [](auto& o) -> auto& { return o.crease.enable; },
                  "where the segmentation finds no cut (one part), cut along concave creases: faces below contour.threshold "
                  "divide the surface, regions below salience.min_area and boundaries weaker than "
                  "salience.max_boundary_strength are merged")
            .flag("crease.every_part", [](auto& o) -> auto& { return o.crease.every_part; },
                  "with crease.enable, also divide each part of a segmentation of several parts by its own concave creases "
                  "(the same thresholds; regions merge only within their part)")
            .number("segment.parts", [](auto& o) -> auto& { return o.segment.parts; }, 0, 100000,
                    "parts wanted (0: as the salience tests decide): too few, the tests are relaxed in three steps; "
                    "too many, parts are merged as segment.merge says")
            .choice("segment.merge", [](auto& o) -> auto& { return o.segment.merge; },
                    {{"hierarchy", MergeRule::Hierarchy}, {"concavity", MergeRule::Concavity},
                     {"smallest", MergeRule::Smallest}, {"salience", MergeRule::Salience}},
                    "with segment.parts: hierarchy undoes the cuts the hierarchy made last first (the finest level's, "
                    "crease regions inside parts before them; among those the least salient, as salience says); "
                    "concavity merges the two adjacent parts whose shared boundary is the least concave; "
                    "smallest merges the smallest part into the neighbour it shares most boundary with; salience the pair "
                    "whose boundary's concavity times the product of the two parts' areas is least "
                    "(what a wrong merge costs in the Rand index's pairs)")
            .flag("output.grids", [](auto& o) -> auto& { return o.output.grids; },
                  "also write the level-0 interior mask (interior.vdb) and field (field.vdb)")
            .flag("output.zones", [](auto& o) -> auto& { return o.output.zones; },
                  "also write zones.json: every cut's zone faces, half width, boundary loops and feature contours (used, kept, dropped)");
        return k;
    }();
    return keys;
}

const ParamSchema& segment_schema() {
    static const ParamSchema schema = segment_keys().schema();
    return schema;
}

SegmentOptions segment_options(const Config& config) { return segment_keys().read(config); }

namespace {

// Relabels to 0..n−1 (compact_labels' order) and carries the paths along.
void relabel(SegmentResult& result, const Labels& labels, const std::vector<std::vector<int>>& paths) {
    result.labels = compact_labels(labels);
    result.parts = count_labels(result.labels);
    result.paths.assign(result.parts, {});
    for (std::size_t f = 0; f < labels.size(); ++f)
        result.paths[static_cast<std::size_t>(result.labels[f])] = paths[static_cast<std::size_t>(labels[f])];
}

SegmentResult segment_once(const TriMesh& mesh, const SegmentOptions& o, double orientation) {
    SegmentResult result;
    Labels labels;
    std::vector<std::vector<int>> paths;
    segment_recursive(mesh, o, 0, -1, orientation, result, labels, paths);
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

// Merges adjacent parts of `result` until `k` are left (or no two parts touch): each time, by
// `rule`, the pair the hierarchy separated last (deepest separation; among those, the least
// salient cut as below), the pair whose shared boundary is the least concave (largest
// length-weighted mean normalised κ_min), the smallest part into its longest neighbour, or the pair
// of least concavity times area product. A merged part's path is the two paths' common start.
// Returns the merges made.
std::size_t merge_to(SegmentResult& result, const BoundaryMesh& bm, std::size_t k, MergeRule rule) {
    std::size_t merges = 0;
    while (result.parts > k) {
        const auto shared = label_boundaries(bm, result.labels);
        if (shared.empty()) break;
        auto best = shared.begin();
        std::map<int, double> area;
        if (rule != MergeRule::Concavity)
            for (std::size_t f = 0; f < result.labels.size(); ++f) area[result.labels[f]] += bm.face_area[f];
        // The salience rule's cost: the cut's concavity (−strength, 0 when convex) times the product
        // of the two parts' areas. The Rand index counts pairs of surface points: merging two
        // parts that people keep apart, or keeping apart two they join, puts their area product
        // of pairs on the wrong side; weak boundaries go first and, among concave ones, the pairs
        // where a wrong merge costs least.
        auto cost = [&](const auto& it) {
            return std::max(0.0, -it->second.first / it->second.second) * area[it->first.first] * area[it->first.second];
        };
        auto depth = [&](const auto& it) {
            return separation_depth(result.paths[static_cast<std::size_t>(it->first.first)],
                                    result.paths[static_cast<std::size_t>(it->first.second)]);
        };
        if (rule == MergeRule::Smallest) {
            // The smallest part that touches another, into the neighbour it shares most boundary with.
            int small = -1;
            for (const auto& [pair, acc] : shared)
                for (const int l : {pair.first, pair.second})
                    if (small < 0 || area[l] < area[small] || (area[l] == area[small] && l < small)) small = l;
            for (auto it = shared.begin(); it != shared.end(); ++it)
                if ((it->first.first == small || it->first.second == small) &&
                    ((best->first.first != small && best->first.second != small) || it->second.second > best->second.second))
                    best = it;
        } else if (rule == MergeRule::Salience) {
            for (auto it = shared.begin(); it != shared.end(); ++it)
                if (cost(it) < cost(best)) best = it;
        } else if (rule == MergeRule::Hierarchy) {
            for (auto it = shared.begin(); it != shared.end(); ++it)
                if (depth(it) > depth(best) || (depth(it) == depth(best) && cost(it) < cost(best))) best = it;
        } else {
            for (auto it = shared.begin(); it != shared.end(); ++it)
                if (it->second.first / it->second.second > best->second.first / best->second.second) best = it;
        }
        const auto [keep, gone] = best->first;
        auto paths = result.paths;
        paths[static_cast<std::size_t>(keep)].resize(depth(best));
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
                                 const std::function<const BoundaryMesh&()>& whole_mesh) {
    SegmentResult result = segment_once(mesh, o, orientation);
    if (!o.crease.enable) return result;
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
    return result;
}

}  // namespace

SegmentResult segment_mesh(const TriMesh& mesh, const Config& config) { return segment_mesh(mesh, segment_options(config)); }

SegmentResult segment_mesh(const TriMesh& mesh, const SegmentOptions& o) {
    if (mesh.n_faces() == 0) throw InputError("segment: the mesh has no faces");
    segment_keys().validate(o);
    const auto t = Clock::now();
    const double orientation = surface_orientation(mesh);
    // The whole mesh's curvature and edges, for the creases and the merges: prepared once, when needed.
    std::optional<BoundaryMesh> whole;
    const std::function<const BoundaryMesh&()> whole_mesh = [&]() -> const BoundaryMesh& {
        if (!whole) whole = prepare_boundary_mesh(mesh, EdgeWeight::RM, orientation);
        return *whole;
    };
    SegmentResult result = segment_and_crease(mesh, o, orientation, whole_mesh);
    const auto k = static_cast<std::size_t>(o.segment.parts);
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
            SegmentResult more = segment_once(mesh, relaxed, orientation);
            if (more.parts <= result.parts) continue;
            more.parts_requested = k;
            more.salience_relaxed = static_cast<int>(step) + 1;
            result = std::move(more);
        }
        if (result.parts > k) {
            result.parts_merged = merge_to(result, whole_mesh(), k, o.segment.merge);
        }
    }
    result.seconds_total = since(t);
    result.peak_rss_kb = peak_rss_kb();
    return result;
}

nlohmann::json segmentation_report(const TriMesh& mesh, const SegmentResult& r, const Config& config) {
    using nlohmann::json;
    json parts = json::array();
    {
        std::vector<double> area(r.parts, 0.0);
        std::vector<std::size_t> faces(r.parts, 0);
        for (const auto f : mesh.faces()) {
            auto it = mesh.cfv_iter(f);
            const auto a = mesh.point(*it), b = mesh.point(*++it), c = mesh.point(*++it);
            const auto l = static_cast<std::size_t>(r.labels[static_cast<std::size_t>(f.idx())]);
            area[l] += 0.5 * OpenMesh::cross(b - a, c - a).norm();
            ++faces[l];
        }
        for (std::size_t l = 0; l < r.parts; ++l) {
            parts.push_back({{"label", l}, {"faces", faces[l]}, {"area", area[l]}});
            if (l < r.paths.size()) parts.back()["path"] = r.paths[l];
        }
    }
    json cuts = json::array();
    std::size_t accepted = 0;
    for (const auto& c : r.cuts) {
        accepted += c.accepted;
        json j = {{"level", c.level}, {"profile", c.profile}, {"sample", c.sample}, {"kind", to_string(c.kind)},
                  {"position", {c.position.x(), c.position.y(), c.position.z()}}, {"accepted", c.accepted},
                  {"part_area", c.part_area}, {"cut_length", c.cut_length}, {"strength", c.strength},
                  {"protrusion", c.protrusion}};
        if (!c.accepted) j["reason"] = c.reason;
        if (!c.paired_with.empty()) j["paired_with"] = c.paired_with;
        cuts.push_back(j);
    }
    json levels = json::array();
    double sv = 0, sf = 0, ss = 0, sw = 0, sb = 0, sg = 0;
    for (const auto& l : r.levels) {
        const auto& a = l.skeleton.analysis;
        levels.push_back({{"level", l.level}, {"parent_label", l.parent_label},
                          {"grid", {l.geom.dims[0], l.geom.dims[1], l.geom.dims[2]}}, {"voxel_size", l.geom.voxel_size},
                          {"skeleton_points", l.skeleton.graph.points.size()}, {"branches", a.branches.size()},
                          {"rings", a.rings}, {"components", a.components}, {"swept_branches", l.profiles.size()},
                          {"volume_pieces", l.volume_pieces}, {"upstream_cached", l.upstream_cached},
                          {"topology", topology_json(l.skeleton)}});
        sv += l.seconds_voxelize;
        sf += l.seconds_field;
        ss += l.seconds_skeleton;
        sw += l.seconds_sweep;
        sb += l.seconds_boundary;
        sg += l.seconds_graph;
    }
    // The object's topology at the first level: the voxel genus per component, the skeleton's
    // rings beside it, and the mesh's own genus per closed component (null where undefined).
    json topology = topology_json(r.levels.front().skeleton);
    {
        json mesh_genus = json::array();
        for (const auto& c : analyze_mesh(soup_of(mesh)).components)
            mesh_genus.push_back(c.genus ? json(*c.genus) : json(nullptr));
        topology["mesh_genus"] = mesh_genus;
    }
    json out = {{"faces", mesh.n_faces()}, {"parts", r.parts}, {"part_list", parts}, {"topology", topology},
            {"cutting_points", r.cuts.size()}, {"cuts_accepted", accepted}, {"cuts", cuts}, {"levels", levels},
            {"parameters", config.to_json()}, {"program", program_id()},
            {"seconds", {{"voxelize", sv}, {"field", sf}, {"skeleton", ss}, {"sweep", sw}, {"boundary", sb}, {"graph", sg},
                         {"prepare", r.seconds_prepare}, {"total", r.seconds_total}}},
            {"peak_rss_kb", r.peak_rss_kb}};
    if (!r.part_failures.empty()) {
        json failures = json::array();
        for (const auto& f : r.part_failures)
            failures.push_back({{"level", f.level}, {"parent_label", f.parent_label}, {"error", f.error}});
        out["part_failures"] = failures;
    }
    if (r.crease_regions > 0) out["crease"] = {{"regions", r.crease_regions}, {"parts", r.crease_parts}};
    if (r.parts_requested > 0)
        out["part_count"] = {{"requested", r.parts_requested}, {"salience_relaxed", r.salience_relaxed}, {"merged", r.parts_merged}};
    return out;
}

void write_segmentation(const std::filesystem::path& dir, const TriMesh& mesh, const SegmentResult& r, const Config& config,
                        const nlohmann::json& extra) {
    std::filesystem::create_directories(dir);
    write_seg(dir / "labels.seg", r.labels);
    write_coloured_ply(dir / "segmented.ply", mesh, label_colours(r.labels));
    const SegmentLevel& top = r.levels.front();
    write_skeleton(dir / "skeleton", top.skeleton, top.geom, {{"level", 0}});
    if (top.mask) write_mask_vdb(dir / "interior.vdb", *top.mask);
    if (top.field) write_field_vdb(dir / "field.vdb", *top.field);

    auto vpos = [&](int v) {
        const auto& p = mesh.point(mesh.vertex_handle(static_cast<unsigned>(v)));
        return Eigen::Vector3d(p[0], p[1], p[2]);
    };
    std::ostringstream cp;
    cp << "level,profile,sample,kind,x,y,z,nx,ny,nz,accepted,label,part_area,cut_length,protrusion,strength,reason\n";
    std::vector<std::vector<Eigen::Vector3d>> loops, zones;
    for (const auto& c : r.cuts) {
        cp << fmt::format("{},{},{},{},{:.9g},{:.9g},{:.9g},{:.6f},{:.6f},{:.6f},{},{},{:.9g},{:.9g},{:.6g},{:.6g},\"{}\"\n", c.level,
                          c.profile, c.sample, to_string(c.kind), c.position.x(), c.position.y(), c.position.z(), c.to_part.x(),
                          c.to_part.y(), c.to_part.z(), c.accepted ? 1 : 0, c.label, c.part_area, c.cut_length, c.protrusion,
                          c.strength, c.reason);
        for (const auto& l : c.loops) {
            loops.emplace_back();
            for (int v : l) loops.back().push_back(vpos(v));
        }
        for (const auto& e : c.zone_outline) zones.push_back({vpos(e[0]), vpos(e[1])});
    }
    write_text_atomically(dir / "cutting_points.csv", cp.str());
    write_obj_lines(dir / "boundaries.obj", loops, true, "skelseg segment: accepted cut boundaries of every level (closed loops)");
    write_obj_lines(dir / "zones.obj", zones, false, "skelseg segment: restricting zone outlines of every tried cut, every level");
    if (segment_options(config).output.zones) {
        static const char* const state_name[] = {"dropped", "kept", "used"};
        nlohmann::json cuts = nlohmann::json::array();
        for (std::size_t i = 0; i < r.cuts.size(); ++i) {
            const CutRecord& c = r.cuts[i];
            nlohmann::json contours = nlohmann::json::array();
            for (std::size_t k = 0; k < c.contours.size(); ++k)
                contours.push_back({{"state", state_name[c.contour_state[k]]}, {"vertices", c.contours[k]}});
            cuts.push_back({{"row", i}, {"level", c.level}, {"accepted", c.accepted}, {"half_width", c.zone_half_width}, {"zone_faces", c.zone_faces}, {"loops", c.loops},
                            {"contours", std::move(contours)}});
        }
        nlohmann::json z = {{"about", "every cut: row of cutting_points.csv, zone faces (segmented.ply's order), half width d "
                                      "(world), the boundary's vertex loops (accepted cuts), feature contours (vertex sets) used by the boundary, kept by the angle test or dropped"},
                            {"cuts", std::move(cuts)}};
        write_text_atomically(dir / "zones.json", z.dump() + "\n");
    }

    std::ostringstream pr;
    pr << "level,profile,branch,sample,graph_point,x,y,z,nx,ny,nz,area,ahead,g,stride,swept,candidate,kept\n";
    for (const auto& l : r.levels)
        for (std::size_t p = 0; p < l.profiles.size(); ++p) {
            const auto& prof = l.profiles[p];
            std::map<std::size_t, const CuttingPoint*> cand;
            for (const auto& c : prof.candidates) cand[c.sample] = &c;
            for (std::size_t s = 0; s < prof.samples.size(); ++s) {
                const Eigen::Vector3d w = l.geom.world(prof.samples[s]);
                const auto it = cand.find(s);
                const Eigen::Vector3d& t = prof.tangents[s];
                pr << fmt::format("{},{},{},{},{},{:.9g},{:.9g},{:.9g},{:.6f},{:.6f},{:.6f},{:.6g},{:.6g},{:.6g},{},{},{},{}\n", l.level, p,
                                  prof.branch, s, prof.graph_point[s], w.x(), w.y(), w.z(), t.x(), t.y(), t.z(), prof.area[s],
                                  prof.ahead[s], prof.g[s], prof.stride[s], int(prof.swept[s]),
                                  it == cand.end() ? "" : to_string(it->second->kind),
                                  it == cand.end() ? "" : (it->second->kept ? "1" : "0"));
            }
        }
    write_text_atomically(dir / "profiles.csv", pr.str());
    nlohmann::json report = segmentation_report(mesh, r, config);
    report.update(extra);
    write_text_atomically(dir / "report.json", report.dump(2) + "\n");
}

}  // namespace skelseg
