#include "sweep/sweep.hpp"

#include "core/errors.hpp"
#include "voxel/distance.hpp"

#include <tbb/parallel_for.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <optional>
#include <tuple>
#include <utility>

namespace skelseg {
namespace {

struct Resampled {
    std::vector<Eigen::Vector3d> points;
    std::vector<int> graph_point;
};

// Even arc-length samples of the polyline through `ids`, the last point always included.
Resampled resample(const SkeletonGraph& graph, const std::vector<int>& ids, double spacing) {
    Resampled r;
    auto pos = [&](std::size_t i) { return graph.points[static_cast<std::size_t>(ids[i])]; };
    r.points.push_back(pos(0));
    r.graph_point.push_back(ids[0]);
    double carry = 0.0;  // arc length since the last sample
    for (std::size_t i = 0; i + 1 < ids.size(); ++i) {
        const Eigen::Vector3d a = pos(i), b = pos(i + 1);
        const double len = (b - a).norm();
        double t = spacing - carry;
        while (t <= len) {
            r.points.push_back(a + (b - a) * (t / len));
            r.graph_point.push_back(t < 0.5 * len ? ids[i] : ids[i + 1]);
            t += spacing;
        }
        carry = len - (t - spacing);
    }
    if (carry > 0.25 * spacing || r.points.size() == 1) {
        r.points.push_back(pos(ids.size() - 1));
        r.graph_point.push_back(ids.back());
    }
    return r;
}

std::vector<Eigen::Vector3d> tangents_of(const std::vector<Eigen::Vector3d>& s, int window, bool ring) {
    const auto n = static_cast<long>(s.size());
    std::vector<Eigen::Vector3d> t(s.size(), Eigen::Vector3d::UnitX());
    for (long i = 0; i < n; ++i) {
        long lo = i - window, hi = i + window;
        if (ring) {
            lo = ((lo % (n - 1)) + (n - 1)) % (n - 1);  // the last sample repeats the first
            hi = hi % (n - 1);
        } else {
            lo = std::max(0L, lo);
            hi = std::min(n - 1, hi);
        }
        Eigen::Vector3d d = s[static_cast<std::size_t>(hi)] - s[static_cast<std::size_t>(lo)];
        if (d.norm() < 1e-9 && n > 1)
            d = s[static_cast<std::size_t>(std::min(i + 1, n - 1))] - s[static_cast<std::size_t>(std::max(i - 1, 0L))];
        if (d.norm() > 1e-12)
            t[static_cast<std::size_t>(i)] = d.normalized();
        else if (i > 0)
            t[static_cast<std::size_t>(i)] = t[static_cast<std::size_t>(i - 1)];
    }
    return t;
}

}  // namespace

const OptionKeys<SweepOptions>& sweep_keys() {
    using O = SweepOptions;
    static const auto keys =
        OptionKeys<O>()
            .number("sweep.trough", &O::trough, -10.0, 0.0,
                    "G(p) trough a negative pulse must reach below to mark a cutting point")
            .number("sweep.peak", &O::peak, 0.0, 100.0,
                    "G(p) peak a positive pulse must exceed to mark a cutting point")
            .number("sweep.spacing", &O::spacing, 0.1, 10.0, "distance between swept samples along a branch, voxels")
            .number("sweep.tangent_window", &O::tangent_window, 1, 50,
                    "samples on either side used for the sweep plane's normal")
            .number("sweep.end_sphere_scale", &O::end_sphere_scale, 0.0, 2.0,
                    "exclusion sphere at P_end: this times the distance from P_end to the surface")
            .flag("sweep.exclusion", &O::exclusion, "collapse candidates in the same space (the L-shape rule)")
            .number("sweep.g_step_radius", &O::g_step_radius, 0.0, 10.0,
                    "G(p) compares the section at p with the one this many local radii further (0: the next sample)")
            .number("sweep.cap_scale", &O::cap_scale, 0.0, 10.0,
                    "a terminal start's cap: samples closer to it than this times the largest inscribed radius so far "
                    "are not swept")
            .flag("sweep.swept_plane", &O::swept_plane,
                  "G(p) compares p's section with the plane swept on with p's normal (false: the plane normal to the "
                  "tangent there)")
            .choice("sweep.peak_at", &O::peak_at,
                    {{"span", PeakAt::Span}, {"growth", PeakAt::Growth}, {"peak", PeakAt::Peak}},
                    "a peak's cut: at G's maximum with a restricting zone reaching on to where the swept plane's "
                    "section grows most (span), at that growth, or at the maximum alone")
            .number("sweep.same_space_strides", &O::same_space_strides, 0.0, 10.0,
                    "two candidates are in the same space within the larger inscribed radius times (1 + this * "
                    "g_step_radius)")
            .number("sweep.sheet_aspect", &O::sheet_aspect, 0.0, 1000.0,
                    "samples whose section is at least this many times as long as thick and longer than the branch lie "
                    "on a sheet (a cup's wall) and are not swept (0: sweep every sample)")
            .number(
                "sweep.through_angle", &O::through_angle, 0.0, 90.0,
                "a peak at a branch node no thicker than the part is no cut where the interior runs on, within this "
                "angle (degrees), as thick as the part and the grown section is no wider across (a fuselage "
                "through its wings; 0: keep every peak)")
            .number("sweep.through_ratio", &O::through_ratio, 1.0, 10.0,
                    "sweep.through_angle: radii within this factor of the part's median radius are as thick")
            .number("sweep.core_depth", &O::core_depth, 0.0, 1.0,
                    "G(p) from the sections' cores: the cells at least this times the sample's inscribed radius deep, "
                    "so a thin sheet met edge-on does not change G (0: whole sections)")
            .number("sweep.end_tolerance", &O::end_tolerance, 0.0, 1.0,
                    "a branch with two terminal (or two branch-node) ends: sections within this fraction are equally "
                    "thick");
    return keys;
}

ConfigSchema sweep_schema() {
    return sweep_keys().schema();
}
SweepOptions sweep_options(const Config& c) {
    return sweep_keys().read(c);
}
void SweepOptions::validate() const {
    sweep_keys().validate(*this);
}

const char* to_string(CutKind kind) {
    switch (kind) {
        case CutKind::Trough:
            return "trough";
        case CutKind::Peak:
            return "peak";
        case CutKind::Ring:
            return "ring";
        case CutKind::Sheet:
            return "sheet";
    }
    return "?";
}

namespace {

// AreaCS per sample, and G(p): the section at p compared with the plane swept on, keeping p's
// normal, to the skeleton point a local radius further (see README): a sweeping plane meets the
// next part while the skeleton is still turning into it, as at the L's corner.
void sections_and_g(const InteriorVolume& volume, BranchProfile& prof, const SweepOptions& o) {
    const InteriorMask& mask = volume.mask;
    const std::size_t n = prof.samples.size();
    prof.area.assign(n, 0.0);
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
        prof.area[i] = cross_section_area(mask, prof.samples[i], prof.tangents[i]);
    });
    prof.g.assign(n, 0.0);
    prof.ahead.assign(n, 0.0);
    prof.stride.assign(n, 1);
    for (std::size_t i = 0; i + 1 < n; ++i) {
        // Half a wall's thickness is often a half-integer: rounded half down, whatever its last bits.
        const double k =
            std::ceil(o.g_step_radius * volume.radius(prof.samples[i]) / o.spacing - 0.5 - kDistanceTolerance);
        prof.stride[i] =
            static_cast<int>(std::clamp<std::size_t>(static_cast<std::size_t>(std::max(1.0, k)), 1, n - 1 - i));
    }
    tbb::parallel_for(std::size_t{0}, n - 1, [&](std::size_t i) {
        const std::size_t j = i + static_cast<std::size_t>(prof.stride[i]);
        const Eigen::Vector3d& normal = prof.tangents[o.swept_plane ? i : j];
        if (o.core_depth > 0.0) {
            const double depth = o.core_depth * volume.radius(prof.samples[i]);
            const SectionAreas here = section_areas(mask, volume.distance, prof.samples[i], prof.tangents[i], depth);
            const SectionAreas there = section_areas(mask, volume.distance, prof.samples[j], normal, depth);
            prof.ahead[i] = there.full;
            prof.g[i] = here.core > 0.0 ? (there.core - here.core) / here.core : 0.0;
            return;
        }
        prof.ahead[i] = cross_section_area(mask, prof.samples[j], normal);
        prof.g[i] = prof.area[i] > 0.0 ? (prof.ahead[i] - prof.area[i]) / prof.area[i] : 0.0;
    });
}

