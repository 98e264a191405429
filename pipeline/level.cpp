#include "pipeline/level.hpp"

#include "pipeline/sheet_parts.hpp"

#include "core/clock.hpp"
#include "core/mesh_info.hpp"
#include "core/point_index.hpp"
#include "pipeline/level_cache.hpp"
#include "pipeline/upstream.hpp"
#include "voxel/field.hpp"
#include "voxel/topology.hpp"
#include "voxel/volume.hpp"
#include "voxel/voxelize.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <set>

namespace skelseg {
namespace {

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

// Surface the voxels do not hold is a part of its own: a limb thinner than a voxel (an octopus'
// tentacle, a bird's leg at 96³) has no interior, no skeleton and so no cut, and stayed with the
// part it hangs from. A face is held when an interior voxel of a component holding at least
// kHeldComponent of the interior lies among the 27 around its centroid; each edge-connected
// piece of faces not held, within one label, of at least `min_area` of the mesh's area gets a
// label of its own (smaller pieces stay: a fold, a rim).
constexpr double kHeldComponent = 0.01;

// Per face of `bm`: whether an interior voxel of a component holding at least kHeldComponent of
// the interior lies among the 27 around its centroid.
std::vector<std::uint8_t> held_faces(const BoundaryMesh& bm, const InteriorVolume& volume) {
    const GridGeometry& geom = volume.mask.geom;
    const VoxelTopology& topo = volume.topology;
    std::vector<std::uint8_t> big(topo.components.size(), 0);
    for (std::size_t c = 0; c < topo.components.size(); ++c)
        big[c] =
            static_cast<double>(topo.components[c].voxels) >= kHeldComponent * static_cast<double>(volume.mask.count);
    auto held_at = [&](int i, int j, int k) {
        if (!geom.contains(i, j, k)) return false;
        const int c = topo.label[geom.index(i, j, k)];
        return c >= 0 && big[static_cast<std::size_t>(c)] != 0;
    };
    std::vector<std::uint8_t> held(bm.centroid.size(), 0);
    for (std::size_t f = 0; f < held.size(); ++f) {
        const Eigen::Vector3d p = geom.to_index(bm.centroid[f]);
        const int i = static_cast<int>(std::lround(p.x())), j = static_cast<int>(std::lround(p.y())),
                  k = static_cast<int>(std::lround(p.z()));
        for (int n = 0; n < 27 && !held[f]; ++n) held[f] = held_at(i + n % 3 - 1, j + n / 3 % 3 - 1, k + n / 9 - 1);
    }
    return held;
}

// The edge-connected piece of faces not held, within one label, that holds `f0`; marks it seen.
std::vector<int> unheld_piece(const BoundaryMesh& bm, const Labels& labels, const std::vector<std::uint8_t>& held,
                              std::size_t f0, std::vector<std::uint8_t>& seen) {
    std::vector<int> piece{static_cast<int>(f0)};
    seen[f0] = 1;
    for (std::size_t q = 0; q < piece.size(); ++q) {
        const auto f = static_cast<std::size_t>(piece[q]);
        for (int g : bm.face_across[f]) {
            if (g < 0) continue;
            const auto gi = static_cast<std::size_t>(g);
            if (held[gi] || seen[gi] || labels[gi] != labels[f]) continue;
            seen[gi] = 1;
            piece.push_back(g);
        }
    }
    return piece;
}

void split_unresolved_surface(const BoundaryMesh& bm, const InteriorVolume& volume, double min_area, Labels& labels,
                              int& next_label, std::vector<int>& created) {
    const std::vector<std::uint8_t> held = held_faces(bm, volume);
    std::vector<std::uint8_t> seen(labels.size(), 0);
    for (std::size_t f0 = 0; f0 < labels.size(); ++f0) {
        if (held[f0] || seen[f0]) continue;
        const std::vector<int> piece = unheld_piece(bm, labels, held, f0, seen);
        double area = 0.0;
        for (int f : piece) area += bm.face_area[static_cast<std::size_t>(f)];
        if (area < min_area * bm.total_area) continue;
        for (int f : piece) labels[static_cast<std::size_t>(f)] = next_label;
        created.push_back(next_label++);
    }
}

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

// Voxelize, field and skeleton of a level, or what `memo` (this segmentation's earlier levels)
// or the stage cache (cache.dir) holds of them for this mesh and these upstream parameters (not
// with output.grids, which needs the field itself). Sets the level's grid, skeleton, timings and
// kept grids; returns the interior volume, which the skeleton, the sweep and the memo share.
std::shared_ptr<const InteriorVolume> upstream_stages(const TriMesh& mesh, const SegmentOptions& o, SegmentLevel& lv,
                                                      UpstreamMemo* memo) {
    auto t = Clock::now();
    const TriangleSoup soup = soup_of(mesh);
    const long genus_cap = surface_genus(mesh).value_or(-1);
    const bool keep_grids = lv.level == 0 && o.output.grids;
    if (keep_grids) memo = nullptr;
    std::optional<StageCache> cache = keep_grids ? std::nullopt : stage_cache(o.cache);
    const std::optional<CacheKey> key =
        cache || memo ? std::optional(upstream_key(soup, o.voxel, o.field, o.skeleton, genus_cap)) : std::nullopt;
    if (const auto known = memo ? memo->find(*key) : nullptr) {
        lv.upstream_cached = true;
        lv.geom = known->volume->mask.geom;
        lv.skeleton = known->skeleton;
        lv.seconds_voxelize = seconds_since(t);
        return known->volume;
    }
    if (std::optional<UpstreamLevel> stored = cache ? read_upstream(*cache, *key) : std::nullopt) {
        lv.upstream_cached = true;
        lv.seconds_voxelize = seconds_since(t);  // reading the entry
        lv.geom = stored->vox.mask.geom;
        auto volume = std::make_shared<const InteriorVolume>(interior_volume(stored->vox.mask));
        lv.seconds_sweep += volume->seconds_distance;  // the inscribed radii serve the sweep first
        lv.skeleton = std::move(stored->skeleton);
        lv.seconds_skeleton = volume->seconds_topology;
        if (memo)
            memo->put(*key, std::make_shared<const UpstreamMemo::Entry>(UpstreamMemo::Entry{volume, lv.skeleton}));
        return volume;
    }
    const double seconds_key = seconds_since(t);
    SkeletonOptions sopt = o.skeleton;
    sopt.genus_cap = genus_cap;
    Upstream up = compute_upstream(soup, {o.voxel, o.field, sopt});
    lv.seconds_voxelize = seconds_key + up.seconds_voxelize;
    lv.seconds_field = up.seconds_field;
    lv.seconds_sweep += up.volume.seconds_distance;  // the inscribed radii serve the sweep first
    lv.seconds_skeleton = up.seconds_skeleton;
    lv.geom = up.volume.mask.geom;
    lv.skeleton = up.skeleton;
    if (keep_grids) {
        lv.mask = std::make_shared<const InteriorMask>(up.volume.mask);
        lv.field = std::make_shared<const ForceField>(std::move(up.field));
    }
    if (cache) cache->put("level", *key, encode_upstream(UpstreamLevel{std::move(up.vox), up.skeleton}));
    auto volume = std::make_shared<const InteriorVolume>(std::move(up.volume));
    if (memo) memo->put(*key, std::make_shared<const UpstreamMemo::Entry>(UpstreamMemo::Entry{volume, lv.skeleton}));
    return volume;
}

// The cuts of one level (docs/method.md §5–7): the branch of maximal priority is swept, its cutting
// points are tried as cuts (zones, boundary, salience), an accepted cut labels its part and removes
// the part's skeleton, and the branch goes; until no branch is left.
class LevelCutter {
public:
    LevelCutter(const BoundaryMesh& bm, const InteriorVolume& volume, const SegmentOptions& o, LevelRun& run)
        : bm_(bm),
          volume_(volume),
          o_(o),
          run_(run),
          lv_(run.level),
          geom_(run.level.geom),
          d_(zone_half_width(o.boundary, geom_.voxel_size, bm.mean_edge)),
          graph_(run.level.skeleton.graph),
          orig_(identity(graph_.points.size())),
          nearest_face_(graph_.points.size(), kNotLocated) {}

