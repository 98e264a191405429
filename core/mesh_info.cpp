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

std::vector<std::optional<long>> component_genus(const TriMesh& mesh) {
    const std::size_t nv = mesh.n_vertices();
    UnionFind uf(nv);
    for (const auto f : mesh.faces()) {
        auto it = mesh.cfv_iter(f);
        const auto a = static_cast<std::size_t>(it->idx());
        for (++it; it.is_valid(); ++it) uf.unite(a, static_cast<std::size_t>(it->idx()));
    }
    struct Piece {
        long vertices = 0, edges = 0, faces = 0;
        bool closed = true;
    };
    std::vector<long> piece_of(nv, -1);
    std::vector<Piece> pieces;
    auto piece = [&](int v) -> Piece& {
        const std::size_t root = uf.find(static_cast<std::size_t>(v));
        if (piece_of[root] < 0) {
            piece_of[root] = static_cast<long>(pieces.size());
            pieces.emplace_back();
        }
        return pieces[static_cast<std::size_t>(piece_of[root])];
    };
    for (const auto f : mesh.faces()) ++piece(mesh.cfv_iter(f)->idx()).faces;
    for (const auto v : mesh.vertices())
        if (!mesh.is_isolated(v)) ++piece(v.idx()).vertices;
    for (const auto e : mesh.edges()) {
        const bool a = mesh.is_boundary(mesh.halfedge_handle(e, 0)), b = mesh.is_boundary(mesh.halfedge_handle(e, 1));
        if (a && b) continue;  // an edge of no face is no edge of the soup
        Piece& p = piece(mesh.from_vertex_handle(mesh.halfedge_handle(e, 0)).idx());
        ++p.edges;
        p.closed = p.closed && !a && !b;
    }
    std::stable_sort(pieces.begin(), pieces.end(), [](const Piece& x, const Piece& y) { return x.faces > y.faces; });
    std::vector<std::optional<long>> genus;
    genus.reserve(pieces.size());
    for (const Piece& p : pieces)
        genus.push_back(p.closed ? std::optional<long>((2 - (p.vertices - p.edges + p.faces)) / 2) : std::nullopt);
    return genus;
}

