// `import skelseg`: the command line's stages on numpy arrays (issue 18). Meshes come in as
// (V, F) arrays, results go out as numpy arrays that own the C++ buffers (no copy) and dicts;
// configs are dicts of dotted keys or TOML paths, with keyword overrides, resolved exactly as
// `--config` and `--set` are, so a call gives the command line's answer for the same config.
// Bad input raises ValueError with the command line's one-line message; long calls release the
// GIL and stop on Ctrl-C (KeyboardInterrupt) at the computation's next progress step.
#include "core/config.hpp"
#include "core/errors.hpp"
#include "core/interrupt.hpp"
#include "core/labels.hpp"
#include "core/mesh.hpp"
#include "core/mesh_info.hpp"
#include "core/mesh_io.hpp"
#include "core/metrics.hpp"
#include "core/version.hpp"
#include "graphcut/binary_cut.hpp"
#include "pipeline/segment.hpp"
#include "pipeline/upstream.hpp"
#include "skeleton/skeleton.hpp"
#include "voxel/field.hpp"
#include "voxel/volume.hpp"
#include "voxel/voxelize.hpp"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <fmt/format.h>

#include <chrono>
#include <cstdint>
#include <exception>
#include <future>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace py = pybind11;
using namespace skelseg;

namespace {

// ---------------------------------------------------------------- arrays in and out

// A numpy array that owns `v` (moved to the heap, freed with the array): no copy of the data.
template <class Out, class T>
py::array_t<Out> owning_array(std::vector<T>&& v, std::vector<py::ssize_t> shape,
                              std::vector<py::ssize_t> strides = {}) {
    static_assert(sizeof(T) % sizeof(Out) == 0);
    auto* heap = new std::vector<T>(std::move(v));
    const py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
    const auto* data = reinterpret_cast<const Out*>(heap->data());
    if (strides.empty()) return py::array_t<Out>(shape, data, owner);
    return py::array_t<Out>(shape, strides, data, owner);
}

py::array_t<double> points_array(std::vector<Eigen::Vector3d> p) {
    const auto n = static_cast<py::ssize_t>(p.size());
    return owning_array<double>(std::move(p), {n, 3});
}

using PointsIn = py::array_t<double, py::array::c_style | py::array::forcecast>;
using IntsIn = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;
using FacesIn = py::array;  // any integer array; floats are refused, not truncated

// An integer array as int64 (a float array is an error: its values would be truncated).
IntsIn integers(const py::array& a, const std::string& what) {
    // numpy's kind code, read through Python (dtype::kind() trips GCC's -Wnull-dereference)
    const auto kind = a.dtype().attr("kind").cast<std::string>();
    if (a.size() > 0 && kind != "i" && kind != "u")
        throw InputError(
            fmt::format("{} must be an integer array, not {}", what, py::str(a.dtype()).cast<std::string>()));
    return IntsIn::ensure(a);
}

// The soup of (V, F) as a mesh file would give it: every row of F one triangle, in order.
TriangleSoup soup_of(const PointsIn& V, const FacesIn& faces) {
    if (V.ndim() != 2 || V.shape(1) != 3) throw InputError("V must be an (n, 3) array of vertex positions");
    const IntsIn F = integers(faces, "F");
    if (F.ndim() != 2 || F.shape(1) != 3) throw InputError("F must be an (m, 3) array of vertex indices");
    TriangleSoup soup;
    const auto n = static_cast<std::size_t>(V.shape(0)), m = static_cast<std::size_t>(F.shape(0));
    const double* v = V.data();
    const std::int64_t* f = F.data();
    soup.points.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        soup.points[i] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
        if (!soup.points[i].allFinite()) throw InputError(fmt::format("V row {} is not finite", i));
    }
    soup.triangles.resize(m);
    soup.source_face.resize(m);
    for (std::size_t t = 0; t < m; ++t) {
        for (std::size_t c = 0; c < 3; ++c) {
            const std::int64_t q = f[3 * t + c];
            if (q < 0 || static_cast<std::size_t>(q) >= n)
                throw InputError(fmt::format("F row {} refers to vertex {}, but there are {} vertices", t, q, n));
            soup.triangles[t][c] = static_cast<int>(q);
        }
        soup.source_face[t] = t;
    }
    soup.faces_in_file = m;
    return soup;
}

