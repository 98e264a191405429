#include "graphcut/min_cut.hpp"

#include "core/clock.hpp"
#include "core/errors.hpp"

#include <fmt/format.h>
#include <maxflow/graph.h>

#include <numeric>
#include <stdexcept>

namespace skelseg {
namespace {

using Graph = maxflow::Graph<double, double, double>;

[[noreturn]] void maxflow_error(const char* msg) {
    throw std::runtime_error(fmt::format("maxflow: {}", msg));
}

}  // namespace

CutResult min_cut(const CutGraph& g) {
    const auto t0 = Clock::now();
    const int n = static_cast<int>(g.nodes);
    auto check = [&](int v, const char* what) {
        if (v < 0 || v >= n)
            throw InputError(fmt::format("{} node {} is out of range (the graph has {} nodes)", what, v, n));
    };
    std::vector<std::uint8_t> role(g.nodes, 0);  // 1 source, 2 sink
    for (int s : g.sources) {
        check(s, "source");
        role[static_cast<std::size_t>(s)] = 1;
    }
    for (int t : g.sinks) {
        check(t, "sink");
        if (role[static_cast<std::size_t>(t)] == 1)
            throw InputError(fmt::format("node {} is both a source and a sink", t));
        role[static_cast<std::size_t>(t)] = 2;
    }
    if (g.sources.empty() || g.sinks.empty()) throw InputError("a cut needs at least one source and one sink");
    // Hard constraints: a terminal capacity above every possible cut.
    const double total = std::accumulate(g.capacity.begin(), g.capacity.end(), 0.0);
    const double hard = 2.0 * total + 1.0;

    Graph graph(n, static_cast<int>(g.edges.size()), maxflow_error);
    graph.add_node(n);
    for (std::size_t e = 0; e < g.edges.size(); ++e) {
        const auto [a, b] = g.edges[e];
        check(a, "edge");
        check(b, "edge");
        const double c = g.capacity[e];
        if (!(c >= 0) || !std::isfinite(c)) throw InputError(fmt::format("edge {} has capacity {}", e, c));
        graph.add_edge(a, b, c, c);
    }
    for (int v = 0; v < n; ++v) {
        if (role[static_cast<std::size_t>(v)] == 1) graph.add_tweights(v, hard, 0);
        if (role[static_cast<std::size_t>(v)] == 2) graph.add_tweights(v, 0, hard);
    }
    CutResult r;
    r.value = graph.maxflow();
    r.source_side.resize(g.nodes);
    for (int v = 0; v < n; ++v)
        r.source_side[static_cast<std::size_t>(v)] = graph.what_segment(v) == Graph::SOURCE ? 1 : 0;
    for (std::size_t e = 0; e < g.edges.size(); ++e)
        if (r.source_side[static_cast<std::size_t>(g.edges[e].first)] !=
            r.source_side[static_cast<std::size_t>(g.edges[e].second)])
            r.cut_edges.push_back(e);
    r.seconds = seconds_since(t0);
    return r;
}

MeshCutGraph vertex_cut_graph(const TriMesh& mesh, const std::vector<double>& w, const std::vector<int>& sources,
                              const std::vector<int>& sinks, const std::vector<std::uint8_t>& active) {
    MeshCutGraph mg;
    mg.node_of.assign(mesh.n_vertices(), -1);
    for (auto v : mesh.vertices())
        if (active.empty() || active[static_cast<std::size_t>(v.idx())]) {
            mg.node_of[static_cast<std::size_t>(v.idx())] = static_cast<int>(mg.vertex_of.size());
            mg.vertex_of.push_back(v.idx());
        }
    mg.graph.nodes = mg.vertex_of.size();
    for (auto e : mesh.edges()) {
        const auto h = mesh.halfedge_handle(e, 0);
        const int a = mg.node_of[static_cast<std::size_t>(mesh.from_vertex_handle(h).idx())];
        const int b = mg.node_of[static_cast<std::size_t>(mesh.to_vertex_handle(h).idx())];
        if (a < 0 || b < 0) continue;
        mg.graph.edges.emplace_back(a, b);
        mg.graph.capacity.push_back(w[static_cast<std::size_t>(e.idx())]);
        mg.edge_of.push_back(e.idx());
    }
    auto to_nodes = [&](const std::vector<int>& vs, const char* what) {
        std::vector<int> out;
        for (int v : vs) {
            if (v < 0 || static_cast<std::size_t>(v) >= mesh.n_vertices())
                throw InputError(
                    fmt::format("{} vertex {} is out of range (the mesh has {} vertices)", what, v, mesh.n_vertices()));
            const int node = mg.node_of[static_cast<std::size_t>(v)];
            if (node < 0) throw InputError(fmt::format("{} vertex {} is outside the region being cut", what, v));
            out.push_back(node);
        }
        return out;
    };
    mg.graph.sources = to_nodes(sources, "source");
    mg.graph.sinks = to_nodes(sinks, "sink");
    return mg;
}

MeshCutGraph face_cut_graph(const TriMesh& mesh, const std::vector<double>& w, const std::vector<int>& sources,
                            const std::vector<int>& sinks) {
    MeshCutGraph mg;
    mg.graph.nodes = mesh.n_faces();
    for (auto e : mesh.edges()) {
        if (mesh.is_boundary(e)) continue;
        mg.graph.edges.emplace_back(mesh.face_handle(mesh.halfedge_handle(e, 0)).idx(),
                                    mesh.face_handle(mesh.halfedge_handle(e, 1)).idx());
        mg.graph.capacity.push_back(w[static_cast<std::size_t>(e.idx())]);
        mg.edge_of.push_back(e.idx());
    }
    mg.graph.sources = sources;
    mg.graph.sinks = sinks;
    return mg;
}

std::vector<int> face_sides_from_vertices(const TriMesh& mesh, const std::vector<std::uint8_t>& side) {
    std::vector<int> out(mesh.n_faces(), 0);
    for (auto f : mesh.faces()) {
        int votes = 0;
        for (auto v : mesh.fv_range(f)) votes += side[static_cast<std::size_t>(v.idx())];
        out[static_cast<std::size_t>(f.idx())] = votes >= 2 ? 1 : 0;
    }
    return out;
}

}  // namespace skelseg
