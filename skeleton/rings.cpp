#include "skeleton/rings.hpp"

#include "core/config.hpp"
#include "core/union_find.hpp"
#include "skeleton/connect.hpp"

#include <spdlog/spdlog.h>
#include "voxel/distance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <queue>
#include <set>
#include <unordered_map>

namespace skelseg {
namespace {

using Vec = Eigen::Vector3d;

struct Adjacency {
    std::vector<std::vector<std::pair<int, int>>> inc;  // per point: (neighbour, edge id)
    explicit Adjacency(const SkeletonGraph& g) : inc(g.points.size()) {
        for (std::size_t e = 0; e < g.edges.size(); ++e) {
            const auto [u, v] = g.edges[e];
            inc[static_cast<std::size_t>(u)].emplace_back(v, static_cast<int>(e));
            inc[static_cast<std::size_t>(v)].emplace_back(u, static_cast<int>(e));
        }
    }
};

// Per skeleton point: the object component of its skeleton component (majority of its points).
std::vector<int> point_owner(const SkeletonGraph& g, const VoxelTopology& topo, const GridGeometry& geom) {
    const std::size_t n = g.points.size();
    UnionFind uf(n);
    for (const auto& [u, v] : g.edges) uf.unite(static_cast<std::size_t>(u), static_cast<std::size_t>(v));
    std::map<std::size_t, std::map<int, std::size_t>> votes;
    for (std::size_t i = 0; i < n; ++i) {
        const int c = topo.component_at(geom, g.points[i]);
        if (c >= 0) ++votes[uf.find(i)][c];
    }
    std::vector<int> owner(n, -1);
    for (std::size_t i = 0; i < n; ++i) {
        auto it = votes.find(uf.find(i));
        if (it == votes.end()) continue;
        std::size_t best = 0;
        for (const auto& [c, k] : it->second)
            if (k > best) best = k, owner[i] = c;  // ties: the lower component id
    }
    return owner;
}

struct Candidate {
    std::vector<int> edges;
    double length = 0.0;
    double outside = 0.0;  // fraction of the fan's area outside the object
    bool tunnel = false;
};

// The shortest cycle through edge e (Dijkstra from one end to the other without e), as edge ids.
std::vector<int> shortest_cycle(const SkeletonGraph& g, const Adjacency& adj, int e, std::vector<double>& dist,
                                std::vector<int>& via, std::vector<int>& touched, double& length) {
    const auto [u, v] = g.edges[static_cast<std::size_t>(e)];
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
    dist[static_cast<std::size_t>(u)] = 0;
    touched.push_back(u);
    heap.emplace(0.0, u);
    bool reached = false;
    while (!heap.empty()) {
        const auto [d, x] = heap.top();
        heap.pop();
        if (d > dist[static_cast<std::size_t>(x)]) continue;
        if (x == v) {
            reached = true;
            break;
        }
        for (const auto& [y, f] : adj.inc[static_cast<std::size_t>(x)]) {
            if (f == e) continue;
            const double nd =
                d + (g.points[static_cast<std::size_t>(x)] - g.points[static_cast<std::size_t>(y)]).norm();
            double& dy = dist[static_cast<std::size_t>(y)];
            if (nd < dy) {
                if (dy == std::numeric_limits<double>::infinity()) touched.push_back(y);
                dy = nd;
                via[static_cast<std::size_t>(y)] = f;
                heap.emplace(nd, y);
            }
        }
    }
    std::vector<int> cycle;
    if (reached) {
        length = dist[static_cast<std::size_t>(v)] +
                 (g.points[static_cast<std::size_t>(u)] - g.points[static_cast<std::size_t>(v)]).norm();
        cycle.push_back(e);
        for (int x = v; x != u;) {
            const int f = via[static_cast<std::size_t>(x)];
            cycle.push_back(f);
            const auto [a, b] = g.edges[static_cast<std::size_t>(f)];
            x = a == x ? b : a;
        }
    }
    for (int x : touched) dist[static_cast<std::size_t>(x)] = std::numeric_limits<double>::infinity();
    touched.clear();
    return cycle;
}

// Skeleton distances from `from` along the edges (Dijkstra), settled up to `horizon`: every
// point within it gets its distance, their neighbours an upper bound, and `touched` every point
// given one (for the caller to reset `dist`, which starts and ends all infinite). Stops once
// `stop` is settled within the horizon; returns whether it was.
bool distances_within(const SkeletonGraph& g, const Adjacency& adj, int from, double horizon, std::vector<double>& dist,
                      std::vector<int>& touched, int stop = -1) {
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
    dist[static_cast<std::size_t>(from)] = 0;
    touched.push_back(from);
    heap.emplace(0.0, from);
    while (!heap.empty()) {
        const auto [d, x] = heap.top();
        heap.pop();
        if (d > dist[static_cast<std::size_t>(x)] || d > horizon) continue;
        if (x == stop) return true;
        for (const auto& [y, e] : adj.inc[static_cast<std::size_t>(x)]) {
            const double nd =
                d + (g.points[static_cast<std::size_t>(x)] - g.points[static_cast<std::size_t>(y)]).norm();
            if (nd < dist[static_cast<std::size_t>(y)]) {
                if (dist[static_cast<std::size_t>(y)] == std::numeric_limits<double>::infinity()) touched.push_back(y);
                dist[static_cast<std::size_t>(y)] = nd;
                heap.emplace(nd, y);
            }
        }
    }
    return false;
}

// The fraction of the cycle's spanning fan (triangles from the centroid of its edge midpoints)
// outside the object, by area: samples every half voxel along the spoke to each edge's midpoint,
// weighted by the segment's length and the distance from the centroid.
double outside_fraction(const SkeletonGraph& g, const std::vector<int>& cycle, const VoxelTopology& topo,
                        const GridGeometry& geom) {
    Vec c = Vec::Zero();
    double total_len = 0;
    for (int e : cycle) {
        const auto [a, b] = g.edges[static_cast<std::size_t>(e)];
        const double len = (g.points[static_cast<std::size_t>(a)] - g.points[static_cast<std::size_t>(b)]).norm();
        c += len * 0.5 * (g.points[static_cast<std::size_t>(a)] + g.points[static_cast<std::size_t>(b)]);
        total_len += len;
    }
    if (total_len <= 0) return 0.0;
    c /= total_len;
    double out = 0, all = 0;
    for (int e : cycle) {
        const auto [a, b] = g.edges[static_cast<std::size_t>(e)];
        const Vec pa = g.points[static_cast<std::size_t>(a)], pb = g.points[static_cast<std::size_t>(b)];
        const Vec m = 0.5 * (pa + pb);
        const double len = (pa - pb).norm();
        const int steps = std::max(1, static_cast<int>(std::ceil((m - c).norm() / 0.5)));
        for (int s = 0; s < steps; ++s) {
            const double t = (s + 0.5) / steps;
            const Vec q = c + t * (m - c);
            const double w = len * t;
            all += w;
            if (topo.component_at(geom, q) < 0) out += w;
        }
    }
    return all > 0 ? out / all : 0.0;
}

}  // namespace

std::size_t simplify_edges(SkeletonGraph& g) {
    std::set<std::pair<int, int>> seen;
    std::vector<std::pair<int, int>> kept;
    kept.reserve(g.edges.size());
    for (const auto& [u, v] : g.edges) {
        if (u == v) continue;
        if (seen.insert(std::minmax(u, v)).second) kept.emplace_back(u, v);
    }
    const std::size_t removed = g.edges.size() - kept.size();
    g.edges = std::move(kept);
    return removed;
}

// E − V + components per object component, summed over its skeleton pieces: an edge closing a
// cycle adds a ring.
std::vector<long> rings_by_owner(const SkeletonGraph& g, const std::vector<int>& owner, std::size_t components) {
    std::vector<long> rings(components, 0);
    UnionFind uf(g.points.size());
    for (const auto& [u, v] : g.edges) {
        if (!uf.unite(static_cast<std::size_t>(u), static_cast<std::size_t>(v)) &&
            owner[static_cast<std::size_t>(u)] >= 0)
            ++rings[static_cast<std::size_t>(owner[static_cast<std::size_t>(u)])];
    }
    return rings;
}

std::vector<long> rings_per_component(const SkeletonGraph& g, const VoxelTopology& topo, const GridGeometry& geom) {
    return rings_by_owner(g, point_owner(g, topo, geom), topo.components.size());
}

// Per object component: its voxel genus less the rings its skeleton has.
static std::vector<long> ring_deficit(const SkeletonGraph& g, const std::vector<int>& owner,
                                      const VoxelTopology& topo) {
    std::vector<long> deficit = rings_by_owner(g, owner, topo.components.size());
    for (std::size_t c = 0; c < deficit.size(); ++c) deficit[c] = topo.components[c].genus - deficit[c];
    return deficit;
}

void RingOptions::validate() const {
    check_range("rings tunnel_fraction", tunnel_fraction, 0.0, 1.0);
    check_range("rings close_reach", close_reach, 0.0, 1000.0);
    check_range("rings step", step, 0.01, 10.0);
}

namespace {

// Rings of skeleton pieces outside every component: never real tunnels.
std::size_t orphan_rings(const SkeletonGraph& g, const std::vector<int>& owner) {
    UnionFind uf(g.points.size());
    std::size_t rings = 0;
    for (const auto& [u, v] : g.edges)
        if (!uf.unite(static_cast<std::size_t>(u), static_cast<std::size_t>(v)) &&
            owner[static_cast<std::size_t>(u)] < 0)
            ++rings;
    return rings;
}

// The edges of a BFS forest of the graph.
std::vector<std::uint8_t> bfs_forest(const SkeletonGraph& g, const Adjacency& adj) {
    const std::size_t n = g.points.size();
    std::vector<std::uint8_t> tree(g.edges.size(), 0), seen(n, 0);
    std::queue<int> q;
    for (std::size_t s = 0; s < n; ++s) {
        if (seen[s]) continue;
        seen[s] = 1;
        q.push(static_cast<int>(s));
        while (!q.empty()) {
            const int x = q.front();
            q.pop();
            for (const auto& [y, e] : adj.inc[static_cast<std::size_t>(x)]) {
                if (seen[static_cast<std::size_t>(y)]) continue;
                seen[static_cast<std::size_t>(y)] = 1;
                tree[static_cast<std::size_t>(e)] = 1;
                q.push(y);
            }
        }
    }
    return tree;
}

// What break_false_rings decides on: each point's component, its rings and its genus.
struct RingBudget {
    const std::vector<int>& owner;
    std::vector<long> before;  // rings per component
    std::vector<long> budget;  // genus per component
    //! Whether edge e lies in a component with more rings than its genus (or in none).
    bool limited(const SkeletonGraph& g, std::size_t e) const {
        const int c = owner[static_cast<std::size_t>(g.edges[e].first)];
        return c < 0 || before[static_cast<std::size_t>(c)] > budget[static_cast<std::size_t>(c)];
    }
};

// Candidates: the shortest cycle through each edge off a BFS forest, in components with excess.
// Nothing to keep in a component of genus 0 (a bowl's net): no candidates to look for there.
// Ordered tunnels first, shortest first; then the rest, most enclosing first; ties kept in order.
std::vector<Candidate> ring_candidates(const SkeletonGraph& g, const RingBudget& rb, const VoxelTopology& topo,
                                       const GridGeometry& geom, double tunnel_fraction) {
    const std::size_t n = g.points.size();
    const Adjacency adj(g);
    const std::vector<std::uint8_t> tree = bfs_forest(g, adj);
    std::vector<double> dist(n, std::numeric_limits<double>::infinity());
    std::vector<int> via(n, -1), touched;
    std::vector<Candidate> cands;
    for (std::size_t e = 0; e < g.edges.size(); ++e) {
        if (tree[e]) continue;
        const int c = rb.owner[static_cast<std::size_t>(g.edges[e].first)];
        if (c < 0 || !rb.limited(g, e) || rb.budget[static_cast<std::size_t>(c)] == 0) continue;
        Candidate cand;
        cand.edges = shortest_cycle(g, adj, static_cast<int>(e), dist, via, touched, cand.length);
        if (cand.edges.empty()) continue;
        cand.outside = outside_fraction(g, cand.edges, topo, geom);
        cand.tunnel = cand.outside >= tunnel_fraction;
        cands.push_back(std::move(cand));
    }
    std::stable_sort(cands.begin(), cands.end(), [](const Candidate& x, const Candidate& y) {
        if (x.tunnel != y.tunnel) return x.tunnel;
        if (x.tunnel) return x.length < y.length;
        return x.outside > y.outside;
    });
    return cands;
}

// Keeps cycles that add exactly one independent cycle to those kept, up to each budget; the kept
// edges.
std::vector<std::uint8_t> keep_cycles(const SkeletonGraph& g, const std::vector<Candidate>& cands, const RingBudget& rb,
                                      bool keep_others, RingBreaking& r) {
    std::vector<std::uint8_t> keep_edge(g.edges.size(), 0);
    UnionFind kept_uf(g.points.size());
    std::vector<long> kept(rb.budget.size(), 0);
    auto edge = [&](int e) { return g.edges[static_cast<std::size_t>(e)]; };
    for (const auto& cand : cands) {
        const auto c = static_cast<std::size_t>(rb.owner[static_cast<std::size_t>(edge(cand.edges[0]).first)]);
        if (kept[c] >= rb.budget[c] || (!cand.tunnel && !keep_others)) continue;
        UnionFind trial = kept_uf;
        int closed = 0;
        for (int e : cand.edges)
            closed += !keep_edge[static_cast<std::size_t>(e)] &&
                      !trial.unite(static_cast<std::size_t>(edge(e).first), static_cast<std::size_t>(edge(e).second));
        if (closed != 1) continue;
        kept_uf = std::move(trial);
        for (int e : cand.edges) keep_edge[static_cast<std::size_t>(e)] = 1;
        ++kept[c];
        ++(cand.tunnel ? r.tunnels_kept : r.others_kept);
    }
    return keep_edge;
}

// The kept cycles' edges, then a maximum spanning forest by inscribed radius at the edge's
// midpoint, in components with excess; everything in the others stays.
std::vector<std::pair<int, int>> spanning_forest(const SkeletonGraph& g, std::vector<std::uint8_t> keep_edge,
                                                 const RingBudget& rb, const GridGeometry& geom,
                                                 const std::vector<float>& distance) {
    std::vector<std::size_t> rest;
    for (std::size_t e = 0; e < g.edges.size(); ++e) {
        const bool limited = rb.limited(g, e);
        if (!keep_edge[e] && limited) rest.push_back(e);
        if (!limited) keep_edge[e] = 1;
    }
    std::vector<double> radius(g.edges.size(), 0.0);
    for (std::size_t e : rest) {
        const auto [u, v] = g.edges[e];
        radius[e] = interpolated_distance(
            geom, distance, 0.5 * (g.points[static_cast<std::size_t>(u)] + g.points[static_cast<std::size_t>(v)]));
    }
    std::stable_sort(rest.begin(), rest.end(), [&](std::size_t a, std::size_t b) { return radius[a] > radius[b]; });
    UnionFind forest(g.points.size());
    auto join = [&](std::size_t e) {
        return forest.unite(static_cast<std::size_t>(g.edges[e].first), static_cast<std::size_t>(g.edges[e].second));
    };
    for (std::size_t e = 0; e < g.edges.size(); ++e)
        if (keep_edge[e]) join(e);
    for (std::size_t e : rest)
        if (join(e)) keep_edge[e] = 1;
    std::vector<std::pair<int, int>> edges;
    for (std::size_t e = 0; e < g.edges.size(); ++e)
        if (keep_edge[e]) edges.push_back(g.edges[e]);
    return edges;
}

}  // namespace

RingBreaking break_false_rings(SkeletonGraph& g, const VoxelTopology& topo, const GridGeometry& geom,
                               const std::vector<float>& distance, const RingOptions& o) {
    o.validate();
    RingBreaking r;
    simplify_edges(g);
    const std::vector<int> owner = point_owner(g, topo, geom);
    RingBudget rb{owner, rings_by_owner(g, owner, topo.components.size()), {}};
    for (long k : rb.before) r.rings_before += k;
    bool excess = false;
    for (const auto& c : topo.components) rb.budget.push_back(c.genus);
    for (std::size_t c = 0; c < rb.budget.size(); ++c) excess = excess || rb.before[c] > rb.budget[c];
    if (!excess && orphan_rings(g, owner) == 0) {
        r.rings_after = r.rings_before;
        return r;
    }
    const std::vector<Candidate> cands = ring_candidates(g, rb, topo, geom, o.tunnel_fraction);
    std::vector<std::pair<int, int>> edges =
        spanning_forest(g, keep_cycles(g, cands, rb, o.keep_others, r), rb, geom, distance);
    r.edges_removed = g.edges.size() - edges.size();
    g.edges = std::move(edges);
    for (long k : rings_per_component(g, topo, geom)) r.rings_after += k;
    return r;
}

namespace {

// Whether the segment from a to b stays strictly inside the object's voxels.
bool segment_inside(const Vec& a, const Vec& b, const VoxelTopology& topo, const GridGeometry& geom) {
    const double d = (b - a).norm();
    bool inside = true;
    for (double u = 0; u <= 1.0 && inside; u += 0.5 / std::max(d, 0.5)) {
        const Vec p = a + u * (b - a);
        const int i = static_cast<int>(std::lround(p.x())), j = static_cast<int>(std::lround(p.y())),
                  k = static_cast<int>(std::lround(p.z()));
        inside = geom.contains(i, j, k) && topo.label[geom.index(i, j, k)] >= 0;
    }
    return inside;
}

struct Join {
    double length;
    int from, to;
};

// For terminal point t: the nearest point of its component within reach that sees it through the
// object and lies far from it along the skeleton (not on its own branch); `dist` holds the
// skeleton distances from t.
std::optional<Join> nearest_join(const SkeletonGraph& g, const Adjacency& adj, const std::vector<int>& owner,
                                 const std::vector<double>& dist, std::size_t t, double reach,
                                 const VoxelTopology& topo, const GridGeometry& geom) {
    int best = -1;
    double best_d = reach;
    for (std::size_t q = 0; q < g.points.size(); ++q) {
        if (q == t || adj.inc[q].empty() || owner[q] != owner[t]) continue;
        const double d = (g.points[q] - g.points[t]).norm();
        if (d >= best_d || dist[q] <= 4.0 * d + reach) continue;
        if (!segment_inside(g.points[t], g.points[q], topo, geom)) continue;
        best_d = d;
        best = static_cast<int>(q);
    }
    if (best < 0) return std::nullopt;
    return Join{best_d, static_cast<int>(t), best};
}

// Whether the cycle closed by the graph's last edge encircles a tunnel.
bool closes_tunnel(const SkeletonGraph& trial, const VoxelTopology& topo, const GridGeometry& geom,
                   double tunnel_fraction, std::vector<int>& scratch) {
    const Adjacency trial_adj(trial);
    std::vector<double> d2(trial.points.size(), std::numeric_limits<double>::infinity());
    std::vector<int> via2(trial.points.size(), -1);
    double length = 0;
    const std::vector<int> cycle =
        shortest_cycle(trial, trial_adj, static_cast<int>(trial.edges.size()) - 1, d2, via2, scratch, length);
    return !cycle.empty() && outside_fraction(trial, cycle, topo, geom) >= tunnel_fraction;
}

// A straight skeleton curve from point `from` to `to`, a point every `step`, so that later stages
// see an ordinary skeleton curve.
void add_straight_curve(SkeletonGraph& g, int from, int to, double length, double step) {
    const Vec a = g.points[static_cast<std::size_t>(from)], b = g.points[static_cast<std::size_t>(to)];
    const int pieces = std::max(1, static_cast<int>(std::ceil(length / step)));
    int prev = from;
    for (int k = 1; k < pieces; ++k) {
        const int id = static_cast<int>(g.points.size());
        g.points.push_back(a + (b - a) * (static_cast<double>(k) / pieces));
        g.critical_point.push_back(-1);
        g.edges.emplace_back(prev, id);
        prev = id;
    }
    g.edges.emplace_back(prev, to);
}

}  // namespace

std::size_t close_missing_tunnels(SkeletonGraph& g, const VoxelTopology& topo, const GridGeometry& geom,
                                  const std::vector<float>& distance, const RingOptions& o) {
    o.validate();
    const std::vector<int> owner = point_owner(g, topo, geom);
    std::vector<long> deficit = ring_deficit(g, owner, topo);
    if (std::none_of(deficit.begin(), deficit.end(), [](long d) { return d > 0; })) return 0;
    const std::size_t n = g.points.size();
    Adjacency adj(g);
    std::vector<Join> joins;
    std::vector<double> dist(n, std::numeric_limits<double>::infinity());
    for (std::size_t t = 0; t < n; ++t) {
        if (adj.inc[t].size() != 1 || owner[t] < 0 || deficit[static_cast<std::size_t>(owner[t])] <= 0) continue;
        const double reach = o.close_reach * std::max(1.0, distance_at(geom, distance, g.points[t]));
        // Skeleton distances from t, far enough to tell near points along its own branch.
        std::vector<int> touched;
        distances_within(g, adj, static_cast<int>(t), 4.0 * reach, dist, touched);
        if (auto j = nearest_join(g, adj, owner, dist, t, reach, topo, geom)) joins.push_back(*j);
        for (int x : touched) dist[static_cast<std::size_t>(x)] = std::numeric_limits<double>::infinity();
    }
    std::stable_sort(joins.begin(), joins.end(), [](const Join& a, const Join& b) { return a.length < b.length; });
    std::size_t made = 0;
    std::vector<int> scratch;
    for (const Join& j : joins) {
        const auto c = static_cast<std::size_t>(owner[static_cast<std::size_t>(j.from)]);
        if (deficit[c] <= 0 || adj.inc[static_cast<std::size_t>(j.from)].size() != 1) continue;
        // The cycle the join would close: the join itself and the skeleton path back.
        SkeletonGraph trial = g;
        trial.edges.emplace_back(j.from, j.to);
        if (!closes_tunnel(trial, topo, geom, o.tunnel_fraction, scratch)) continue;
        add_straight_curve(g, j.from, j.to, j.length, o.step);
        adj = Adjacency(g);
        --deficit[c];
        ++made;
    }
    return made;
}

namespace {

struct MedialContact {
    double cost;
    std::size_t v, w;
};

// The cheapest contact of the medial regions per pair of skeleton points, in components short of
// rings; cheapest first, ties by voxel.
std::vector<MedialContact> medial_contacts(const MedialRegions& m, const std::vector<int>& owner,
                                           const std::vector<long>& deficit, const GridGeometry& geom,
                                           const std::vector<float>& distance) {
    std::unordered_map<std::uint64_t, MedialContact> best;
    auto consider = [&](std::size_t v, std::size_t w) {
        const int p = m.source[v], q = m.source[w];
        if (q < 0 || q == p || owner[static_cast<std::size_t>(q)] != owner[static_cast<std::size_t>(p)]) return;
        const double c = m.cost[v] + m.cost[w] + medial_step(geom, distance, v, w);
        const auto key =
            (static_cast<std::uint64_t>(std::min(p, q)) << 32) | static_cast<std::uint64_t>(std::max(p, q));
        auto it = best.find(key);
        if (it == best.end() || c < it->second.cost || (c == it->second.cost && v < it->second.v))
            best[key] = {c, v, w};
    };
    for (std::size_t v = 0; v < m.source.size(); ++v) {
        const int p = m.source[v];
        if (p < 0 || owner[static_cast<std::size_t>(p)] < 0 ||
            deficit[static_cast<std::size_t>(owner[static_cast<std::size_t>(p)])] <= 0)
            continue;
        const auto [i, j, k] = geom.coords(v);
        for (std::size_t n = 13; n < 26; ++n) {  // the 13 later neighbours
            const auto& d = kAllNeighbours[n];
            if (geom.contains(i + d[0], j + d[1], k + d[2])) consider(v, geom.index(i + d[0], j + d[1], k + d[2]));
        }
    }
    std::vector<MedialContact> contacts;
    contacts.reserve(best.size());
    for (const auto& [key, c] : best) contacts.push_back(c);
    std::sort(contacts.begin(), contacts.end(), [](const MedialContact& a, const MedialContact& b) {
        return a.cost != b.cost ? a.cost < b.cost : a.v != b.v ? a.v < b.v : a.w < b.w;
    });
    return contacts;
}

Vec voxel_centre(const GridGeometry& geom, std::size_t v) {
    const auto c = geom.coords(v);
    return Vec(c[0], c[1], c[2]);
}

}  // namespace

std::size_t thread_missing_tunnels(SkeletonGraph& g, const VoxelTopology& topo, const GridGeometry& geom,
                                   const std::vector<std::uint8_t>& interior, const std::vector<float>& distance,
                                   const RingOptions& o) {
    o.validate();
    const std::vector<int> owner = point_owner(g, topo, geom);
    std::vector<long> deficit = ring_deficit(g, owner, topo);
    if (std::none_of(deficit.begin(), deficit.end(), [](long d) { return d > 0; })) return 0;
    const MedialRegions m = medial_regions(g, geom, interior, distance);
    const std::vector<MedialContact> contacts = medial_contacts(m, owner, deficit, geom, distance);
    std::size_t made = 0, far = 0;
    double best_fan = 0.0;
    std::vector<double> dist(g.points.size(), std::numeric_limits<double>::infinity());
    std::vector<int> via, scratch;
    Adjacency adj(g);
    for (const MedialContact& ct : contacts) {
        const int p = m.source[ct.v], q = m.source[ct.w];
        const auto c = static_cast<std::size_t>(owner[static_cast<std::size_t>(p)]);
        if (deficit[c] <= 0) continue;
        const Vec cv = voxel_centre(geom, ct.v), cw = voxel_centre(geom, ct.w);
        const double path = (g.points[static_cast<std::size_t>(p)] - cv).norm() + (cv - cw).norm() +
                            (cw - g.points[static_cast<std::size_t>(q)]).norm();
        // Is q within the horizon of p along the skeleton?
        dist.resize(g.points.size(), std::numeric_limits<double>::infinity());
        std::vector<int> touched;
        const bool near = distances_within(g, adj, p, 1.5 * path + 4.0, dist, touched, q);
        for (int x : touched) dist[static_cast<std::size_t>(x)] = std::numeric_limits<double>::infinity();
        if (near) continue;
        // The cycle the path would close must encircle a tunnel.
        SkeletonGraph trial = g;
        add_medial_path(trial, geom, m, ct.v, ct.w);
        const Adjacency trial_adj(trial);
        std::vector<double> d2(trial.points.size(), std::numeric_limits<double>::infinity());
        via.assign(trial.points.size(), -1);
        double length = 0;
        const std::vector<int> cycle =
            shortest_cycle(trial, trial_adj, static_cast<int>(trial.edges.size()) - 1, d2, via, scratch, length);
        ++far;
        const double fan = cycle.empty() ? 0.0 : outside_fraction(trial, cycle, topo, geom);
        best_fan = std::max(best_fan, fan);
        if (fan < o.tunnel_fraction) continue;
        g = std::move(trial);
        adj = Adjacency(g);
        --deficit[c];
        ++made;
    }
    spdlog::debug(
        "thread_missing_tunnels: {} contacts, {} far along the skeleton, {} threaded, largest fan outside {:.3f}",
        contacts.size(), far, made, best_fan);
    return made;
}

}  // namespace skelseg