// Per-voxel values of a grid as an array indexed [i, j, k] (the grid stores x fastest).
template <class T>
py::array_t<T> grid_array(std::vector<T> values, const GridGeometry& g) {
    const auto s = static_cast<py::ssize_t>(sizeof(T));
    const py::ssize_t nx = g.dims[0], ny = g.dims[1], nz = g.dims[2];
    return owning_array<T>(std::move(values), {nx, ny, nz}, {s, s * nx, s * nx * ny});
}

py::dict transform_of(const GridGeometry& g) {
    py::dict t;
    const Eigen::Vector3d o = g.world(0, 0, 0);
    t["voxel_size"] = g.voxel_size;
    t["origin"] = std::vector<double>{o.x(), o.y(), o.z()};  // world = origin + index · voxel_size
    t["dims"] = std::vector<int>{g.dims[0], g.dims[1], g.dims[2]};
    return t;
}

py::object json_to_python(const nlohmann::json& j) {
    return py::module_::import("json").attr("loads")(j.dump());
}

// ---------------------------------------------------------------- configs

// A Python value as the text `--set` would give it.
std::string set_text(const py::handle& v, const std::string& key) {
    if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
    if (py::isinstance<py::int_>(v)) return std::to_string(v.cast<long long>());
    if (py::isinstance<py::float_>(v)) return py::repr(v).cast<std::string>();
    if (py::isinstance<py::str>(v)) return v.cast<std::string>();
    throw ConfigError(fmt::format("'{}': a value must be a bool, int, float or str, not {}", key,
                                  py::str(py::type::of(v).attr("__name__")).cast<std::string>()));
}

// A dict's entries as `key=value` overrides; nested dicts are TOML tables ({"sweep": {"peak": 1}}).
void flatten(const py::dict& d, const std::string& prefix, std::vector<std::string>& sets) {
    for (const auto& [k, v] : d) {
        const std::string key = prefix + py::str(k).cast<std::string>();
        if (py::isinstance<py::dict>(v))
            flatten(v.cast<py::dict>(), key + ".", sets);
        else
            sets.push_back(key + "=" + set_text(v, key));
    }
}

// Defaults, then `config` (a dict or a TOML path), then the keyword overrides.
Config resolve(const ConfigSchema& schema, const py::object& config, const py::dict& overrides,
               const std::vector<std::string>& last = {}) {
    std::optional<std::filesystem::path> file;
    std::vector<std::string> sets;
    if (py::isinstance<py::dict>(config))
        flatten(config.cast<py::dict>(), "", sets);
    else if (py::isinstance<py::str>(config) || py::hasattr(config, "__fspath__"))
        file = py::module_::import("os").attr("fspath")(config).cast<std::string>();
    else if (!config.is_none())
        throw ConfigError("config must be None, a dict of parameters or the path of a TOML file");
    flatten(overrides, "", sets);
    sets.insert(sets.end(), last.begin(), last.end());
    return resolve_config(schema, file, sets);
}

// ---------------------------------------------------------------- long calls

// Runs f without the GIL on a worker thread, watched by an interrupter of its own; the calling
// thread checks Python's signals every 50 ms, and on Ctrl-C asks this computation to stop (it
// throws Cancelled at its next progress step; others, from other Python threads, run on), waits
// for it and raises KeyboardInterrupt.
template <class F>
auto released(F&& f) -> decltype(f()) {
    using R = decltype(f());
    Interrupter interrupter;
    std::packaged_task<R()> task([&] { return run_interruptible(interrupter, f); });
    std::future<R> done = task.get_future();
    bool interrupted = false;
    {
        py::gil_scoped_release release;
        std::thread worker(std::move(task));
        while (done.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
            const py::gil_scoped_acquire acquire;
            if (!interrupted && PyErr_CheckSignals() != 0) {
                interrupted = true;
                interrupter.request();
            }
        }
        worker.join();
    }
    if (interrupted) {
        try {
            done.get();
        } catch (...) {  // the Cancelled it stopped with, or whatever it failed with first
        }
        throw py::error_already_set();  // the KeyboardInterrupt PyErr_CheckSignals set
    }
    return done.get();
}

