#include "skeleton/skeleton_graph.hpp"
#include "skeleton/detail/skeleton_graph.hpp"

#include "core/union_find.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <optional>
#include <tuple>

namespace skelseg {

namespace {

// What avgH sums: the graph's neighbours, its points with edges, and the points hops are
// counted to (all of them up to exact_limit, an even sample beyond).
struct HopProblem {
    std::vector<std::vector<int>> adj;
    std::vector<int> used, targets;
};

HopProblem hop_problem(const SkeletonGraph& g, std::size_t exact_limit) {
    HopProblem h;
    const std::size_t n = g.points.size();
    h.adj.resize(n);
    for (const auto& [u, v] : g.edges) {
        h.adj[static_cast<std::size_t>(u)].push_back(v);
        h.adj[static_cast<std::size_t>(v)].push_back(u);
    }
    for (std::size_t i = 0; i < n; ++i)
        if (!h.adj[i].empty()) h.used.push_back(static_cast<int>(i));
    const std::size_t stride = std::max<std::size_t>(1, (h.used.size() + exact_limit - 1) / exact_limit);
    for (std::size_t i = 0; i < h.used.size(); i += stride) h.targets.push_back(h.used[i]);
    return h;
}

// Per point: the hops to the targets of its component, summed, and how many targets that is.
struct HopSums {
    std::vector<long long> total, count;
};

// By a breadth-first search from every target (any graph). Exact integer sums in any order: the
// same result at any thread count.
HopSums hop_sums_by_search(const HopProblem& h, std::size_t n) {
    tbb::enumerable_thread_specific<std::vector<long long>> sums(std::vector<long long>(n, 0));
    tbb::enumerable_thread_specific<std::vector<long long>> counts(std::vector<long long>(n, 0));
    // Each thread's BFS buffers, reused from target to target: every point enters the queue at
    // most once, so the queue is a vector read from its front.
    struct Search {
        std::vector<int> hop, queue;
    };
    tbb::enumerable_thread_specific<Search> searches;
    tbb::parallel_for(std::size_t{0}, h.targets.size(), [&](std::size_t t) {
        auto& s = sums.local();
        auto& c = counts.local();
        Search& b = searches.local();
        b.hop.assign(n, -1);
        b.queue.clear();
        b.queue.push_back(h.targets[t]);
        b.hop[static_cast<std::size_t>(h.targets[t])] = 0;
        for (std::size_t head = 0; head < b.queue.size(); ++head) {
            const int u = b.queue[head];
            s[static_cast<std::size_t>(u)] += b.hop[static_cast<std::size_t>(u)];
            ++c[static_cast<std::size_t>(u)];
            for (int v : h.adj[static_cast<std::size_t>(u)])
                if (b.hop[static_cast<std::size_t>(v)] < 0) {
                    b.hop[static_cast<std::size_t>(v)] = b.hop[static_cast<std::size_t>(u)] + 1;
                    b.queue.push_back(v);
                }
        }
    });
    HopSums out{std::vector<long long>(n, 0), std::vector<long long>(n, 0)};
    for (const auto& s : sums)
        for (std::size_t i = 0; i < n; ++i) out.total[i] += s[i];
    for (const auto& c : counts)
        for (std::size_t i = 0; i < n; ++i) out.count[i] += c[i];
    return out;
}

// The same sums on a forest, in linear time: in a tree the hops from a point to the targets are
// its parent's sum, one less for each target in the point's subtree and one more for each other
// target. Empty when the graph has a cycle (or an edge twice, or a loop).
std::optional<HopSums> hop_sums_on_forest(const HopProblem& h, std::size_t n, std::size_t edges) {
    std::vector<int> parent(n, -2), order, root_of(n, -1);
    order.reserve(h.used.size());
    std::size_t trees = 0;
    for (int r : h.used) {
        if (parent[static_cast<std::size_t>(r)] != -2) continue;
        ++trees;
        parent[static_cast<std::size_t>(r)] = -1;
        root_of[static_cast<std::size_t>(r)] = r;
        order.push_back(r);
        for (std::size_t head = order.size() - 1; head < order.size(); ++head) {  // breadth first
            const int u = order[head];
            for (int v : h.adj[static_cast<std::size_t>(u)])
                if (parent[static_cast<std::size_t>(v)] == -2) {
                    parent[static_cast<std::size_t>(v)] = u;
                    root_of[static_cast<std::size_t>(v)] = r;
                    order.push_back(v);
                }
        }
    }
    if (edges + trees != h.used.size()) return std::nullopt;  // not a forest
    std::vector<long long> below(n, 0), down(n, 0);           // targets in the subtree, their hops
    for (int t : h.targets) below[static_cast<std::size_t>(t)] = 1;
    for (auto it = order.rbegin(); it != order.rend(); ++it) {
        const auto u = static_cast<std::size_t>(*it);
        if (parent[u] < 0) continue;
        below[static_cast<std::size_t>(parent[u])] += below[u];
        down[static_cast<std::size_t>(parent[u])] += down[u] + below[u];
    }
    HopSums out{std::vector<long long>(n, 0), std::vector<long long>(n, 0)};
    for (int v : order) {
        const auto u = static_cast<std::size_t>(v);
        const long long in_tree = below[static_cast<std::size_t>(root_of[u])];
        out.count[u] = in_tree;
        out.total[u] =
            parent[u] < 0 ? down[u] : out.total[static_cast<std::size_t>(parent[u])] - below[u] + (in_tree - below[u]);
    }
    return out;
}

std::vector<double> mean_of(const HopProblem& h, const HopSums& sums, std::size_t n) {
    std::vector<double> mean(n, 0.0);
    for (int i : h.used) {
        const auto ui = static_cast<std::size_t>(i);
        mean[ui] = sums.count[ui] ? static_cast<double>(sums.total[ui]) / static_cast<double>(sums.count[ui]) : 0.0;
    }
    return mean;
}

std::vector<double> mean_hops_of(const SkeletonGraph& g, std::size_t exact_limit, bool forest_sums) {
    const std::size_t n = g.points.size();
    const HopProblem h = hop_problem(g, exact_limit);
    if (h.used.empty()) return std::vector<double>(n, 0.0);
    if (forest_sums)
        if (auto sums = hop_sums_on_forest(h, n, g.edges.size())) return mean_of(h, *sums, n);
    return mean_of(h, hop_sums_by_search(h, n), n);
}

}  // namespace

std::vector<double> mean_hops(const SkeletonGraph& g, std::size_t exact_limit) {
    return mean_hops_of(g, exact_limit, true);
}

std::vector<double> detail::mean_hops_by_search(const SkeletonGraph& g, std::size_t exact_limit) {
    return mean_hops_of(g, exact_limit, false);
}

SkeletonAnalysis analyze_skeleton(const SkeletonGraph& g, std::size_t exact_limit) {
    return analyze_skeleton(g, mean_hops(g, exact_limit));
}

namespace {

// Degrees and node types; the points with an edge.
std::vector<int> classify_nodes(const SkeletonGraph& g, SkeletonAnalysis& a) {
    const std::size_t n = g.points.size();
    a.degree.assign(n, 0);
    for (const auto& [u, v] : g.edges) {
        ++a.degree[static_cast<std::size_t>(u)];
        ++a.degree[static_cast<std::size_t>(v)];
    }
    a.node_type.resize(n);
    std::vector<int> used;
    for (std::size_t i = 0; i < n; ++i) {
        const int d = a.degree[i];
        a.node_type[i] = d == 0   ? NodeType::Isolated
                         : d == 1 ? NodeType::Terminal
                         : d == 2 ? NodeType::Common
                                  : NodeType::Branch;
        if (d > 0) used.push_back(static_cast<int>(i));
    }
    return used;
}

// Branches: maximal chains between feature points (degree ≠ 2), then pure rings.
class BranchWalker {
public:
    BranchWalker(const SkeletonGraph& g, SkeletonAnalysis& a)
        : a_(a), inc_(g.points.size()), edge_seen_(g.edges.size(), 0) {
        for (std::size_t e = 0; e < g.edges.size(); ++e) {
            inc_[static_cast<std::size_t>(g.edges[e].first)].emplace_back(g.edges[e].second, static_cast<int>(e));
            inc_[static_cast<std::size_t>(g.edges[e].second)].emplace_back(g.edges[e].first, static_cast<int>(e));
        }
    }
    //! Every branch starting at point i along an edge not yet walked.
    void walk_from(int i, bool ring) {
        for (const auto& [w, e] : inc_[static_cast<std::size_t>(i)])
            if (!edge_seen_[static_cast<std::size_t>(e)]) {
                SkeletonBranch b = walk(i, e, w);
                b.ring = ring;
                finish(b);
            }
    }

private:
    SkeletonBranch walk(int start, int first_edge, int next) {
        SkeletonBranch b;
        b.points = {start};
        edge_seen_[static_cast<std::size_t>(first_edge)] = 1;
        int cur = next;
        while (true) {
            b.points.push_back(cur);
            if (a_.degree[static_cast<std::size_t>(cur)] != 2 || cur == start) break;
            const auto& inc = inc_[static_cast<std::size_t>(cur)];
            auto it = std::find_if(inc.begin(), inc.end(),
                                   [&](const auto& we) { return !edge_seen_[static_cast<std::size_t>(we.second)]; });
            if (it == inc.end()) break;
            edge_seen_[static_cast<std::size_t>(it->second)] = 1;
            cur = it->first;
        }
        return b;
    }
    void finish(SkeletonBranch& b) {
        const int s = b.points.front(), t = b.points.back();
        const bool st = a_.degree[static_cast<std::size_t>(s)] == 1, tt = a_.degree[static_cast<std::size_t>(t)] == 1;
        b.type = b.ring       ? BranchType::BetweenBranchNodes
                 : (st && tt) ? BranchType::BetweenTerminals
                 : (st || tt) ? BranchType::TerminalToBranchNode
                              : BranchType::BetweenBranchNodes;
        double c = 0;
        for (int p : b.points) c += a_.centricity[static_cast<std::size_t>(p)];
        b.priority = static_cast<int>(b.type) + c / static_cast<double>(b.points.size());
        a_.branches.push_back(std::move(b));
    }

