#include "core/mesh_info.hpp"

#include "core/union_find.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdint>
#include <numeric>

namespace skelseg {
namespace {

struct HalfEdge {
    std::uint64_t key;  // (min vertex << 32) | max vertex
    std::uint32_t face;
    std::uint8_t corner_from;  // corner index (0..2) of the edge's first vertex in its face
    bool forward;              // from < to in the face's winding
};

}  // namespace

std::optional<long> surface_genus(const TriMesh& mesh) {
    const std::size_t nv = mesh.n_vertices();
    UnionFind uf(nv);
    std::vector<std::uint8_t> used(nv, 0);
    for (const auto f : mesh.faces()) {
        int first = -1;
        for (const auto v : mesh.fv_range(f)) {
            used[static_cast<std::size_t>(v.idx())] = 1;
            if (first < 0)
                first = v.idx();
            else
                uf.unite(static_cast<std::size_t>(first), static_cast<std::size_t>(v.idx()));
        }
    }
    long vertices = 0, pieces = 0;
    for (std::size_t v = 0; v < nv; ++v)
        if (used[v]) {
            ++vertices;
            pieces += uf.find(v) == v;
        }
    if (pieces != 1) return std::nullopt;
    long edges = 0;
    for (const auto e : mesh.edges())
        edges += !mesh.is_boundary(mesh.halfedge_handle(e, 0)) || !mesh.is_boundary(mesh.halfedge_handle(e, 1));
    long loops = 0;
    std::vector<std::uint8_t> seen(mesh.n_halfedges(), 0);
    for (const auto h : mesh.halfedges()) {
        if (!mesh.is_boundary(h) || seen[static_cast<std::size_t>(h.idx())]) continue;
        // A boundary half-edge whose edge has no face at all belongs to no loop.
        if (mesh.is_boundary(mesh.opposite_halfedge_handle(h))) continue;
        ++loops;
        auto x = h;
        do {
            seen[static_cast<std::size_t>(x.idx())] = 1;
            x = mesh.next_halfedge_handle(x);
        } while (x != h && !seen[static_cast<std::size_t>(x.idx())]);
    }
    const long chi = vertices - edges + static_cast<long>(mesh.n_faces());
    return (2 - chi - loops) / 2;
}

// NOLINTNEXTLINE(readability-function-cognitive-complexity)
MeshInfo analyze_mesh(const TriangleSoup& soup, const MeshRepair& repair) {
    MeshInfo info;
    info.vertices = soup.points.size();
    info.faces = soup.triangles.size();
    info.faces_in_file = soup.faces_in_file;
    info.polygons_triangulated = soup.polygons_triangulated;
    info.faces_kept = soup.triangles.size();
    info.repair = repair;
    info.bbox = bounding_box(soup.points);
    const double diag = info.bbox.diagonal();
    auto P = [&](int v) -> const Eigen::Vector3d& { return soup.points[static_cast<std::size_t>(v)]; };

    std::vector<HalfEdge> half;
    half.reserve(soup.triangles.size() * 3);
    std::vector<char> used(soup.points.size(), 0);
    for (std::size_t f = 0; f < soup.triangles.size(); ++f) {
        const auto& t = soup.triangles[f];
        const bool repeated = t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
        const double area = 0.5 * (P(t[1]) - P(t[0])).cross(P(t[2]) - P(t[0])).norm();
        if (repeated || area <= 1e-14 * diag * diag) ++info.degenerate_faces;
        for (int k = 0; k < 3; ++k) {
            const auto a = static_cast<std::uint32_t>(t[static_cast<std::size_t>(k)]);
            const auto b = static_cast<std::uint32_t>(t[static_cast<std::size_t>((k + 1) % 3)]);
            used[a] = 1;
            if (a == b) continue;
            const std::uint64_t key = (std::uint64_t{std::min(a, b)} << 32) | std::max(a, b);
            half.push_back({key, static_cast<std::uint32_t>(f), static_cast<std::uint8_t>(k), a < b});
        }
    }
    info.unreferenced_vertices = static_cast<std::size_t>(std::count(used.begin(), used.end(), 0));
    std::sort(half.begin(), half.end(),
              [](const HalfEdge& x, const HalfEdge& y) { return x.key != y.key ? x.key < y.key : x.face < y.face; });

    // Faces around each vertex are joined through its manifold edges; more than one such fan
    // makes the vertex non-manifold. Corners (3 per face) are the elements joined.
    UnionFind corners(soup.triangles.size() * 3);
    UnionFind vertex_sets(soup.points.size());
    auto corner = [](std::uint32_t face, int k) { return std::size_t{face} * 3 + static_cast<std::size_t>(k % 3); };
    double length_sum = 0.0;
    std::vector<std::pair<std::uint64_t, std::size_t>> edge_faces;  // key, face count
    for (std::size_t i = 0; i < half.size();) {
        std::size_t j = i;
        while (j < half.size() && half[j].key == half[i].key) ++j;
        const std::size_t n = j - i;
        const auto a = static_cast<int>(half[i].key >> 32);
        const auto b = static_cast<int>(half[i].key & 0xffffffffu);
        vertex_sets.unite(static_cast<std::size_t>(a), static_cast<std::size_t>(b));
        length_sum += (P(a) - P(b)).norm();
        edge_faces.emplace_back(half[i].key, n);
        if (n == 1) ++info.boundary_edges;
        if (n > 2) ++info.non_manifold_edges;
        if (n == 2) {
            const HalfEdge& e = half[i];
            const HalfEdge& g = half[i + 1];
            if (e.forward == g.forward) ++info.misoriented_edges;
            // The edge's two endpoints, as corners of each face.
            const int e_from = e.corner_from, e_to = e.corner_from + 1;
            const int g_from = g.corner_from, g_to = g.corner_from + 1;
            if (e.forward != g.forward) {
                corners.unite(corner(e.face, e_from), corner(g.face, g_to));
                corners.unite(corner(e.face, e_to), corner(g.face, g_from));
            } else {
                corners.unite(corner(e.face, e_from), corner(g.face, g_from));
                corners.unite(corner(e.face, e_to), corner(g.face, g_to));
            }
        }
        i = j;
    }
    info.edges = edge_faces.size();
    info.mean_edge_length = edge_faces.empty() ? 0.0 : length_sum / static_cast<double>(edge_faces.size());
    info.closed = info.boundary_edges == 0;

    // Fans per vertex.
    std::vector<std::vector<std::size_t>> roots_of(soup.points.size());
    for (std::size_t f = 0; f < soup.triangles.size(); ++f)
        for (int k = 0; k < 3; ++k)
            roots_of[static_cast<std::size_t>(soup.triangles[f][static_cast<std::size_t>(k)])].push_back(
                corners.find(corner(static_cast<std::uint32_t>(f), k)));
    std::vector<char> vertex_non_manifold(soup.points.size(), 0);
    for (std::size_t v = 0; v < roots_of.size(); ++v) {
        auto& r = roots_of[v];
        std::sort(r.begin(), r.end());
        if (std::unique(r.begin(), r.end()) - r.begin() > 1) {
            vertex_non_manifold[v] = 1;
            ++info.non_manifold_vertices;
        }
    }

    // Components: faces joined through shared vertices (isolated repeated-corner faces too).
    for (const auto& t : soup.triangles) {
        vertex_sets.unite(static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[1]));
        vertex_sets.unite(static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[2]));
    }
    std::vector<long> component_of(soup.points.size(), -1);
    std::vector<ComponentInfo> comps;
    auto comp_index = [&](int v) -> ComponentInfo& {
        const std::size_t root = vertex_sets.find(static_cast<std::size_t>(v));
        if (component_of[root] < 0) {
            component_of[root] = static_cast<long>(comps.size());
            comps.emplace_back();
            comps.back().manifold = comps.back().oriented = comps.back().closed = true;
        }
        return comps[static_cast<std::size_t>(component_of[root])];
    };
    for (const auto& t : soup.triangles) ++comp_index(t[0]).faces;
    for (std::size_t v = 0; v < soup.points.size(); ++v) {
        if (!used[v]) continue;
        auto& c = comp_index(static_cast<int>(v));
        ++c.vertices;
        if (vertex_non_manifold[v]) c.manifold = false;
    }
    for (std::size_t i = 0, h = 0; i < edge_faces.size(); ++i) {
        const auto [key, n] = edge_faces[i];
        auto& c = comp_index(static_cast<int>(key >> 32));
        ++c.edges;
        if (n == 1) {
            ++c.boundary_edges;
            c.closed = false;
        }
        if (n > 2) {
            c.manifold = false;
            c.closed = false;
        }
        if (n == 2 && half[h].forward == half[h + 1].forward) c.oriented = false;
        h += n;
    }
    for (auto& c : comps) {
        c.euler = static_cast<long>(c.vertices) - static_cast<long>(c.edges) + static_cast<long>(c.faces);
        if (c.closed && c.manifold && c.oriented) c.genus = (2 - c.euler) / 2;
    }
    std::stable_sort(comps.begin(), comps.end(),
                     [](const ComponentInfo& x, const ComponentInfo& y) { return x.faces > y.faces; });
    info.components = std::move(comps);
    return info;
}

