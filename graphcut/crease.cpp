#include "graphcut/crease.hpp"

#include <algorithm>
#include <deque>
#include <map>
#include <utility>

namespace skelseg {
namespace {

void relabel(Labels& labels, int from, int to) {
    for (auto& l : labels)
        if (l == from) l = to;
}

}  // namespace

std::map<std::pair<int, int>, std::pair<double, double>> label_boundaries(const BoundaryMesh& bm, const Labels& labels) {
    std::map<std::pair<int, int>, std::pair<double, double>> shared;
    for (std::size_t f = 0; f < bm.face_across.size(); ++f)
        for (std::size_t i = 0; i < 3; ++i) {
            const int g = bm.face_across[f][i];
            if (g < 0 || static_cast<std::size_t>(g) < f) continue;
            const int a = labels[f], b = labels[static_cast<std::size_t>(g)];
            if (a == b) continue;
            const auto e = static_cast<std::size_t>(bm.face_edges[f][i]);
            const auto& ev = bm.edge_vertices[e];
            const double kappa = 0.5 * (bm.kappa[static_cast<std::size_t>(ev[0])] + bm.kappa[static_cast<std::size_t>(ev[1])]);
            auto& acc = shared[{std::min(a, b), std::max(a, b)}];
            acc.first += kappa * bm.edge_length[e];
            acc.second += bm.edge_length[e];
        }
    return shared;
}

CreaseResult crease_parts(const BoundaryMesh& bm, const CreaseOptions& o) {
    const std::size_t n = bm.face_vertices.size();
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
    for (std::size_t s = 0; s < n; ++s) {
        if (crease[s] || labels[s] >= 0) continue;
        labels[s] = regions;
        std::deque<std::size_t> q{s};
        while (!q.empty()) {
            const std::size_t f = q.front();
            q.pop_front();
            queue.push_back(f);
            for (const int g : bm.face_across[f])
                if (g >= 0 && !crease[static_cast<std::size_t>(g)] && labels[static_cast<std::size_t>(g)] < 0)
                    labels[static_cast<std::size_t>(g)] = regions, q.push_back(static_cast<std::size_t>(g));
        }
        ++regions;
    }
    out.regions = static_cast<std::size_t>(regions);
    if (regions < 2) return out;
    while (!queue.empty()) {
        const std::size_t f = queue.front();
        queue.pop_front();
        for (const int g : bm.face_across[f])
            if (g >= 0 && labels[static_cast<std::size_t>(g)] < 0)
                labels[static_cast<std::size_t>(g)] = labels[f], queue.push_back(static_cast<std::size_t>(g));
    }
    for (auto& l : labels) l = std::max(l, 0);  // a crease-only piece of the surface

    // Small regions into the neighbour they share most boundary with, the smallest first.
    const double min_area = o.min_area * bm.total_area;
    for (;;) {
        std::map<int, double> area;
        for (std::size_t f = 0; f < n; ++f) area[labels[f]] += bm.face_area[f];
        if (area.size() < 2) break;
        int smallest = -1;
        for (const auto& [l, a] : area)
            if (a < min_area && (smallest < 0 || a < area[smallest])) smallest = l;
        if (smallest < 0) break;
        int into = -1;
        double longest = 0.0;
        for (const auto& [pair, acc] : label_boundaries(bm, labels)) {
            if (pair.first != smallest && pair.second != smallest) continue;
            if (acc.second > longest) longest = acc.second, into = pair.first == smallest ? pair.second : pair.first;
        }
        if (into < 0) break;  // a small piece touching nothing: left as it is
        relabel(labels, smallest, into);
    }
    // Weak boundaries merged, the weakest first.
    for (;;) {
        const auto shared = label_boundaries(bm, labels);
        auto weakest = shared.end();
        for (auto it = shared.begin(); it != shared.end(); ++it)
            if (it->second.first / it->second.second > o.max_strength &&
                (weakest == shared.end() || it->second.first / it->second.second > weakest->second.first / weakest->second.second))
                weakest = it;
        if (weakest == shared.end()) break;
        relabel(labels, weakest->first.second, weakest->first.first);
    }
    out.labels = compact_labels(labels);
    out.parts = count_labels(out.labels);
    return out;
}

}  // namespace skelseg