// Exclusion spheres: around a branch-node end (scaled distance to the surface), and the cap of a
// terminal start (samples still inside the inscribed ball of an earlier sample). Not on a ring.
void exclusion_spheres(const InteriorVolume& volume, BranchProfile& prof, const SweepOptions& o) {
    const std::size_t n = prof.samples.size();
    auto exclude_end = [&](const Eigen::Vector3d& end) {
        const double radius = o.end_sphere_scale * volume.radius(end);
        for (std::size_t i = 0; i < n; ++i)
            if ((prof.samples[i] - end).norm() < radius) prof.swept[i] = 0;
    };
    exclude_end(prof.samples.back());
    if (!prof.start_terminal) {
        exclude_end(prof.samples.front());
        return;
    }
    double reach = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        reach =
            std::max(reach, volume.radius(prof.samples[i]) + 1.0);  // voxel-centre distances fall short of the surface
        if ((prof.samples[i] - prof.samples.front()).norm() >= o.cap_scale * reach) break;
        prof.swept[i] = 0;
    }
}

// Sheets: along a path over a thin wall the section is a strip whose length the wall's whole
// shape sets (a ring round a cup), longer than the path itself; its changes mark where the plane
// meets other features, not a part narrowing. A wing's section (its chord) is a strip too, but
// shorter than the wing's branch, so the wing is swept.
void exclude_sheets(const InteriorVolume& volume, BranchProfile& prof, double sheet_aspect) {
    const std::size_t n = prof.samples.size();
    double length = 0.0;
    for (std::size_t q = 1; q < n; ++q) length += (prof.samples[q] - prof.samples[q - 1]).norm();
    for (std::size_t q = 0; q < n; ++q) {
        const SectionExtent e = section_extent(prof.area[q], volume.radius(prof.samples[q]));
        if (e.aspect >= sheet_aspect && e.width > length) prof.swept[q] = 0;
    }
}

