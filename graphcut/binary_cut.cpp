#include "graphcut/binary_cut.hpp"

#include "core/atomic_file.hpp"
#include "core/clock.hpp"
#include "core/errors.hpp"
#include "core/mesh_io.hpp"
#include "graphcut/min_cut.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <sstream>

namespace skelseg {
namespace {}  // namespace

const OptionKeys<BinaryCutOptions>& cut_keys() {
    using O = BinaryCutOptions;
    static const auto keys =
        OptionKeys<O>()
            .choice("cut.weight", &O::weight, edge_weight_names(), "edge weight of the cut graph")
            .choice("cut.graph", &O::graph, {{"vertices", CutGraphKind::Vertices}, {"faces", CutGraphKind::Faces}},
                    "cut the vertex graph or the dual (face) graph")
            .nest(&O::weights, weight_keys());
    return keys;
}

ConfigSchema cut_schema() {
    return cut_keys().schema();
}
BinaryCutOptions cut_options(const Config& c) {
    return cut_keys().read(c);
}

int parse_vertex(const TriMesh& mesh, const std::string& spec) {
    auto bad = [&]() { return InputError(fmt::format("vertex '{}' is neither an index nor a point x,y,z", spec)); };
    if (spec.find(',') == std::string::npos) {
        long long v = 0;
        auto [p, ec] = std::from_chars(spec.data(), spec.data() + spec.size(), v);
        if (ec != std::errc() || p != spec.data() + spec.size()) throw bad();
        if (v < 0 || static_cast<std::size_t>(v) >= mesh.n_vertices())
            throw InputError(fmt::format("vertex {} is out of range (the mesh has {} vertices)", v, mesh.n_vertices()));
        return static_cast<int>(v);
    }
    std::array<double, 3> c{};
    std::stringstream ss(spec);
    std::string item;
    for (int k = 0; k < 3; ++k) {
        if (!std::getline(ss, item, ',')) throw bad();
        auto [p, ec] = std::from_chars(item.data(), item.data() + item.size(), c[static_cast<std::size_t>(k)]);
        if (ec != std::errc() || p != item.data() + item.size() || !std::isfinite(c[static_cast<std::size_t>(k)]))
            throw bad();
    }
    if (std::getline(ss, item, ',')) throw bad();
    int best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    for (auto v : mesh.vertices()) {
        const auto& p = mesh.point(v);
        const double d = (p[0] - c[0]) * (p[0] - c[0]) + (p[1] - c[1]) * (p[1] - c[1]) + (p[2] - c[2]) * (p[2] - c[2]);
        if (d < best_d) {
            best_d = d;
            best = v.idx();
        }
    }
    if (best < 0) throw InputError("the mesh has no vertices");
    return best;
}

namespace {

// The faces around the given vertices, which must be of the mesh.
std::vector<int> faces_around(const TriMesh& mesh, const std::vector<int>& vs) {
    std::vector<int> fs;
    for (int v : vs) {
        if (v < 0 || static_cast<std::size_t>(v) >= mesh.n_vertices())
            throw InputError(fmt::format("vertex {} is out of range (the mesh has {} vertices)", v, mesh.n_vertices()));
        for (auto f : mesh.vf_range(OpenMesh::VertexHandle(v))) fs.push_back(f.idx());
    }
    return fs;
}

// The min cut of the vertex graph or of the dual (face) graph; per face, 1 on the source side.
std::vector<int> cut_sides(const TriMesh& mesh, const std::vector<int>& sources, const std::vector<int>& sinks,
                           CutGraphKind kind, BinaryCut& out) {
    std::vector<int> side;
    if (kind == CutGraphKind::Vertices) {
        const MeshCutGraph g = vertex_cut_graph(mesh, out.edge_weight, sources, sinks);
        const CutResult r = min_cut(g.graph);
        out.value = r.value;
        for (std::size_t e : r.cut_edges) out.cut_edges.push_back(g.edge_of[e]);
        return face_sides_from_vertices(mesh, r.source_side);
    }
    const std::vector<int> sf = faces_around(mesh, sources), tf = faces_around(mesh, sinks);
    for (int f : sf)
        if (std::find(tf.begin(), tf.end(), f) != tf.end())
            throw InputError("source and sink vertices share a face: the face graph cannot separate them");
    const MeshCutGraph g = face_cut_graph(mesh, out.edge_weight, sf, tf);
    const CutResult r = min_cut(g.graph);
    out.value = r.value;
    for (std::size_t e : r.cut_edges) out.cut_edges.push_back(g.edge_of[e]);
    return {r.source_side.begin(), r.source_side.end()};
}

}  // namespace

BinaryCut binary_cut(const TriMesh& mesh, const std::vector<int>& sources, const std::vector<int>& sinks,
                     const BinaryCutOptions& o) {
    o.validate();
    const auto t = Clock::now();
    std::vector<double> weights = edge_weights(mesh, o.weight, o.weights);
    const double seconds = seconds_since(t);
    BinaryCut out = binary_cut(mesh, sources, sinks, o, std::move(weights));
    out.seconds_weights = seconds;
    return out;
}

BinaryCut binary_cut(const TriMesh& mesh, const std::vector<int>& sources, const std::vector<int>& sinks,
                     const BinaryCutOptions& o, std::vector<double> weights) {
    o.validate();
    if (weights.size() != mesh.n_edges())
        throw InputError(fmt::format("{} edge weights for a mesh of {} edges", weights.size(), mesh.n_edges()));
    BinaryCut out;
    out.edge_weight = std::move(weights);
    const auto t = Clock::now();
    for (int v : sources)
        if (std::find(sinks.begin(), sinks.end(), v) != sinks.end())
            throw InputError(fmt::format("vertex {} is both a source and a sink", v));
    const std::vector<int> side = cut_sides(mesh, sources, sinks, o.graph, out);
    out.seconds_cut = seconds_since(t);
    out.labels.resize(mesh.n_faces());
    for (auto f : mesh.faces()) {
        const int label = side[static_cast<std::size_t>(f.idx())] ? 0 : 1;
        out.labels[static_cast<std::size_t>(f.idx())] = label;
        ++out.faces[static_cast<std::size_t>(label)];
        out.area[static_cast<std::size_t>(label)] += face_area(mesh, f);
    }
    return out;
}

void write_binary_cut(const std::filesystem::path& dir, const TriMesh& mesh, const BinaryCut& cut,
                      const nlohmann::json& extra) {
    write_seg(dir / "labels.seg", cut.labels);
    write_coloured_ply(dir / "segmented.ply", mesh, label_colours(cut.labels));
    std::string csv = "edge,vertex0,vertex1,weight\n", obj = "# cut edges as line segments\n";
    int n = 0;
    for (int e : cut.cut_edges) {
        const auto h = mesh.halfedge_handle(OpenMesh::EdgeHandle(e), 0);
        const auto a = mesh.from_vertex_handle(h), b = mesh.to_vertex_handle(h);
        csv += fmt::format("{},{},{},{}\n", e, a.idx(), b.idx(), cut.edge_weight[static_cast<std::size_t>(e)]);
        for (auto v : {a, b}) obj += fmt::format("v {} {} {}\n", mesh.point(v)[0], mesh.point(v)[1], mesh.point(v)[2]);
        obj += fmt::format("l {} {}\n", 2 * n + 1, 2 * n + 2);
        ++n;
    }
    write_text_atomically(dir / "cut_edges.csv", csv);
    write_text_atomically(dir / "cut_edges.obj", obj);
    nlohmann::json report = extra;
    report["cut_value"] = cut.value;
    report["cut_edges"] = cut.cut_edges.size();
    report["sides"] = {{{"label", 0}, {"terminal", "source"}, {"faces", cut.faces[0]}, {"area", cut.area[0]}},
                       {{"label", 1}, {"terminal", "sink"}, {"faces", cut.faces[1]}, {"area", cut.area[1]}}};
    report["seconds"] = {{"weights", cut.seconds_weights}, {"cut", cut.seconds_cut}};
    write_text_atomically(dir / "report.json", report.dump(2) + "\n");
}

}  // namespace skelseg
