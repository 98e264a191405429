#include "skeleton/connect.hpp"

#include "core/union_find.hpp"
#include "voxel/distance.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <queue>
#include <set>
#include <tuple>

namespace skelseg {
namespace {

// The 26 neighbour offsets (kAllNeighbours) and their lengths.
struct Neighbours {
    const std::array<std::array<int, 3>, 26>& offset = kAllNeighbours;
    std::array<double, 26> length{};
    Neighbours() {
        for (std::size_t n = 0; n < 26; ++n) {
            const auto& d = offset[n];
            length[n] = std::sqrt(static_cast<double>(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]));
        }
    }
};

double medial_weight(float r) {
    // The distance rounded to kDistanceTolerance: paths whose weights differ only in the
    // distances' last bits cost the same.
    const double d = std::max(0.5, std::round(static_cast<double>(r) / kDistanceTolerance) * kDistanceTolerance);
    return 1.0 / (d * d);
}

// Each interior voxel's weight, computed once rather than at every visit from its 26 neighbours.
std::vector<double> medial_weights(const std::vector<std::uint8_t>& interior, const std::vector<float>& distance) {
    std::vector<double> weight(interior.size(), 0.0);
    for (std::size_t v = 0; v < interior.size(); ++v)
        if (interior[v]) weight[v] = medial_weight(distance[v]);
    return weight;
}

const Neighbours& neighbours() {
    static const Neighbours nb;
    return nb;
}

}  // namespace

MedialRegions medial_regions(const SkeletonGraph& g, const GridGeometry& geom,
                             const std::vector<std::uint8_t>& interior, const std::vector<float>& distance) {
    const std::size_t n = g.points.size();
    std::vector<int> degree(n, 0);
    for (const auto& [u, v] : g.edges) {
        ++degree[static_cast<std::size_t>(u)];
        ++degree[static_cast<std::size_t>(v)];
    }
    const std::size_t size = geom.size();
    MedialRegions m;
    m.cost.assign(size, std::numeric_limits<double>::infinity());
    m.source.assign(size, -1);
    m.parent.assign(size, -1);
    using Item = std::pair<double, std::size_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    for (std::size_t p = 0; p < n; ++p) {
        if (degree[p] == 0) continue;
        const Eigen::Vector3d& x = g.points[p];
        const int i = static_cast<int>(std::lround(x.x())), j = static_cast<int>(std::lround(x.y())),
                  k = static_cast<int>(std::lround(x.z()));
        if (!geom.contains(i, j, k)) continue;
        const std::size_t v = geom.index(i, j, k);
        if (!interior[v] || m.source[v] >= 0) continue;
        m.cost[v] = 0;
        m.source[v] = static_cast<int>(p);
        queue.emplace(0.0, v);
    }
    const std::vector<double> weight = medial_weights(interior, distance);
    const Neighbours& nb = neighbours();
    while (!queue.empty()) {
        const auto [c, v] = queue.top();
        queue.pop();
        if (c > m.cost[v]) continue;
        const auto [i, j, k] = geom.coords(v);
        for (std::size_t q = 0; q < 26; ++q) {
            const auto& d = nb.offset[q];
            if (!geom.contains(i + d[0], j + d[1], k + d[2])) continue;
            const std::size_t w = geom.index(i + d[0], j + d[1], k + d[2]);
            if (!interior[w]) continue;
            const double next = c + nb.length[q] * 0.5 * (weight[v] + weight[w]);
            if (next < m.cost[w]) {  // ties: the first popped, in (cost, voxel index) order
                m.cost[w] = next;
                m.source[w] = m.source[v];
                m.parent[w] = static_cast<std::int64_t>(v);
                queue.emplace(next, w);
            }
        }
    }
    return m;
}

double medial_step(const GridGeometry& geom, const std::vector<float>& distance, std::size_t a, std::size_t b) {
    const auto ca = geom.coords(a), cb = geom.coords(b);
    double len2 = 0;
    for (std::size_t q = 0; q < 3; ++q) len2 += static_cast<double>((ca[q] - cb[q]) * (ca[q] - cb[q]));
    return std::sqrt(len2) * 0.5 * (medial_weight(distance[a]) + medial_weight(distance[b]));
}

