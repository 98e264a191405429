#include "graphcut/crease.hpp"

#include "core/config.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <set>
#include <utility>

namespace skelseg {
namespace {

void relabel(Labels& labels, int from, int to) {
    for (auto& l : labels)
        if (l == from) l = to;
}

}  // namespace

std::map<std::pair<int, int>, std::pair<double, double>> label_boundaries(const BoundaryMesh& bm,
                                                                          const Labels& labels) {
    std::map<std::pair<int, int>, std::pair<double, double>> shared;
    for (std::size_t f = 0; f < bm.face_across.size(); ++f)
        for (std::size_t i = 0; i < 3; ++i) {
            const int g = bm.face_across[f][i];
            if (g < 0 || static_cast<std::size_t>(g) < f) continue;
            const int a = labels[f], b = labels[static_cast<std::size_t>(g)];
            if (a == b) continue;
            const auto e = static_cast<std::size_t>(bm.face_edges[f][i]);
            const auto& ev = bm.edge_vertices[e];
            const double kappa =
                0.5 * (bm.kappa[static_cast<std::size_t>(ev[0])] + bm.kappa[static_cast<std::size_t>(ev[1])]);
            auto& acc = shared[{std::min(a, b), std::max(a, b)}];
            acc.first += kappa * bm.edge_length[e];
            acc.second += bm.edge_length[e];
        }
    return shared;
}

void CreaseOptions::validate() const {
    check_range("crease threshold", threshold, -100.0, 100.0);
    check_range("crease min_area", min_area, 0.0, 0.5);
    check_range("crease max_strength", max_strength, -100.0, 100.0);
    check_range("crease min_protrusion", min_protrusion, 0.0, 100.0);
}

// NOLINTNEXTLINE(readability-function-cognitive-complexity)
CreaseResult crease_parts(const BoundaryMesh& bm, const CreaseOptions& o, const Labels* within) {
    o.validate();
    const std::size_t n = bm.face_vertices.size();
    // Two faces may share a region only inside one part of `within`.
    auto same_part = [&](std::size_t f, std::size_t g) { return !within || (*within)[f] == (*within)[g]; };
    CreaseResult out;
    out.labels.assign(n, 0);
    if (n == 0) return out;
    std::vector<std::uint8_t> crease(n, 0);
    for (std::size_t f = 0; f < n; ++f) {
        double k = 0.0;
        for (const int v : bm.face_vertices[f]) k += bm.kappa[static_cast<std::size_t>(v)];
        crease[f] = k / 3.0 < o.threshold;
        out.crease_faces += crease[f];
    }
    // Regions: edge-connected non-crease faces; then crease faces join the region that reaches
    // them first (breadth first from all regions, lower face order first: deterministic).
    Labels labels(n, -1);
    int regions = 0;
    std::deque<std::size_t> queue;
    // One region from face s: the unlabelled faces it reaches across edges, within its part,
    // through non-crease faces only (or through any, for a crease-only piece); each face reached
    // goes into `reached` when given.
    auto flood = [&](std::size_t s, bool through_creases, std::deque<std::size_t>* reached) {
        labels[s] = regions;
        std::deque<std::size_t> q{s};
        while (!q.empty()) {
            const std::size_t f = q.front();
            q.pop_front();
            if (reached) reached->push_back(f);
            for (const int g : bm.face_across[f]) {
                if (g < 0) continue;
                const auto h = static_cast<std::size_t>(g);
                if (labels[h] < 0 && (through_creases || !crease[h]) && same_part(f, h))
                    labels[h] = regions, q.push_back(h);
            }
        }
        ++regions;
    };
    for (std::size_t s = 0; s < n; ++s)
        if (!crease[s] && labels[s] < 0) flood(s, false, &queue);
    out.regions = static_cast<std::size_t>(regions);
    if (within) {  // nothing divides a part: the parts as they were
        out.labels = compact_labels(*within);
        out.parts = count_labels(out.labels);
    }
    if (regions < 2) return out;
    while (!queue.empty()) {
        const std::size_t f = queue.front();
        queue.pop_front();
        for (const int g : bm.face_across[f])
            if (g >= 0 && labels[static_cast<std::size_t>(g)] < 0 && same_part(f, static_cast<std::size_t>(g)))
                labels[static_cast<std::size_t>(g)] = labels[f], queue.push_back(static_cast<std::size_t>(g));
    }
    // A crease-only piece of the surface: region 0; of a part (within): a region of its own.
    for (std::size_t s = 0; s < n; ++s)
        if (labels[s] < 0) {
            if (within)
                flood(s, true, nullptr);
            else
                labels[s] = 0;
        }
    // Each region's part of `within` (regions never span two).
    std::vector<int> part_of(static_cast<std::size_t>(regions), 0);
    if (within)
        for (std::size_t f = 0; f < n; ++f) part_of[static_cast<std::size_t>(labels[f])] = (*within)[f];
    auto mergeable = [&](const std::pair<int, int>& pair) {
        return part_of[static_cast<std::size_t>(pair.first)] == part_of[static_cast<std::size_t>(pair.second)];
    };

    // Small regions into the neighbour they share most boundary with, the smallest first.
    const double min_area = o.min_area * bm.total_area;
    std::set<int> stuck;
    for (;;) {
        std::map<int, double> area;
        for (std::size_t f = 0; f < n; ++f) area[labels[f]] += bm.face_area[f];
        if (area.size() < 2) break;
        int smallest = -1;
        for (const auto& [l, a] : area)
            if (a < min_area && !stuck.count(l) && (smallest < 0 || a < area[smallest])) smallest = l;
        if (smallest < 0) break;
        int into = -1;
        double longest = 0.0;
        for (const auto& [pair, acc] : label_boundaries(bm, labels)) {
            if ((pair.first != smallest && pair.second != smallest) || !mergeable(pair)) continue;
            if (acc.second > longest) longest = acc.second, into = pair.first == smallest ? pair.second : pair.first;
        }
        if (into < 0) {  // a small piece touching nothing (of its part): left as it is
            if (!within) break;
            stuck.insert(smallest);
            continue;
        }
        relabel(labels, smallest, into);
    }
    // Inside given parts, regions that do not protrude go into the neighbour of their part they
    // share most boundary with, the flattest first. A region's protrusion is measured by its
    // normals, not by its boundary (a crease region's boundary zigzags along mesh edges, up to
    // half as long again as the crease): with c = |Σ area·normal| / Σ area, 1 / (4π c) is
    // area / boundary length² exactly for a spherical cap (c = (1 + cos θ) / 2) and gives the
    // isoperimetric bound 1/(4π) for a flat region (c = 1); a limb's tube has c near 0.
    if (within && o.min_protrusion > 0.0) {
        std::vector<Eigen::Vector3d> normal(n);
        for (std::size_t f = 0; f < n; ++f) {
            const auto& fv = bm.face_vertices[f];
            auto point = [&](int v) {
                const auto& q = bm.mesh->point(bm.mesh->vertex_handle(static_cast<unsigned>(v)));
                return Eigen::Vector3d(q[0], q[1], q[2]);
            };
            normal[f] = 0.5 * (point(fv[1]) - point(fv[0])).cross(point(fv[2]) - point(fv[0]));  // area-weighted
        }
        for (;;) {
            std::map<int, Eigen::Vector3d> sum;
            std::map<int, double> area;
            for (std::size_t f = 0; f < n; ++f) {
                auto [it, fresh] = sum.emplace(labels[f], Eigen::Vector3d::Zero());
                it->second += normal[f];
                area[labels[f]] += bm.face_area[f];
            }
            const auto shared = label_boundaries(bm, labels);
            std::set<int> divided;  // regions with a neighbour in their own part
            for (const auto& [pair, acc] : shared)
                if (mergeable(pair)) divided.insert(pair.first), divided.insert(pair.second);
            int flattest = -1;
            double lowest = o.min_protrusion;
            for (const int l : divided) {
                const double c = area[l] > 0.0 ? sum[l].norm() / area[l] : 0.0;
                const double p = c > 0.0 ? 1.0 / (4.0 * M_PI * c) : 1e300;
                if (p < lowest) lowest = p, flattest = l;
            }
            if (flattest < 0) break;
            int into = -1;
            double longest = 0.0;
            for (const auto& [pair, acc] : shared)
                if ((pair.first == flattest || pair.second == flattest) && mergeable(pair) && acc.second > longest)
                    longest = acc.second, into = pair.first == flattest ? pair.second : pair.first;
            relabel(labels, flattest, into);
        }
    }
    // Weak boundaries merged, the weakest first.
    for (;;) {
        const auto shared = label_boundaries(bm, labels);
        auto weakest = shared.end();
        for (auto it = shared.begin(); it != shared.end(); ++it)
            if (mergeable(it->first) && it->second.first / it->second.second > o.max_strength &&
                (weakest == shared.end() ||
                 it->second.first / it->second.second > weakest->second.first / weakest->second.second))
                weakest = it;
        if (weakest == shared.end()) break;
        relabel(labels, weakest->first.second, weakest->first.first);
    }
    out.labels = compact_labels(labels);
    out.parts = count_labels(out.labels);
    return out;
}

}  // namespace skelseg
