#include "core/metrics.hpp"
#include "core/detail/metrics.hpp"

#include "core/errors.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <queue>

namespace skelseg {
namespace {

struct Table {
    std::vector<int> a, b;       // compact region ids per face
    std::vector<double> na, nb;  // region sizes (weighted)
    std::map<std::pair<int, int>, double> joint;
};

Table contingency(const Labels& s1, const Labels& s2, const std::vector<double>& w) {
    Table t;
    t.a = compact_labels(s1);
    t.b = compact_labels(s2);
    t.na.assign(static_cast<std::size_t>(*std::max_element(t.a.begin(), t.a.end())) + 1, 0.0);
    t.nb.assign(static_cast<std::size_t>(*std::max_element(t.b.begin(), t.b.end())) + 1, 0.0);
    for (std::size_t f = 0; f < w.size(); ++f) {
        t.na[static_cast<std::size_t>(t.a[f])] += w[f];
        t.nb[static_cast<std::size_t>(t.b[f])] += w[f];
        t.joint[{t.a[f], t.b[f]}] += w[f];
    }
    return t;
}

// Consistency errors (Martin et al.): E(S1,S2,f) = |R1(f) \ R2(f)| / |R1(f)| with region sizes
// measured by `w`, averaged over faces (counted, as the benchmark's evaluator does).
std::pair<double, double> consistency(const Labels& s1, const Labels& s2, const std::vector<double>& w) {
    const Table t = contingency(s1, s2, w);
    double e12 = 0, e21 = 0, local = 0;
    for (std::size_t f = 0; f < w.size(); ++f) {
        const double inter = t.joint.at({t.a[f], t.b[f]});
        const double x = (t.na[static_cast<std::size_t>(t.a[f])] - inter) / t.na[static_cast<std::size_t>(t.a[f])];
        const double y = (t.nb[static_cast<std::size_t>(t.b[f])] - inter) / t.nb[static_cast<std::size_t>(t.b[f])];
        e12 += x;
        e21 += y;
        local += std::min(x, y);
    }
    const double n = static_cast<double>(w.size());
    return {std::min(e12, e21) / n, local / n};
}

// Vertices on cut edges: mesh edges whose two faces carry different labels.
std::vector<int> cut_vertices(const TriMesh& m, const Labels& labels) {
    std::vector<std::uint8_t> on(m.n_vertices(), 0);
    for (auto e : m.edges()) {
        if (m.is_boundary(e)) continue;
        const auto f0 = m.face_handle(m.halfedge_handle(e, 0)), f1 = m.face_handle(m.halfedge_handle(e, 1));
        if (labels[static_cast<std::size_t>(f0.idx())] != labels[static_cast<std::size_t>(f1.idx())]) {
            on[static_cast<std::size_t>(m.from_vertex_handle(m.halfedge_handle(e, 0)).idx())] = 1;
            on[static_cast<std::size_t>(m.to_vertex_handle(m.halfedge_handle(e, 0)).idx())] = 1;
        }
    }
    std::vector<int> out;
    for (std::size_t v = 0; v < on.size(); ++v)
        if (on[v]) out.push_back(static_cast<int>(v));
    return out;
}

}  // namespace

std::vector<double> detail::geodesic_distance(const TriMesh& m, const std::vector<int>& sources,
                                              const std::vector<int>& settle) {
    std::vector<double> d(m.n_vertices(), std::numeric_limits<double>::infinity());
    // Dijkstra's distance is final when a vertex leaves the queue: the search ends once every
    // vertex of `settle` has left it.
    std::vector<std::uint8_t> wanted(settle.empty() ? 0 : m.n_vertices(), 0);
    std::size_t unsettled = 0;
    for (int v : settle) {
        unsettled += wanted[static_cast<std::size_t>(v)] == 0;
        wanted[static_cast<std::size_t>(v)] = 1;
    }
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    for (int s : sources) {
        d[static_cast<std::size_t>(s)] = 0;
        queue.emplace(0.0, s);
    }
    while (!queue.empty()) {
        const auto [du, u] = queue.top();
        queue.pop();
        if (du > d[static_cast<std::size_t>(u)]) continue;
        if (!wanted.empty() && wanted[static_cast<std::size_t>(u)]) {
            wanted[static_cast<std::size_t>(u)] = 0;
            if (--unsettled == 0) break;
        }
        for (auto h : m.voh_range(OpenMesh::VertexHandle(u))) {
            const auto v = m.to_vertex_handle(h);
            const double nd = du + (m.point(v) - m.point(OpenMesh::VertexHandle(u))).norm();
            if (nd < d[static_cast<std::size_t>(v.idx())]) {
                d[static_cast<std::size_t>(v.idx())] = nd;
                queue.emplace(nd, v.idx());
            }
        }
    }
    return d;
}

namespace {

// The sum of the finite distances at the given vertices, and how many there were.
std::pair<double, std::size_t> sum_at(const std::vector<double>& d, const std::vector<int>& at) {
    double s = 0;
    std::size_t n = 0;
    for (int v : at)
        if (std::isfinite(d[static_cast<std::size_t>(v)])) {
            s += d[static_cast<std::size_t>(v)];
            ++n;
        }
    return {s, n};
}

}  // namespace

namespace {

// What the scores read of the mesh and the segmentation alone, computed once for all references:
// face areas and centres, the area-weighted mean distance to the centroid, the cut's vertices and
// the geodesic distance from them.
struct ScoredSide {
    std::vector<double> area;
    std::vector<Eigen::Vector3d> centre;
    double total = 0.0;
    double radius = 0.0;
    std::vector<int> cut;
    std::vector<double> from_cut;  // empty where the segmentation has no cut
};

ScoredSide scored_side(const TriMesh& m, const Labels& seg) {
    const std::size_t n = m.n_faces();
    if (seg.size() != n)
        throw InputError(fmt::format("the segmentation has {} labels but the mesh has {} faces", seg.size(), n));
    if (n < 2) throw InputError("scoring needs a mesh with at least two faces");
    ScoredSide side;
    side.area.resize(n);
    side.centre.resize(n);
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (auto f : m.faces()) {
        std::array<Eigen::Vector3d, 3> p;
        int i = 0;
        for (auto v : m.fv_range(f)) p[static_cast<std::size_t>(i++)] = {m.point(v)[0], m.point(v)[1], m.point(v)[2]};
        const auto fi = static_cast<std::size_t>(f.idx());
        side.area[fi] = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm();
        side.centre[fi] = (p[0] + p[1] + p[2]) / 3.0;
        centroid += side.area[fi] * side.centre[fi];
        side.total += side.area[fi];
    }
    if (!(side.total > 0)) throw InputError("scoring needs a mesh with non-zero area");
    centroid /= side.total;
    for (std::size_t f = 0; f < n; ++f) side.radius += side.area[f] * (side.centre[f] - centroid).norm();
    side.radius /= side.total;
    side.cut = cut_vertices(m, seg);
    if (!side.cut.empty()) side.from_cut = detail::geodesic_distance(m, side.cut);
    return side;
}

SegmentationScores score_with(const TriMesh& m, const ScoredSide& side, const Labels& seg, const Labels& ref) {
    const std::size_t n = m.n_faces();
    if (ref.size() != n)
        throw InputError(
            fmt::format("segmentations have {} and {} labels but the mesh has {} faces", seg.size(), ref.size(), n));
    SegmentationScores s;
    const std::vector<double>& area = side.area;
    const std::vector<double> ones(n, 1.0);
    const double total = side.total;

    // Rand index over face pairs; the benchmark's evaluator divides by (n − 1)² / 2.
    {
        const Table t = contingency(seg, ref, ones);
        double sa = 0, sb = 0, sab = 0;
        for (double x : t.na) sa += x * x;
        for (double x : t.nb) sb += x * x;
        for (const auto& [k, x] : t.joint) sab += x * x;
        const double disagree = (sa + sb) / 2 - sab;
        s.rand_index = 2 * disagree / ((static_cast<double>(n) - 1) * (static_cast<double>(n) - 1));
    }
    std::tie(s.gce, s.lce) = consistency(seg, ref, ones);
    std::tie(s.gce_area, s.lce_area) = consistency(seg, ref, area);
    // Hamming distance (Huang & Dom), area-weighted: each region against its best match.
    {
        const Table t = contingency(seg, ref, area);
        std::vector<double> best_b(t.nb.size(), 0.0), best_a(t.na.size(), 0.0);
        for (const auto& [k, x] : t.joint) {
            best_b[static_cast<std::size_t>(k.second)] = std::max(best_b[static_cast<std::size_t>(k.second)], x);
            best_a[static_cast<std::size_t>(k.first)] = std::max(best_a[static_cast<std::size_t>(k.first)], x);
        }
        double rm = 0, rf = 0;
        for (std::size_t j = 0; j < t.nb.size(); ++j) rm += t.nb[j] - best_b[j];
        for (std::size_t i = 0; i < t.na.size(); ++i) rf += t.na[i] - best_a[i];
        s.hamming_rm = rm / total;
        s.hamming_rf = rf / total;
        s.hamming = (s.hamming_rm + s.hamming_rf) / 2;
    }
    // Cut discrepancy as the benchmark's evaluator computes it: the geodesic distances from the
    // cut vertices of each to the other's cut, pooled over both sets (Σ_{C1} d(v, C2) +
    // Σ_{C2} d(v, C1)) / (|C1| + |C2|), over the area-weighted mean distance of the surface to its
    // centroid. (The mean of the two directional means weighs the shorter cut as much as the
    // longer: it was lower than the evaluator's on 27 of 28 models checked.)
    {
        const std::vector<int>& c1 = side.cut;
        const auto c2 = cut_vertices(m, ref);
        if (c1.empty() || c2.empty()) {
            s.cut_discrepancy = std::numeric_limits<double>::quiet_NaN();
        } else {
            const auto [s12, n12] = sum_at(detail::geodesic_distance(m, c2, c1), c1);
            const auto [s21, n21] = sum_at(side.from_cut, c2);
            s.cut_discrepancy = n12 + n21 ? (s12 + s21) / static_cast<double>(n12 + n21) / side.radius
                                          : std::numeric_limits<double>::quiet_NaN();
        }
    }
    return s;
}

}  // namespace

SegmentationScores score_segmentation(const TriMesh& m, const Labels& seg, const Labels& ref) {
    if (ref.size() != m.n_faces() || seg.size() != m.n_faces())
        throw InputError(fmt::format("segmentations have {} and {} labels but the mesh has {} faces", seg.size(),
                                     ref.size(), m.n_faces()));
    return score_with(m, scored_side(m, seg), seg, ref);
}

SegmentationScores mean_scores(const std::vector<SegmentationScores>& all) {
    SegmentationScores m;
    if (all.empty()) return m;
    std::size_t cd = 0;
    m.cut_discrepancy = 0;
    for (const auto& s : all) {
        if (std::isfinite(s.cut_discrepancy)) {
            m.cut_discrepancy += s.cut_discrepancy;
            ++cd;
        }
        m.hamming += s.hamming;
        m.hamming_rm += s.hamming_rm;
        m.hamming_rf += s.hamming_rf;
        m.rand_index += s.rand_index;
        m.gce += s.gce;
        m.lce += s.lce;
        m.gce_area += s.gce_area;
        m.lce_area += s.lce_area;
    }
    const double k = static_cast<double>(all.size());
    m.cut_discrepancy = cd ? m.cut_discrepancy / static_cast<double>(cd) : std::numeric_limits<double>::quiet_NaN();
    m.hamming /= k;
    m.hamming_rm /= k;
    m.hamming_rf /= k;
    m.rand_index /= k;
    m.gce /= k;
    m.lce /= k;
    m.gce_area /= k;
    m.lce_area /= k;
    return m;
}

nlohmann::json to_json(const SegmentationScores& s) {
    auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
    return {{"cut_discrepancy", num(s.cut_discrepancy)},
            {"hamming", s.hamming},
            {"hamming_rm", s.hamming_rm},
            {"hamming_rf", s.hamming_rf},
            {"one_minus_rand_index", s.rand_index},
            {"gce", s.gce},
            {"lce", s.lce},
            {"gce_area", s.gce_area},
            {"lce_area", s.lce_area}};
}

ReferenceScores score_against(const TriMesh& mesh, const Labels& segmentation, const std::vector<Labels>& references) {
    ReferenceScores out;
    if (references.empty()) {
        out.mean = mean_scores(out.each);
        return out;
    }
    const ScoredSide side = scored_side(mesh, segmentation);
    for (const auto& ref : references) out.each.push_back(score_with(mesh, side, segmentation, ref));
    out.mean = mean_scores(out.each);
    return out;
}

nlohmann::json to_json(const ReferenceScores& s, const std::vector<std::string>& names) {
    nlohmann::json per = nlohmann::json::array();
    for (std::size_t i = 0; i < s.each.size(); ++i) {
        nlohmann::json j = to_json(s.each[i]);
        if (i < names.size()) j["reference"] = names[i];
        per.push_back(std::move(j));
    }
    return {{"count", s.each.size()}, {"references", std::move(per)}, {"mean", to_json(s.mean)}};
}

}  // namespace skelseg