std::size_t add_medial_path(SkeletonGraph& g, const GridGeometry& geom, const MedialRegions& m, std::size_t v,
                            std::size_t w) {
    std::vector<std::size_t> chain;
    for (std::int64_t x = static_cast<std::int64_t>(v); x >= 0; x = m.parent[static_cast<std::size_t>(x)])
        chain.push_back(static_cast<std::size_t>(x));
    std::reverse(chain.begin(), chain.end());
    for (std::int64_t x = static_cast<std::int64_t>(w); x >= 0; x = m.parent[static_cast<std::size_t>(x)])
        chain.push_back(static_cast<std::size_t>(x));
    // The seed voxels at both ends are the skeleton points themselves.
    int prev = m.source[v];
    std::size_t added = 0;
    for (std::size_t q = 1; q + 1 < chain.size(); ++q) {
        const auto [i, j, k] = geom.coords(chain[q]);
        const int id = static_cast<int>(g.points.size());
        g.points.emplace_back(i, j, k);
        g.critical_point.push_back(-1);
        g.edges.emplace_back(prev, id);
        prev = id;
        ++added;
    }
    g.edges.emplace_back(prev, m.source[w]);
    return added;
}

namespace {

using Contact = std::tuple<double, std::size_t, std::size_t>;  // cost, voxels

// The cheapest contact between each pair of skeleton components' regions, cheapest first.
std::vector<Contact> cheapest_contacts(const MedialRegions& m, const GridGeometry& geom,
                                       const std::vector<float>& distance, UnionFind& uf) {
    const Neighbours& nb = neighbours();
    std::map<std::pair<std::size_t, std::size_t>, Contact> best;
    for (std::size_t v = 0; v < m.source.size(); ++v) {
        if (m.source[v] < 0) continue;
        const auto [i, j, k] = geom.coords(v);
        const std::size_t a = uf.find(static_cast<std::size_t>(m.source[v]));
        for (std::size_t q = 13; q < 26; ++q) {  // the later half of the offsets: each pair once
            const auto& d = nb.offset[q];
            if (!geom.contains(i + d[0], j + d[1], k + d[2])) continue;
            const std::size_t w = geom.index(i + d[0], j + d[1], k + d[2]);
            if (m.source[w] < 0) continue;
            const std::size_t b = uf.find(static_cast<std::size_t>(m.source[w]));
            if (a == b) continue;
            const double c = m.cost[v] + m.cost[w] + medial_step(geom, distance, v, w);
            const auto key = std::minmax(a, b);
            auto it = best.find(key);
            if (it == best.end() || c < std::get<0>(it->second)) best[key] = {c, v, w};
        }
    }
    std::vector<Contact> contacts;
    contacts.reserve(best.size());
    for (const auto& [key, c] : best) contacts.push_back(c);
    std::sort(contacts.begin(), contacts.end());
    return contacts;
}

}  // namespace

Connection connect_through_interior(SkeletonGraph& g, const GridGeometry& geom,
                                    const std::vector<std::uint8_t>& interior, const std::vector<float>& distance) {
    Connection out;
    const std::size_t n = g.points.size();
    UnionFind uf(n);
    std::vector<std::uint8_t> used(n, 0);
    for (const auto& [u, v] : g.edges) {
        uf.unite(static_cast<std::size_t>(u), static_cast<std::size_t>(v));
        used[static_cast<std::size_t>(u)] = used[static_cast<std::size_t>(v)] = 1;
    }
    std::set<std::size_t> pieces;
    for (std::size_t p = 0; p < n; ++p)
        if (used[p]) pieces.insert(uf.find(p));
    if (pieces.size() < 2) return out;
    const MedialRegions m = medial_regions(g, geom, interior, distance);
    for (const auto& [c, v, w] : cheapest_contacts(m, geom, distance, uf)) {
        const auto sv = static_cast<std::size_t>(m.source[v]), sw = static_cast<std::size_t>(m.source[w]);
        if (uf.find(sv) == uf.find(sw)) continue;
        uf.unite(sv, sw);
        out.points_added += add_medial_path(g, geom, m, v, w);
        ++out.joins;
    }
    return out;
}

}  // namespace skelseg