    // Every branch in turn; returns the next free label.
    int run() {
        const std::size_t limit = kPassesPerBranch * lv_.skeleton.analysis.branches.size() + kExtraPasses;
        for (std::size_t iter = 0; iter < limit && !graph_.points.empty(); ++iter) {
            const SkeletonAnalysis analysis = analyze();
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

    // The skeleton's branches and priorities. docs/method.md §5 recomputes centricity (avgH) after a
    // part is cut off; after a branch that cut nothing only the branch structure is redone
    // (linear in the graph), with the avgH kept: the cost of a level is O(branches · points +
    // cuts · kCentricityPoints · points) (cuts · points where the skeleton is a forest: mean_hops), where a
    // full recomputation per branch made thin-walled models spend minutes here.
    SkeletonAnalysis analyze() {
        const auto t = Clock::now();
        std::vector<double> hops;
        if (recompute_) {
            hops = mean_hops(graph_, kCentricityPoints);
            hops_orig_.assign(lv_.skeleton.graph.points.size(), 0.0);
            for (std::size_t p = 0; p < hops.size(); ++p) hops_orig_[static_cast<std::size_t>(orig_[p])] = hops[p];
            recompute_ = false;
        } else {
            hops.assign(graph_.points.size(), 0.0);
            for (std::size_t p = 0; p < hops.size(); ++p) hops[p] = hops_orig_[static_cast<std::size_t>(orig_[p])];
        }
        SkeletonAnalysis analysis = analyze_skeleton(graph_, hops);
        lv_.seconds_graph += seconds_since(t);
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
        lv_.seconds_sweep += seconds_since(t);
        const std::size_t prof_index = lv_.profiles.size();
        t = Clock::now();
        for (const CutTry& cut : cut_tries(prof, br.on_cycle)) {
            std::vector<Eigen::Vector3d> at;
            for (const auto* c : cut.points) at.push_back(c->position);
            bool leaks = false;
            CutRecord rec =
                attempt(cut.zones, at, cut.points[0]->sample, cut.points[0]->kind, prof_index, br.on_cycle, leaks);
            run_.cuts.push_back(std::move(rec));
            if (br.on_cycle && cut.zones.size() == 1 && leaks) pair_lone_ring_cut(cut, at[0], prof_index);
        }
        for (const auto& c : prof.candidates)
            if (c.through) run_.cuts.push_back(through_record(c, part_direction(prof, c), prof_index));
        lv_.seconds_boundary += seconds_since(t);
        lv_.profiles.push_back(std::move(prof));
    }

    // The zone of a cutting point. The slab covers [−d, span + d] along the sweep direction from
    // the point; with zone.footprint, the surface around the section: faces projecting within d
    // (plus zone.footprint_margin voxels) of the section's connected piece at the point.
    ZoneRequest zone_request(const CuttingPoint& c, const Eigen::Vector3d& to_part) const {
        const double vs = geom_.voxel_size;
        const Eigen::Vector3d centre = c.position + 0.5 * c.span * c.normal;
        ZoneRequest z{geom_.world(centre),     to_part.normalized(),
                      d_ + 0.5 * c.span * vs,  volume_.radius(c.position) * vs,
                      c.kind != CutKind::Ring, {}};
        if (o_.boundary.zone_footprint) {
            const double grow = d_ / vs + o_.boundary.footprint_margin;
            auto fp =
                std::make_shared<const SectionFootprint>(section_footprint(volume_.mask, c.position, c.normal, grow));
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
            tries.push_back(
                {{zone_request(*kept[0], side * kept[0]->normal), zone_request(*kept[1], -side * kept[1]->normal)},
                 {kept[0], kept[1]}});
            first = 2;
        }
        for (std::size_t k = first; k < kept.size(); ++k)
            tries.push_back({{zone_request(*kept[k], part_direction(prof, *kept[k]))}, {kept[k]}});
        return tries;
    }

    // One try: the boundary of the zones, the salience tests, and the labels if it passes.
    // `leaks`: the boundary failed because part and rest stay joined (one cut of a ring).
    // `on_cycle`: the cut's branch is on a cycle of the skeleton, where one cut alone separates
    // nothing, so the boundary is not closed across the zone's gaps (boundary.close).
    CutRecord attempt(const std::vector<ZoneRequest>& zones, const std::vector<Eigen::Vector3d>& at, std::size_t sample,
                      CutKind kind, std::size_t profile, bool on_cycle, bool& leaks) {
        BoundaryOptions bo = o_.boundary;
        bo.close_loops = bo.close_loops && !on_cycle;
        const Boundary bd = find_boundary(bm_, run_.labels, zones, bo);
        leaks = !bd.ok && bd.leaks;
        CutRecord rec = record_of(bd, zones, sample, kind, profile);
        rec.reason = bd.ok ? salience_failure(bd, bm_.total_area, rec.kind == CutKind::Ring, o_.salience) : bd.reason;
        if (rec.reason.empty()) accept(rec, bd, zones, at);
        return rec;
    }

    // A peak the sweep left out because the tube runs on through its branch node: refused
    // without a boundary.
    CutRecord through_record(const CuttingPoint& c, const Eigen::Vector3d& to_part, std::size_t profile) const {
        CutRecord rec;
        rec.level = lv_.level;
        rec.profile = profile;
        rec.sample = c.sample;
        rec.kind = c.kind;
        rec.position = geom_.world(c.position);
        rec.to_part = to_part.normalized();
        rec.reason = "the tube runs on through the branch node";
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

    // An accepted cut: its part gets a label of its own, and the part's skeleton goes. Near a
    // cutting point (within kNearCut inscribed radii) a skeleton point goes when it lies on the
    // part's side of the cut's plane: there, on the axis of a limb, faces of both sides are about
    // equally near, and which is nearest depends on the tessellation. Elsewhere a point goes when
    // its nearest face is now in the part.
    void accept(CutRecord& rec, const Boundary& bd, const std::vector<ZoneRequest>& zones,
                const std::vector<Eigen::Vector3d>& at) {
        rec.accepted = true;
        recompute_ = true;
        rec.label = next_label_++;
        rec.loops = bd.loops;
        rec.loop_open = bd.open;
        for (int f : bd.part_faces) run_.labels[static_cast<std::size_t>(f)] = rec.label;
        for (const auto& c : at) lv_.cut_world.push_back(geom_.world(c));
        for (std::size_t p = 0; p < graph_.points.size(); ++p) {
            const Eigen::Vector3d w = geom_.world(graph_.points[p]);
            int side = 0;  // +1: the part's side of a near cut's plane, −1: the other, 0: no cut near
            for (std::size_t k = 0; k < at.size() && side == 0; ++k) {
                const Eigen::Vector3d c = geom_.world(at[k]);
                if ((w - c).norm() < kNearCut * std::max(zones[k].radius, geom_.voxel_size))
                    side = (w - c).dot(zones[k].to_part) > 0 ? 1 : -1;
            }
            if (side > 0) remove_[p] = 1;
            if (side != 0) continue;
            const int f = nearest_face(p);
            if (f >= 0 && run_.labels[static_cast<std::size_t>(f)] == rec.label) remove_[p] = 1;
        }
    }

    // A cycle split into several branches (a spur joins it) gives each of them one cut, and one
    // cut of a ring separates nothing: a lone cut that leaked is paired with the lone cuts of the
    // branches swept before on a cycle, latest first (docs/method.md §6's constraint over the cycle, not
    // the branch), or waits for a later one.
    void pair_lone_ring_cut(const CutTry& cut, const Eigen::Vector3d& at, std::size_t prof_index) {
        const std::size_t sample = cut.points[0]->sample;
        for (std::size_t q = pending_.size(), tried = 0; q-- > 0 && tried < 4; ++tried) {
            bool pair_leaks = false;
            CutRecord pair = attempt({pending_[q].zone, cut.zones[0]}, {pending_[q].position, at}, sample,
                                     cut.points[0]->kind, prof_index, true, pair_leaks);
            if (!pair.accepted) {
                spdlog::debug("lone ring cuts (profile {} sample {}) and (profile {} sample {}) together: {}",
                              pending_[q].profile, pending_[q].sample, prof_index, sample, pair.reason);
                continue;
            }
            pair.paired_with = fmt::format("profile {} sample {}", pending_[q].profile, pending_[q].sample);
            run_.cuts.push_back(std::move(pair));
            pending_.erase(pending_.begin() + static_cast<std::ptrdiff_t>(q));
            return;
        }
        pending_.push_back({cut.zones[0], at, prof_index, sample});
    }

    // The face whose centroid is nearest point p of graph_, found once per point of the level's
    // skeleton (points only go, so each keeps its position).
    int nearest_face(std::size_t p) {
        int& f = nearest_face_[static_cast<std::size_t>(orig_[p])];
        if (f != kNotLocated) return f;
        if (!locator_) locator_.emplace(bm_.centroid);  // built at the first accepted cut, not per level
        f = locator_->nearest(geom_.world(graph_.points[p])).value_or(-1);
        return f;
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
    const double d_;                          // the zones' half width, world
    std::optional<PointIndex<int>> locator_;  // the faces' centroids
    SkeletonGraph graph_;                     // what is left of the skeleton
    std::vector<int> orig_;                   // per point of graph_, its index in the level's skeleton
    std::vector<std::uint8_t> remove_;        // per point of graph_: goes after this branch
    std::set<std::array<int, 3>> processed_;  // branches swept: (end, end, points) in original ids
    std::vector<double> hops_orig_;           // avgH per original point
    bool recompute_ = true;                   // a cut was accepted: avgH again
    std::vector<LoneRingCut> pending_;
    int next_label_ = 1;
    static constexpr int kNotLocated = -2;
    // run(): a bound on the passes, against a loop without end rather than a setting. Each pass
    // marks one branch (its ends and length) processed; a part's skeleton going splits the
    // branches it touched into pieces that are new branches, so a level may take more passes than
    // its skeleton had branches, a few per branch.
    static constexpr std::size_t kPassesPerBranch = 4;
    static constexpr std::size_t kExtraPasses = 16;
    // accept(): inscribed radii around a cutting point where its plane decides. At t radii along a
    // limb's axis from the cut, the rest's nearest faces (from the cut's loop on) are
    // sqrt(1 + t²) radii away against the part's 1: a tie only near t = 0, but the loop follows
    // contours and creases up to a zone's width off the plane, so twice the radius.
    static constexpr double kNearCut = 2.0;
    std::vector<int> nearest_face_;  // per original point: its nearest face (nearest_face), or kNotLocated
};

}  // namespace

void check_grid_memory(const TriMesh& mesh, const SegmentOptions& o) {
    check_upstream_memory(soup_of(mesh), {o.voxel, o.field, o.skeleton});
}

double curvature_radius(const TriMesh& mesh, const SegmentOptions& o) {
    const double voxel = o.voxel.size > 0 ? o.voxel.size : bounding_box(mesh).extent().maxCoeff() / o.voxel.resolution;
    return o.boundary.curvature_radius * voxel;
}

std::shared_ptr<const UpstreamMemo::Entry> UpstreamMemo::find(const CacheKey& key) const {
    const std::lock_guard lock(mutex_);
    const auto it = entries_.find({key.high, key.low});
    return it == entries_.end() ? nullptr : it->second;
}

void UpstreamMemo::put(const CacheKey& key, std::shared_ptr<const Entry> entry) {
    const std::lock_guard lock(mutex_);
    entries_.emplace(std::make_pair(key.high, key.low), std::move(entry));
}

LevelRun segment_level(const TriMesh& mesh, const WholeMesh& whole, const SegmentOptions& o, int level_index,
                       const PreparedBoundary& prepared, UpstreamMemo* memo) {
    LevelRun run;
    run.level.level = level_index;
    run.labels.assign(mesh.n_faces(), 0);
    std::optional<BoundaryMesh> own;
    const BoundaryMesh* bm = nullptr;
    std::shared_ptr<const InteriorVolume> volume;
    tbb::parallel_invoke(
        [&] {
            const auto t = Clock::now();
            if (prepared) {
                bm = &prepared();
            } else {
                own.emplace(prepare_boundary_mesh(mesh, boundary_edge_weight(o.boundary), whole.orientation, o.weights,
                                                  curvature_radius(mesh, o)));
                bm = &*own;
            }
            run.seconds_prepare = seconds_since(t);
        },
        [&] { volume = upstream_stages(mesh, o, run.level, memo); });
    int next_label = LevelCutter(*bm, *volume, o, run).run();
    const auto t_sheet = Clock::now();
    next_label =
        cut_sheet_parts(*bm, *volume, whole, o, level_index, run.labels, next_label, run.cuts, run.medial_radius);
    run.level.seconds_sheet = seconds_since(t_sheet);
    if (o.unresolved.enable)
        split_unresolved_surface(*bm, *volume, o.salience.min_area, run.labels, next_label, run.unresolved);
    split_volume_pieces(*bm, volume->mask.geom, volume->topology, run.labels, next_label, run.level.volume_pieces);
    return run;
}

}  // namespace skelseg