// ---------------------------------------------------------------- the functions

py::tuple load_mesh_py(const std::filesystem::path& path) {
    TriangleSoup soup = read_soup(path);
    const auto m = static_cast<py::ssize_t>(soup.triangles.size());
    std::vector<std::int32_t> faces;
    faces.reserve(soup.triangles.size() * 3);
    for (const auto& t : soup.triangles) faces.insert(faces.end(), t.begin(), t.end());
    return py::make_tuple(points_array(std::move(soup.points)), owning_array<std::int32_t>(std::move(faces), {m, 3}));
}

py::object info_py(const PointsIn& V, const FacesIn& F) {
    const TriangleSoup soup = soup_of(V, F);
    const Mesh mesh = build_mesh(soup);
    return json_to_python(to_json(analyze_mesh(soup, mesh.repair)));
}

py::dict mask_dict(InteriorMask mask) {
    py::dict d;
    d["transform"] = transform_of(mask.geom);
    d["interior_voxels"] = mask.count;
    d["mask"] = grid_array(std::move(mask.inside), mask.geom);
    return d;
}

py::dict voxelize_py(const PointsIn& V, const FacesIn& F, const py::object& config, const py::kwargs& overrides) {
    const Config c = resolve(volume_schema(), config, overrides);
    const TriangleSoup soup = soup_of(V, F);
    VoxelizeResult vox = released([&] { return voxelize(soup, volume_voxelize_options(c)); });
    py::dict d = mask_dict(std::move(vox.mask));
    d["method"] = to_string(vox.method);
    d["seconds"] = vox.seconds;
    return d;
}

py::dict field_py(const PointsIn& V, const FacesIn& F, const py::object& config, const py::kwargs& overrides) {
    const Config c = resolve(volume_schema(), config, overrides);
    const TriangleSoup soup = soup_of(V, F);
    ForceField field = released([&] { return compute_field(voxelize_for_field(soup, c).mask, field_options(c)); });
    const GridGeometry g = field.geom;
    const auto s = static_cast<py::ssize_t>(sizeof(float));
    const py::ssize_t nx = g.dims[0], ny = g.dims[1], nz = g.dims[2];
    py::dict d;
    d["transform"] = transform_of(g);
    d["method"] = to_string(field.method);
    d["charge_voxels"] = field.charge_voxels;
    d["force"] = owning_array<float>(std::move(field.force), {nx, ny, nz, 3}, {3 * s, 3 * s * nx, 3 * s * nx * ny, s});
    d["divergence"] = grid_array(std::move(field.divergence), g);
    d["mask"] = grid_array(std::move(field.interior), g);
    return d;
}

const char* node_type_name(NodeType t) {
    switch (t) {
        case NodeType::Isolated:
            return "isolated";
        case NodeType::Terminal:
            return "terminal";
        case NodeType::Common:
            return "common";
        case NodeType::Branch:
            return "branch";
    }
    return "common";
}