nlohmann::json to_json(const MeshInfo& info) {
    nlohmann::json comps = nlohmann::json::array();
    for (const auto& c : info.components) {
        comps.push_back({{"faces", c.faces},
                         {"vertices", c.vertices},
                         {"edges", c.edges},
                         {"boundary_edges", c.boundary_edges},
                         {"closed", c.closed},
                         {"manifold", c.manifold},
                         {"oriented", c.oriented},
                         {"euler_characteristic", c.euler},
                         {"genus", c.genus ? nlohmann::json(*c.genus) : nlohmann::json(nullptr)}});
    }
    auto vec = [](const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
    return {
        {"vertices", info.vertices},
        {"unreferenced_vertices", info.unreferenced_vertices},
        {"faces", info.faces},
        {"faces_in_file", info.faces_in_file},
        {"faces_kept", info.faces_kept},
        {"polygons_triangulated", info.polygons_triangulated},
        {"bounding_box",
         {{"min", vec(info.bbox.min)}, {"max", vec(info.bbox.max)}, {"extent", vec(info.bbox.extent())}}},
        {"edges", info.edges},
        {"mean_edge_length", info.mean_edge_length},
        {"boundary_edges", info.boundary_edges},
        {"non_manifold_edges", info.non_manifold_edges},
        {"non_manifold_vertices", info.non_manifold_vertices},
        {"misoriented_edges", info.misoriented_edges},
        {"degenerate_faces", info.degenerate_faces},
        {"connected_components", info.components.size()},
        {"components", comps},
        {"closed", info.closed},
        {"repair", {{"faces_repaired", info.repair.faces_repaired}, {"vertices_added", info.repair.vertices_added}}}};
}

std::string to_text(const MeshInfo& info) {
    std::string s;
    auto line = [&](std::string_view key, const std::string& value) { s += fmt::format("{:<24}{}\n", key, value); };
    line("vertices",
         fmt::format("{}{}", info.vertices,
                     info.unreferenced_vertices ? fmt::format(" ({} unreferenced)", info.unreferenced_vertices) : ""));
    line("faces", fmt::format("{} triangles from {} file faces ({} polygons fanned), {} kept", info.faces,
                              info.faces_in_file, info.polygons_triangulated, info.faces_kept));
    line("bounding box",
         fmt::format("[{:.6g}, {:.6g}, {:.6g}] .. [{:.6g}, {:.6g}, {:.6g}]", info.bbox.min.x(), info.bbox.min.y(),
                     info.bbox.min.z(), info.bbox.max.x(), info.bbox.max.y(), info.bbox.max.z()));
    line("extent", fmt::format("{:.6g} x {:.6g} x {:.6g}", info.bbox.extent().x(), info.bbox.extent().y(),
                               info.bbox.extent().z()));
    line("edges", fmt::format("{} (mean length {:.6g})", info.edges, info.mean_edge_length));
    line("boundary edges", fmt::format("{}", info.boundary_edges));
    line("non-manifold edges", fmt::format("{}", info.non_manifold_edges));
    line("non-manifold vertices", fmt::format("{}", info.non_manifold_vertices));
    line("misoriented edges", fmt::format("{}", info.misoriented_edges));
    line("degenerate faces", fmt::format("{}", info.degenerate_faces));
    line("closed", info.closed ? "yes" : "no");
    line("components", fmt::format("{}", info.components.size()));
    for (std::size_t i = 0; i < info.components.size(); ++i) {
        const auto& c = info.components[i];
        std::string topo =
            c.genus ? fmt::format("closed, genus {}", *c.genus)
                    : fmt::format("{}{}{}",
                                  c.closed           ? std::string("closed")
                                  : c.boundary_edges ? fmt::format("open ({} boundary edges)", c.boundary_edges)
                                                     : std::string("not closed (non-manifold edges)"),
                                  c.manifold ? "" : ", non-manifold", c.oriented ? "" : ", not oriented");
        line(fmt::format("  component {}", i), fmt::format("{} faces, {} vertices, {}", c.faces, c.vertices, topo));
    }
    if (info.repair.faces_repaired)
        line("repair", fmt::format("{} faces kept by duplicating {} vertices", info.repair.faces_repaired,
                                   info.repair.vertices_added));
    return s;
}

}  // namespace skelseg