// A trough's cutting point: its windows span [i, j − 1 + stride], and its cut goes where the
// section is smallest inside that span (the crossing, located to a sample).
CuttingPoint trough_cut(const BranchProfile& prof, std::size_t i, std::size_t j, double extreme) {
    const std::size_t n = prof.samples.size();
    const std::size_t span_end = std::min(n - 1, j - 1 + static_cast<std::size_t>(prof.stride[j - 1]));
    std::size_t cut = j;
    for (std::size_t q = i; q <= span_end; ++q)
        if (prof.swept[q] && prof.area[q] < prof.area[cut]) cut = q;
    return {cut, prof.samples[cut], prof.tangents[cut], CutKind::Trough, extreme, true};
}

// A peak's cutting point: its G measures the plane swept from `at` over one stride, and the part
// ends just before that plane's section grows most in one sample (the growth); sweep.peak_at says
// whether the cut goes there, at the maximum, or at the maximum with its zone reaching on to it.
CuttingPoint peak_cut(const InteriorMask& mask, const BranchProfile& prof, std::size_t at, double extreme,
                      const SweepOptions& o) {
    const std::size_t last = o.peak_at == PeakAt::Peak ? at : at + static_cast<std::size_t>(prof.stride[at]);
    std::size_t growth = at;
    double before = prof.area[at], steepest = -1e300;
    for (std::size_t q = at + 1; q <= last; ++q) {
        const double a = q == last ? prof.ahead[at]
                                   : cross_section_area(mask, prof.samples[q], prof.tangents[o.swept_plane ? at : q]);
        if (a - before > steepest && prof.swept[q - 1]) {
            steepest = a - before;
            growth = q - 1;
        }
        before = a;
    }
    const std::size_t cut = o.peak_at == PeakAt::Growth ? growth : at;
    CuttingPoint c{cut, prof.samples[cut], prof.tangents[o.swept_plane ? at : cut], CutKind::Peak, extreme, true};
    if (o.peak_at == PeakAt::Span) c.span = std::max(0.0, (prof.samples[growth] - prof.samples[at]).dot(c.normal));
    return c;
}