// A skeleton in world coordinates: points, edges, node types, branches, critical points.
py::dict skeleton_dict(const SkeletonResult& sk, const GridGeometry& g) {
    std::vector<Eigen::Vector3d> pts;
    for (const auto& p : sk.graph.points) pts.push_back(g.world(p));
    std::vector<std::int32_t> edges;
    for (const auto& [a, b] : sk.graph.edges) edges.insert(edges.end(), {a, b});
    py::list types, branches, critical;
    for (const NodeType t : sk.analysis.node_type) types.append(node_type_name(t));
    for (const auto& b : sk.analysis.branches) {
        py::dict d;
        d["points"] = b.points;
        d["type"] = static_cast<int>(b.type);  // Type(b): how many of its ends are terminals
        d["ring"] = b.ring;
        d["priority"] = b.priority;
        branches.append(d);
    }
    for (const auto& c : sk.critical_points) {
        py::dict d;
        const Eigen::Vector3d w = g.world(c.position);
        d["type"] = to_string(c.type);
        d["position"] = std::vector<double>{w.x(), w.y(), w.z()};
        d["eigenvalues"] = std::vector<double>{c.eigenvalues.x(), c.eigenvalues.y(), c.eigenvalues.z()};
        critical.append(d);
    }
    py::dict d;
    const auto ne = static_cast<py::ssize_t>(sk.graph.edges.size());
    d["points"] = points_array(std::move(pts));
    d["edges"] = owning_array<std::int32_t>(std::move(edges), {ne, 2});
    d["node_types"] = types;
    d["branches"] = branches;
    d["critical_points"] = critical;
    d["rings"] = sk.analysis.rings;
    d["components"] = sk.analysis.components;
    return d;
}

py::dict skeleton_py(const PointsIn& V, const FacesIn& F, const py::object& config, const py::kwargs& overrides) {
    const Config c = resolve(skeleton_command_schema(), config, overrides);
    const TriangleSoup soup = soup_of(V, F);
    const Mesh mesh = build_mesh(soup);
    auto [sk, geom] = released([&] {
        Upstream up = compute_upstream(soup, upstream_options(c, mesh.tri));
        return std::pair{std::move(up.skeleton), up.field.geom};
    });
    py::dict d = skeleton_dict(sk, geom);
    d["transform"] = transform_of(geom);
    return d;
}

py::dict profile_dict(const BranchProfile& p, const GridGeometry& g) {
    std::vector<Eigen::Vector3d> samples;
    for (const auto& s : p.samples) samples.push_back(g.world(s));
    py::dict d;
    d["branch"] = p.branch;
    d["samples"] = points_array(std::move(samples));
    d["area"] = py::array_t<double>(static_cast<py::ssize_t>(p.area.size()), p.area.data());
    d["g"] = py::array_t<double>(static_cast<py::ssize_t>(p.g.size()), p.g.data());
    d["swept"] = py::array_t<std::uint8_t>(static_cast<py::ssize_t>(p.swept.size()), p.swept.data());
    py::list candidates;
    for (const auto& k : p.candidates) {
        py::dict cd;
        cd["sample"] = k.sample;
        cd["kind"] = to_string(k.kind);
        cd["kept"] = k.kept;
        candidates.append(cd);
    }
    d["candidates"] = candidates;
    return d;
}

py::dict segment_py(const PointsIn& V, const FacesIn& F, const py::object& config, const py::kwargs& overrides) {
    const Config c = resolve(segment_schema(), config, overrides);
    const TriangleSoup soup = soup_of(V, F);
    const Mesh mesh = build_mesh(soup);
    SegmentResult r = released([&] { return segment_mesh(mesh.tri, c); });
    py::dict d;
    d["report"] = json_to_python(segmentation_report(mesh.tri, r, c));
    d["parts"] = r.parts;
    d["paths"] = r.paths;
    py::list cuts;
    for (const auto& k : r.cuts) {
        py::dict cd;
        cd["level"] = k.level;
        cd["run"] = k.run;               // levels[run]["profiles"][profile] is its branch's profile
        if (k.kind != CutKind::Sheet) {  // a sheet cut lies on no profile: None
            cd["profile"] = k.profile;
            cd["sample"] = k.sample;
        } else {
            cd["profile"] = py::none();
            cd["sample"] = py::none();
        }
        cd["kind"] = to_string(k.kind);
        cd["position"] = std::vector<double>{k.position.x(), k.position.y(), k.position.z()};
        cd["to_part"] = std::vector<double>{k.to_part.x(), k.to_part.y(), k.to_part.z()};
        cd["accepted"] = k.accepted;
        cd["reason"] = k.reason;
        cd["label"] = k.label;
        cd["part_area"] = k.part_area;
        cd["cut_length"] = k.cut_length;
        cd["strength"] = k.strength;
        cd["protrusion"] = k.protrusion;
        cd["loops"] = k.loops;
        cd["loop_open"] = k.loop_open;
        cuts.append(cd);
    }
    d["cuts"] = cuts;
    py::list levels;
    for (const auto& lv : r.levels) {
        py::dict ld;
        ld["level"] = lv.level;
        ld["parent_label"] = lv.parent_label;
        ld["skeleton"] = skeleton_dict(lv.skeleton, lv.geom);
        py::list profiles;
        for (const auto& p : lv.profiles) profiles.append(profile_dict(p, lv.geom));
        ld["profiles"] = profiles;
        levels.append(ld);
    }
    d["levels"] = levels;
    const auto faces = static_cast<py::ssize_t>(r.labels.size());
    d["labels"] = owning_array<int>(std::move(r.labels), {faces});
    return d;
}