    SkeletonAnalysis& a_;
    std::vector<std::vector<std::pair<int, int>>> inc_;  // (neighbour, edge id)
    std::vector<std::uint8_t> edge_seen_;
};

using Links = std::vector<std::vector<std::pair<int, std::size_t>>>;  // per node: (node, branch)

// One DFS of Tarjan's low-link from `start`: a branch that closes a cycle, or a tree branch below
// which something reaches above it, is on a cycle.
void mark_cycles_from(std::size_t start, const Links& links, std::vector<int>& order, std::vector<int>& low,
                      int& counter, std::vector<SkeletonBranch>& branches) {
    // Iterative DFS: (node, branch it was entered by, next neighbour to look at).
    std::vector<std::tuple<int, std::size_t, std::size_t>> stack{{static_cast<int>(start), SIZE_MAX, 0}};
    order[start] = low[start] = counter++;
    while (!stack.empty()) {
        auto& [u, via, next] = stack.back();
        const auto uu = static_cast<std::size_t>(u);
        if (next < links[uu].size()) {
            const auto [w, b] = links[uu][next++];
            const auto ww = static_cast<std::size_t>(w);
            if (b == via) continue;
            if (order[ww] < 0) {
                order[ww] = low[ww] = counter++;
                stack.emplace_back(w, b, 0);
            } else {  // a branch closing a cycle
                low[uu] = std::min(low[uu], order[ww]);
                branches[b].on_cycle = true;
            }
            continue;
        }
        const auto done = static_cast<std::size_t>(u);
        const std::size_t entered = via;
        stack.pop_back();
        if (stack.empty()) break;
        const auto parent = static_cast<std::size_t>(std::get<0>(stack.back()));
        low[parent] = std::min(low[parent], low[done]);
        // The branch into `done` is a bridge unless something below it reaches above it.
        if (low[done] <= order[parent]) branches[entered].on_cycle = true;
    }
}

// Branches on cycles: the non-bridges of the multigraph whose nodes are feature points and whose
// edges are branches (Tarjan's low-link, by edge so parallel branches count).
void mark_cycle_branches(std::size_t n, std::vector<SkeletonBranch>& branches) {
    std::vector<int> node_of(n, -1);
    Links links;
    auto node = [&](int p) {
        int& id = node_of[static_cast<std::size_t>(p)];
        if (id < 0) {
            id = static_cast<int>(links.size());
            links.emplace_back();
        }
        return id;
    };
    for (std::size_t b = 0; b < branches.size(); ++b) {
        auto& br = branches[b];
        const int u = br.ring ? -1 : node(br.points.front()), v = br.ring ? -1 : node(br.points.back());
        if (br.ring || u == v) {
            br.on_cycle = true;
            continue;
        }
        links[static_cast<std::size_t>(u)].emplace_back(v, b);
        links[static_cast<std::size_t>(v)].emplace_back(u, b);
    }
    std::vector<int> order(links.size(), -1), low(links.size(), 0);
    int counter = 0;
    for (std::size_t start = 0; start < links.size(); ++start)
        if (order[start] < 0) mark_cycles_from(start, links, order, low, counter, branches);
}

}  // namespace

SkeletonAnalysis analyze_skeleton(const SkeletonGraph& g, const std::vector<double>& hops) {
    SkeletonAnalysis a;
    const std::size_t n = g.points.size();
    const std::vector<int> used = classify_nodes(g, a);
    UnionFind uf(n);
    for (const auto& [u, v] : g.edges) uf.unite(static_cast<std::size_t>(u), static_cast<std::size_t>(v));
    std::vector<std::uint8_t> root(n, 0);
    for (int i : used) root[uf.find(static_cast<std::size_t>(i))] = 1;
    a.components = static_cast<std::size_t>(std::count(root.begin(), root.end(), 1));
    a.rings = static_cast<long>(g.edges.size()) - static_cast<long>(used.size()) + static_cast<long>(a.components);

    a.centricity.assign(n, 0.0);
    double largest = 0;
    for (int i : used) largest = std::max(largest, hops[static_cast<std::size_t>(i)]);
    if (largest > 0)
        for (int i : used) a.centricity[static_cast<std::size_t>(i)] = hops[static_cast<std::size_t>(i)] / largest;

    BranchWalker walker(g, a);
    for (int i : used)
        if (a.degree[static_cast<std::size_t>(i)] != 2) walker.walk_from(i, false);
    for (int i : used) walker.walk_from(i, true);
    mark_cycle_branches(n, a.branches);
    return a;
}

SkeletonGraph remove_points(const SkeletonGraph& g, const std::vector<std::uint8_t>& remove) {
    SkeletonGraph out;
    std::vector<int> map(g.points.size(), -1);
    for (std::size_t i = 0; i < g.points.size(); ++i)
        if (!remove[i]) {
            map[i] = static_cast<int>(out.points.size());
            out.points.push_back(g.points[i]);
            out.critical_point.push_back(g.critical_point[i]);
        }
    for (const auto& [u, v] : g.edges)
        if (map[static_cast<std::size_t>(u)] >= 0 && map[static_cast<std::size_t>(v)] >= 0)
            out.edges.emplace_back(map[static_cast<std::size_t>(u)], map[static_cast<std::size_t>(v)]);
    return out;
}

}  // namespace skelseg