// Candidates: negative pulses below the trough that rise back through zero (at the crossing),
// positive pulses above the peak (where the swept plane enters the larger section).
void find_candidates(const InteriorVolume& volume, BranchProfile& prof, const SweepOptions& o) {
    const std::size_t n = prof.samples.size();
    std::size_t i = 0;
    while (i + 1 < n) {
        if (!prof.swept[i]) {
            ++i;
            continue;
        }
        // The pulse from i: the samples of G's sign (positive: above zero), and its extreme.
        const bool negative = prof.g[i] < 0.0;
        std::size_t j = i, at = i;
        double extreme = 0.0;
        while (j + 1 < n && prof.swept[j] && ((prof.g[j] < 0.0) == negative) && (negative || prof.g[j] > 0.0)) {
            if (std::abs(prof.g[j]) > extreme) {
                extreme = std::abs(prof.g[j]);
                at = j;
            }
            ++j;
        }
        if (j == i) {  // a zero that starts no pulse
            ++i;
            continue;
        }
        if (negative && -extreme < o.trough && j + 1 < n && prof.swept[j] && prof.g[j] >= 0.0)
            prof.candidates.push_back(trough_cut(prof, i, j, extreme));
        else if (!negative && extreme > o.peak)
            prof.candidates.push_back(peak_cut(volume.mask, prof, at, extreme, o));
        i = j;
    }
}

// Exclusion: candidates in the same space collapse to one: of two peaks the larger survives,
// otherwise the first. A candidate stands for a change anywhere within its stride, so the space
// of two candidates reaches the larger inscribed radius plus that many radii.
void exclusion_rule(const InteriorVolume& volume, BranchProfile& prof, const SweepOptions& o) {
    std::size_t last = SIZE_MAX;
    for (std::size_t c = 0; c < prof.candidates.size(); ++c) {
        auto& cur = prof.candidates[c];
        if (last != SIZE_MAX) {
            auto& prev = prof.candidates[last];
            const double reach = (1.0 + o.same_space_strides * o.g_step_radius) *
                                 std::max(volume.radius(prev.position), volume.radius(cur.position));
            if ((cur.position - prev.position).norm() < reach) {
                const bool larger_peak =
                    prev.kind == CutKind::Peak && cur.kind == CutKind::Peak && cur.strength > prev.strength;
                (larger_peak ? prev : cur).kept = false;
                if (larger_peak) last = c;
                continue;
            }
        }
        last = c;
    }
}

// The profile of a branch swept along `ids` (P_start first): samples and tangents, sections and
// G, the samples not swept, the candidates and the exclusion rule.
BranchProfile profile_along(const InteriorVolume& volume, const SkeletonGraph& graph, const SkeletonAnalysis& analysis,
                            std::size_t branch, const std::vector<int>& ids, bool reversed, const SweepOptions& o) {
    const SkeletonBranch& b = analysis.branches.at(branch);
    auto terminal = [&](int id) { return analysis.node_type[static_cast<std::size_t>(id)] == NodeType::Terminal; };
    BranchProfile prof;
    prof.branch = branch;
    prof.reversed = reversed;
    if (!b.ring) {
        prof.start_terminal = terminal(ids.front());
        prof.end_terminal = terminal(ids.back());
    }
    const Resampled r = resample(graph, ids, o.spacing);
    prof.samples = r.points;
    prof.graph_point = r.graph_point;
    prof.tangents = tangents_of(prof.samples, o.tangent_window, b.ring);
    sections_and_g(volume, prof, o);
    prof.swept.assign(prof.samples.size(), 1);
    if (!b.ring) exclusion_spheres(volume, prof, o);
    if (o.sheet_aspect > 0 && prof.samples.size() > 1) exclude_sheets(volume, prof, o.sheet_aspect);
    find_candidates(volume, prof, o);
    if (o.exclusion) exclusion_rule(volume, prof, o);
    return prof;
}