Labels labels_of(const IntsIn& a, std::size_t faces, const std::string& what) {
    if (a.ndim() != 1 || static_cast<std::size_t>(a.shape(0)) != faces)
        throw InputError(
            fmt::format("{} must hold one label per face ({}), not {}", what, faces,
                        a.ndim() == 1 ? std::to_string(a.shape(0)) : "a " + std::to_string(a.ndim()) + "-d array"));
    Labels out(faces);
    for (std::size_t f = 0; f < faces; ++f) {
        if (a.data()[f] < 0 || a.data()[f] > INT32_MAX)
            throw InputError(fmt::format("{}: face {} has label {}", what, f, a.data()[f]));
        out[f] = static_cast<int>(a.data()[f]);
    }
    return out;
}

int vertex_of(const TriMesh& mesh, const py::handle& v) {
    if (py::isinstance<py::int_>(v)) {
        const long long i = v.cast<long long>();
        if (i < 0 || static_cast<std::size_t>(i) >= mesh.n_vertices())
            throw InputError(fmt::format("vertex {} out of range (the mesh has {})", i, mesh.n_vertices()));
        return static_cast<int>(i);
    }
    const auto p = v.cast<std::vector<double>>();  // a point: its nearest vertex
    if (p.size() != 3) throw InputError("a terminal is a vertex index or a point (x, y, z)");
    int best = -1;
    double best_d = 0.0;
    for (const auto vh : mesh.vertices()) {
        const auto& q = mesh.point(vh);
        const double dd = (q[0] - p[0]) * (q[0] - p[0]) + (q[1] - p[1]) * (q[1] - p[1]) + (q[2] - p[2]) * (q[2] - p[2]);
        if (best < 0 || dd < best_d) best = vh.idx(), best_d = dd;
    }
    if (best < 0) throw InputError("the mesh has no vertex");
    return best;
}

std::vector<int> terminals(const TriMesh& mesh, const py::object& spec) {
    std::vector<int> out;
    if (py::isinstance<py::int_>(spec)) return {vertex_of(mesh, spec)};
    const py::sequence seq = spec.cast<py::sequence>();
    // One point (three floats) or a list of vertices and points.
    if (seq.size() == 3 && py::isinstance<py::float_>(seq[0])) return {vertex_of(mesh, spec)};
    for (const auto& s : seq) out.push_back(vertex_of(mesh, s));
    return out;
}

py::dict cut_py(const PointsIn& V, const FacesIn& F, const py::object& source, const py::object& sink,
                const std::string& weight, const py::object& config, const py::kwargs& overrides) {
    const Config c = resolve(cut_schema(), config, overrides, {"cut.weight=" + weight});
    const TriangleSoup soup = soup_of(V, F);
    const Mesh mesh = build_mesh(soup);
    const std::vector<int> sources = terminals(mesh.tri, source), sinks = terminals(mesh.tri, sink);
    BinaryCut cut = released([&] { return binary_cut(mesh.tri, sources, sinks, cut_options(c)); });
    py::dict d;
    d["value"] = cut.value;
    d["cut_edges"] = cut.cut_edges;
    d["faces"] = std::vector<std::size_t>{cut.faces[0], cut.faces[1]};
    d["area"] = std::vector<double>{cut.area[0], cut.area[1]};
    const auto faces = static_cast<py::ssize_t>(cut.labels.size());
    d["labels"] = owning_array<int>(std::move(cut.labels), {faces});
    return d;
}