namespace {

// What one pass over the soup's faces and sorted edges leaves for the later passes.
struct EdgeScan {
    std::vector<HalfEdge> half;                                // sorted by key, then face
    std::vector<char> used;                                    // per vertex: referenced by a face
    std::vector<std::pair<std::uint64_t, std::size_t>> edges;  // key, face count
    double length_sum = 0.0;
};

std::size_t corner_of(std::uint32_t face, int k) {
    return std::size_t{face} * 3 + static_cast<std::size_t>(k % 3);
}

// The half-edges of all faces sorted by key, then face (a counting sort by the lower vertex, then
// each vertex's few sorted: linear in the faces, and no second copy); degenerate faces counted on
// the way.
EdgeScan scan_half_edges(const TriangleSoup& soup, double diag, MeshInfo& info) {
    EdgeScan scan;
    const std::size_t nv = soup.points.size();
    scan.used.assign(nv, 0);
    auto P = [&](int v) -> const Eigen::Vector3d& { return soup.points[static_cast<std::size_t>(v)]; };
    auto for_each_half = [&](auto&& visit) {
        for (std::size_t f = 0; f < soup.triangles.size(); ++f)
            for (int k = 0; k < 3; ++k) {
                const auto& t = soup.triangles[f];
                const auto a = static_cast<std::uint32_t>(t[static_cast<std::size_t>(k)]);
                const auto b = static_cast<std::uint32_t>(t[static_cast<std::size_t>((k + 1) % 3)]);
                if (a != b) visit(a, b, f, k);
            }
    };
    std::vector<std::size_t> start(nv + 1, 0);
    for (const auto& t : soup.triangles) {
        const bool repeated = t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
        const double area = 0.5 * (P(t[1]) - P(t[0])).cross(P(t[2]) - P(t[0])).norm();
        if (repeated || area <= 1e-14 * diag * diag) ++info.degenerate_faces;
        for (int v : t) scan.used[static_cast<std::size_t>(v)] = 1;
    }
    for_each_half([&](std::uint32_t a, std::uint32_t b, std::size_t, int) { ++start[std::min(a, b) + 1]; });
    for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
    scan.half.resize(start[nv]);
    {
        std::vector<std::size_t> at(start.begin(), start.end() - 1);
        for_each_half([&](std::uint32_t a, std::uint32_t b, std::size_t f, int k) {
            const std::uint64_t key = (std::uint64_t{std::min(a, b)} << 32) | std::max(a, b);
            scan.half[at[std::min(a, b)]++] = {key, static_cast<std::uint32_t>(f), static_cast<std::uint8_t>(k), a < b};
        });
    }
    for (std::size_t v = 0; v < nv; ++v)
        std::sort(
            scan.half.begin() + static_cast<std::ptrdiff_t>(start[v]),
            scan.half.begin() + static_cast<std::ptrdiff_t>(start[v + 1]),
            [](const HalfEdge& x, const HalfEdge& y) { return x.key != y.key ? x.key < y.key : x.face < y.face; });
    return scan;
}

// The two faces of a manifold edge join their corners at its endpoints.
void join_corners(const HalfEdge& e, const HalfEdge& g, UnionFind& corners) {
    const int e_from = e.corner_from, e_to = e.corner_from + 1;
    const int g_from = g.corner_from, g_to = g.corner_from + 1;
    if (e.forward != g.forward) {
        corners.unite(corner_of(e.face, e_from), corner_of(g.face, g_to));
        corners.unite(corner_of(e.face, e_to), corner_of(g.face, g_from));
    } else {
        corners.unite(corner_of(e.face, e_from), corner_of(g.face, g_from));
        corners.unite(corner_of(e.face, e_to), corner_of(g.face, g_to));
    }
}

// Groups half-edges into edges: counts boundary, non-manifold and misoriented edges, joins
// vertices along edges and corners across manifold edges.
void scan_edges(const TriangleSoup& soup, EdgeScan& scan, MeshInfo& info, UnionFind& corners, UnionFind& vertex_sets) {
    const auto& half = scan.half;
    scan.edges.reserve(half.size() / 2 + 1);
    for (std::size_t i = 0; i < half.size();) {
        std::size_t j = i;
        while (j < half.size() && half[j].key == half[i].key) ++j;
        const std::size_t n = j - i;
        const auto a = static_cast<std::size_t>(half[i].key >> 32);
        const auto b = static_cast<std::size_t>(half[i].key & 0xffffffffu);
        vertex_sets.unite(a, b);
        scan.length_sum += (soup.points[a] - soup.points[b]).norm();
        scan.edges.emplace_back(half[i].key, n);
        if (n == 1) ++info.boundary_edges;
        if (n > 2) ++info.non_manifold_edges;
        if (n == 2) {
            if (half[i].forward == half[i + 1].forward) ++info.misoriented_edges;
            join_corners(half[i], half[i + 1], corners);
        }
        i = j;
    }
}

// Faces around each vertex are joined through its manifold edges; more than one such fan
// makes the vertex non-manifold.
std::vector<char> non_manifold_vertices(const TriangleSoup& soup, UnionFind& corners, MeshInfo& info) {
    // Each vertex's corners' fan roots, grouped by vertex (counting sort: one array for all).
    const std::size_t nv = soup.points.size();
    std::vector<std::size_t> start(nv + 1, 0);
    for (const auto& t : soup.triangles)
        for (int v : t) ++start[static_cast<std::size_t>(v) + 1];
    for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
    std::vector<std::size_t> roots(start[nv]), fill(start.begin(), start.end() - 1);
    for (std::size_t f = 0; f < soup.triangles.size(); ++f)
        for (int k = 0; k < 3; ++k)
            roots[fill[static_cast<std::size_t>(soup.triangles[f][static_cast<std::size_t>(k)])]++] =
                corners.find(corner_of(static_cast<std::uint32_t>(f), k));
    std::vector<char> non_manifold(nv, 0);
    for (std::size_t v = 0; v < nv; ++v) {
        const auto first = roots.begin() + static_cast<std::ptrdiff_t>(start[v]),
                   last = roots.begin() + static_cast<std::ptrdiff_t>(start[v + 1]);
        std::sort(first, last);
        if (std::unique(first, last) - first > 1) {
            non_manifold[v] = 1;
            ++info.non_manifold_vertices;
        }
    }
    return non_manifold;
}

// Components: faces joined through shared vertices (isolated repeated-corner faces too), largest
// first, each with its own counts and, when closed, manifold and oriented, its genus.
std::vector<ComponentInfo> components(const TriangleSoup& soup, const EdgeScan& scan,
                                      const std::vector<char>& non_manifold, UnionFind& vertex_sets) {
    for (const auto& t : soup.triangles) {
        vertex_sets.unite(static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[1]));
        vertex_sets.unite(static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[2]));
    }
    std::vector<long> component_of(soup.points.size(), -1);
    std::vector<ComponentInfo> comps;
    auto comp_index = [&](std::size_t v) -> ComponentInfo& {
        const std::size_t root = vertex_sets.find(v);
        if (component_of[root] < 0) {
            component_of[root] = static_cast<long>(comps.size());
            comps.emplace_back();
            comps.back().manifold = comps.back().oriented = comps.back().closed = true;
        }
        return comps[static_cast<std::size_t>(component_of[root])];
    };
    for (const auto& t : soup.triangles) ++comp_index(static_cast<std::size_t>(t[0])).faces;
    for (std::size_t v = 0; v < soup.points.size(); ++v) {
        if (!scan.used[v]) continue;
        auto& c = comp_index(v);
        ++c.vertices;
        if (non_manifold[v]) c.manifold = false;
    }
    for (std::size_t i = 0, h = 0; i < scan.edges.size(); ++i) {
        const auto [key, n] = scan.edges[i];
        auto& c = comp_index(static_cast<std::size_t>(key >> 32));
        ++c.edges;
        c.boundary_edges += n == 1;
        c.closed = c.closed && n == 2;
        c.manifold = c.manifold && n <= 2;
        if (n == 2 && scan.half[h].forward == scan.half[h + 1].forward) c.oriented = false;
        h += n;
    }
    for (auto& c : comps) {
        c.euler = static_cast<long>(c.vertices) - static_cast<long>(c.edges) + static_cast<long>(c.faces);
        if (c.closed && c.manifold && c.oriented) c.genus = (2 - c.euler) / 2;
    }
    std::stable_sort(comps.begin(), comps.end(),
                     [](const ComponentInfo& x, const ComponentInfo& y) { return x.faces > y.faces; });
    return comps;
}

}  // namespace

MeshInfo analyze_mesh(const TriangleSoup& soup, const MeshRepair& repair) {
    MeshInfo info;
    info.vertices = soup.points.size();
    info.faces = soup.triangles.size();
    info.faces_in_file = soup.faces_in_file;
    info.polygons_triangulated = soup.polygons_triangulated;
    info.faces_kept = soup.triangles.size();
    info.repair = repair;
    info.bbox = bounding_box(soup.points);

    EdgeScan scan = scan_half_edges(soup, info.bbox.diagonal(), info);
    info.unreferenced_vertices = static_cast<std::size_t>(std::count(scan.used.begin(), scan.used.end(), 0));
    UnionFind corners(soup.triangles.size() * 3);  // 3 corners per face
    UnionFind vertex_sets(soup.points.size());
    scan_edges(soup, scan, info, corners, vertex_sets);
    info.edges = scan.edges.size();
    info.mean_edge_length = scan.edges.empty() ? 0.0 : scan.length_sum / static_cast<double>(scan.edges.size());
    info.closed = info.boundary_edges == 0;
    const std::vector<char> non_manifold = non_manifold_vertices(soup, corners, info);
    info.components = components(soup, scan, non_manifold, vertex_sets);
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