// The sample index of a profile's first kept cutting point (SIZE_MAX: none).
std::size_t first_kept(const BranchProfile& prof) {
    for (const auto& c : prof.candidates)
        if (c.kept) return c.sample;
    return SIZE_MAX;
}

// AreaCS where sweeping begins (the first swept sample), 0 when nothing is swept.
double start_section(const BranchProfile& prof) {
    for (std::size_t i = 0; i < prof.samples.size(); ++i)
        if (prof.swept[i]) return prof.area[i];
    return 0.0;
}

}  // namespace

namespace {

double median_of(std::vector<double> v) {
    if (v.empty()) return 0.0;
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
}

// The point `reach` voxels along a chain of graph points from its first (or its last point).
Eigen::Vector3d along_chain(const SkeletonGraph& graph, const std::vector<int>& chain, double reach) {
    double run = 0.0;
    for (std::size_t k = 1; k < chain.size(); ++k) {
        const auto& a = graph.points[static_cast<std::size_t>(chain[k - 1])];
        const auto& b = graph.points[static_cast<std::size_t>(chain[k])];
        run += (b - a).norm();
        if (run >= reach) return b;
    }
    return graph.points[static_cast<std::size_t>(chain.back())];
}

// Peaks where the tube runs on (sweep.through_angle). The sweep ends at a branch node, and a
// peak's part (towards the sweep's start) is a tube of median inscribed radius r. The peak is no
// cut when
//  - the node is no thicker than the tube (its radius within sweep.through_ratio of r),
//  - the interior runs on beyond the node, straight ahead within the angle, for as far as the part
//    is long (at least r beyond the node's ball), as thick as the tube (the median radius along
//    the ridge of the distances within the ratio of r), and
//  - the section where the swept plane grows is no wider across than the part's own (the smaller
//    principal spread within the ratio): what joins the tube there is a sheet in the tube's own
//    direction, met edge-on (a wing along a fuselage), not a body or a plate the tube runs into
//    (a chair's leg into its seat, whose section spreads both ways).
// The section grew because something thin joins the tube from the side; the sheet cuts take it,
// and the tube stays whole. The run on is read from the distances, not the skeleton: the level
// drops each branch once swept, so the far side's branch may be gone when this one is swept.
class ThroughTest {
public:
    ThroughTest(const InteriorVolume& volume, const SkeletonGraph& graph, const std::vector<int>& ids,
                const SweepOptions& o)
        : volume_(volume),
          o_(o),
          node_(graph.points[static_cast<std::size_t>(ids.back())]),
          r_end_(volume.radius(node_)),
          cos_max_(std::cos(o.through_angle * M_PI / 180.0)) {
        const std::vector<int> back(ids.rbegin(), ids.rend());
        arrive_ = (node_ - along_chain(graph, back, std::max(3.0, 2.0 * r_end_))).normalized();
        const Eigen::Vector3d helper =
            std::abs(arrive_.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
        across_u_ = arrive_.cross(helper).normalized();
        across_v_ = arrive_.cross(across_u_);
    }

    bool runs_through(const BranchProfile& prof, const CuttingPoint& c) const {
        std::vector<double> part;
        for (std::size_t q = 0; q <= c.sample; ++q)
            if (prof.swept[q]) part.push_back(volume_.radius(prof.samples[q]));
        const double r = median_of(std::move(part)), k = o_.through_ratio;
        if (r <= 0.0 || r_end_ > k * r) return false;
        const double length = (prof.samples[c.sample] - prof.samples.front()).norm();
        const auto [reached, r_on] = run_on(r_end_ + std::max(length, 2.0 * r));
        const Eigen::Vector3d ahead = reached - node_;
        if (ahead.norm() < r_end_ + r || arrive_.dot(ahead.normalized()) < cos_max_) return false;
        if (r_on > k * r || r > k * r_on) return false;
        const std::size_t grown =
            std::min(prof.samples.size() - 1, c.sample + static_cast<std::size_t>(prof.stride[c.sample]));
        return section_minor_spread(volume_.mask, prof.samples[grown], c.normal) <=
               k * section_minor_spread(volume_.mask, c.position, c.normal);
    }

private:
    // The ridge of the distances from the node straight on: a voxel step along the arriving
    // direction, then to the deepest point within two voxels across, until `reach` voxels from
    // the node or out of the interior. Returns the last point and the median radius beyond the
    // node's ball (0 when none).
    std::pair<Eigen::Vector3d, double> run_on(double reach) const {
        constexpr int kAcross = 2;
        Eigen::Vector3d at = node_;
        std::vector<double> radii;
        while ((at - node_).norm() < reach) {
            const Eigen::Vector3d next = at + arrive_;
            Eigen::Vector3d best = next;
            double deepest = volume_.radius(next);
            for (int a = -kAcross; a <= kAcross; ++a)
                for (int b = -kAcross; b <= kAcross; ++b) {
                    const Eigen::Vector3d q = next + a * across_u_ + b * across_v_;
                    const double d = volume_.radius(q);
                    if (d > deepest) std::tie(deepest, best) = std::pair{d, q};
                }
            if (deepest <= 0.0 || arrive_.dot(best - at) <= 0.0) break;
            at = best;
            if ((at - node_).norm() > r_end_) radii.push_back(deepest);
        }
        return {at, median_of(std::move(radii))};
    }

    const InteriorVolume& volume_;
    const SweepOptions& o_;
    Eigen::Vector3d node_;
    double r_end_, cos_max_;
    Eigen::Vector3d arrive_ = Eigen::Vector3d::Zero(), across_u_ = Eigen::Vector3d::Zero(),
                    across_v_ = Eigen::Vector3d::Zero();
};

// The swept profile with its through-going peaks marked (not kept). `ids`: the branch's points
// in the branch's own order. Not on a cycle, where cuts pair up.
BranchProfile finish(const InteriorVolume& volume, const SkeletonGraph& graph, const SkeletonAnalysis& analysis,
                     BranchProfile prof, std::vector<int> ids, const SweepOptions& o) {
    if (o.through_angle <= 0.0 || prof.end_terminal || ids.size() < 2 || analysis.branches[prof.branch].on_cycle)
        return prof;
    if (prof.reversed) std::reverse(ids.begin(), ids.end());
    std::optional<ThroughTest> test;
    for (auto& c : prof.candidates) {
        if (!c.kept || c.kind != CutKind::Peak || part_direction(prof, c).dot(c.normal) > 0.0) continue;
        if (!test) test.emplace(volume, graph, ids, o);
        if (test->runs_through(prof, c)) {
            c.kept = false;
            c.through = true;
        }
    }
    return prof;
}

}  // namespace

BranchProfile sweep_branch(const InteriorVolume& volume, const SkeletonGraph& graph, const SkeletonAnalysis& analysis,
                           std::size_t branch, const SweepOptions& o) {
    o.validate();
    const SkeletonBranch& b = analysis.branches.at(branch);
    SKELSEG_ASSERT(b.points.size() >= 2, "a branch has two ends");
    std::vector<int> ids = b.points;
    if (b.ring) return profile_along(volume, graph, analysis, branch, ids, false, o);
    auto terminal = [&](int id) { return analysis.node_type[static_cast<std::size_t>(id)] == NodeType::Terminal; };
    if (terminal(ids.front()) != terminal(ids.back())) {  // medium: from the terminal
        const bool reversed = terminal(ids.back());
        if (reversed) std::reverse(ids.begin(), ids.end());
        return finish(volume, graph, analysis, profile_along(volume, graph, analysis, branch, ids, reversed, o),
                      b.points, o);
    }
    // High or low: from the end with the smaller cross-section. Ends within
    // `sweep.end_tolerance` of each other are equally thick: then from the end whose first
    // cutting point comes sooner (the smaller part first: an L's shorter arm).
    BranchProfile forward = profile_along(volume, graph, analysis, branch, ids, false, o);
    std::reverse(ids.begin(), ids.end());
    BranchProfile backward = profile_along(volume, graph, analysis, branch, ids, true, o);
    const double a0 = start_section(forward), a1 = start_section(backward);
    const bool thinner_back = std::min(a0, a1) < (1.0 - o.end_tolerance) * std::max(a0, a1)
                                  ? a1 < a0
                                  : first_kept(backward) < first_kept(forward);
    return finish(volume, graph, analysis, thinner_back ? std::move(backward) : std::move(forward), b.points, o);
}

Eigen::Vector3d part_direction(const BranchProfile& prof, const CuttingPoint& c) {
    const std::size_t n = prof.samples.size(), s = c.sample;
    if (prof.start_terminal && (!prof.end_terminal || 2 * s <= n)) return -c.normal;
    if (prof.end_terminal) return c.normal;
    const std::size_t k = std::max<std::size_t>(2, static_cast<std::size_t>(prof.stride[std::min(s, n - 1)]));
    const double behind = prof.area[s >= k ? s - k : 0], ahead = prof.area[std::min(n - 1, s + k)];
    return ahead < behind ? c.normal : Eigen::Vector3d(-c.normal);
}

namespace {

void add_ring_cut(BranchProfile& prof, std::size_t s) {
    prof.candidates.push_back({s, prof.samples[s], prof.tangents[s], CutKind::Ring, 0.0, true});
}

// A closed ring: the smallest section over the whole ring where no cut is kept, and the smallest
// on the opposite half from the first cut.
void ring_cuts_closed(BranchProfile& prof, std::vector<std::size_t>& kept) {
    const std::size_t m = prof.samples.size() - 1;  // distinct samples (the last repeats the first)
    auto argmin_area = [&](std::size_t from, std::size_t count) {
        std::size_t best = from % m;
        for (std::size_t k = 0; k < count; ++k) {
            const std::size_t s = (from + k) % m;
            if (prof.area[s] < prof.area[best]) best = s;
        }
        return best;
    };
    if (kept.empty()) {
        kept.push_back(argmin_area(0, m));
        add_ring_cut(prof, kept.back());
    }
    add_ring_cut(prof, argmin_area(kept.front() + m / 4, m / 2 + 1));
}

// The sample of smallest swept section in [lo, hi), or SIZE_MAX.
std::size_t smallest_swept(const BranchProfile& prof, std::size_t lo, std::size_t hi) {
    std::size_t best = SIZE_MAX;
    for (std::size_t s = lo; s < hi; ++s)
        if (prof.swept[s] && (best == SIZE_MAX || prof.area[s] < prof.area[best])) best = s;
    return best;
}

}  // namespace

void ring_constraint(BranchProfile& prof, bool closed) {
    const std::size_t n = prof.samples.size();
    if (n < 8) return;
    std::vector<std::size_t> kept;
    for (const auto& c : prof.candidates)
        if (c.kept) kept.push_back(c.sample);
    if (kept.size() >= 2) return;
    if (closed) {
        ring_cuts_closed(prof, kept);
        return;
    }
    // A branch between branch nodes on a cycle: two cuts on it make the stretch between them a
    // part. The smallest swept sections, in each half or on the longer side of the one cut,
    // a quarter of the branch away from it.
    if (kept.empty()) {
        for (const std::size_t s : {smallest_swept(prof, 0, n / 2), smallest_swept(prof, n / 2, n)})
            if (s != SIZE_MAX) add_ring_cut(prof, s);
    } else {
        const std::size_t s = kept.front(), gap = n / 4;
        const std::size_t other = s >= n - 1 - s ? smallest_swept(prof, 0, s > gap ? s - gap : 0)
                                                 : smallest_swept(prof, std::min(n, s + gap), n);
        if (other != SIZE_MAX) add_ring_cut(prof, other);
    }
    std::stable_sort(prof.candidates.begin(), prof.candidates.end(),
                     [](const auto& x, const auto& y) { return x.sample < y.sample; });
}

}  // namespace skelseg