py::object evaluate_py(const PointsIn& V, const FacesIn& F, const py::object& labels, const py::list& references) {
    const TriangleSoup soup = soup_of(V, F);
    const Mesh mesh = build_mesh(soup);
    const std::size_t faces = mesh.tri.n_faces();
    const Labels seg = labels_of(integers(labels.cast<py::array>(), "labels"), faces, "labels");
    std::vector<Labels> refs;
    for (std::size_t i = 0; i < references.size(); ++i)
        refs.push_back(labels_of(integers(references[i].cast<py::array>(), fmt::format("references[{}]", i)), faces,
                                 fmt::format("references[{}]", i)));
    if (refs.empty()) throw InputError("evaluate needs at least one reference segmentation");
    const ReferenceScores s = released([&] { return score_against(mesh.tri, seg, refs); });
    return json_to_python(to_json(s));
}

}  // namespace

PYBIND11_MODULE(skelseg, m) {
    m.doc() = "skelseg: skeleton-driven segmentation of 3-D meshes (the command line's stages on numpy arrays)";
    m.attr("__version__") = version();
    m.attr("__commit__") = commit();
    // The command line's error classes as Python's: bad input and bad config are ValueError.
    py::register_exception_translator(
        [](std::exception_ptr p) {  // NOLINT(performance-unnecessary-value-param): pybind11's signature
            try {
                if (p) std::rethrow_exception(p);
            } catch (const InputError& e) {
                PyErr_SetString(PyExc_ValueError, one_line(e.what()).c_str());
            } catch (const std::bad_alloc&) {
                PyErr_SetString(PyExc_MemoryError, "out of memory");
            }
        });
    m.def("load_mesh", &load_mesh_py, py::arg("path"),
          "Reads a mesh file (OFF, OBJ, PLY, STL): (V, F), float64 (n, 3) and int32 (m, 3), as the command line "
          "reads it.");
    m.def("info", &info_py, py::arg("V"), py::arg("F"), "The mesh's topology (skelseg info --json) as a dict.");
    m.def("voxelize", &voxelize_py, py::arg("V"), py::arg("F"), py::arg("config") = py::none(),
          "The interior mask, uint8 indexed [i, j, k], with its transform (world = origin + index * voxel_size).");
    m.def("field", &field_py, py::arg("V"), py::arg("F"), py::arg("config") = py::none(),
          "The repulsive force field: unit force (nx, ny, nz, 3) float32, divergence (nx, ny, nz), the mask and the "
          "transform.");
    m.def("skeleton", &skeleton_py, py::arg("V"), py::arg("F"), py::arg("config") = py::none(),
          "The skeleton in world coordinates: points, edges, node_types, branches, critical_points.");
    m.def("segment", &segment_py, py::arg("V"), py::arg("F"), py::arg("config") = py::none(),
          "The short-cut-rule segmentation: labels per face, parts, cuts, levels (skeletons and G(p) profiles) and "
          "the report (report.json) as a dict.");
    m.def("cut", &cut_py, py::arg("V"), py::arg("F"), py::arg("source"), py::arg("sink"), py::arg("weight") = "RM",
          py::arg("config") = py::none(),
          "The duo-spheres binary cut: a vertex index, a point (x, y, z) or a list of them per side; labels 0 "
          "(source side) and 1.");
    // For the tests of the translation above: an error that is not the user's.
    m.def("_raise_internal_error_for_tests", [] { throw std::logic_error("internal error raised for the tests"); });
    m.def("evaluate", &evaluate_py, py::arg("V"), py::arg("F"), py::arg("labels"), py::arg("references"),
          "The benchmark metrics against each reference and their mean (skelseg eval --json).");
}
