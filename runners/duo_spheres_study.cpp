#include "runners/duo_spheres_study.hpp"

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/mesh_info.hpp"
#include "core/progress.hpp"
#include "graphcut/binary_cut.hpp"
#include "graphcut/weights.hpp"
#include "voxel/shapes.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <map>
#include <random>
#include <sstream>

namespace skelseg {
namespace {

struct Variant {
    std::string name;
    std::string description;
    DuoSpheresShape shape;
};

const std::vector<Variant>& variants() {
    static const std::vector<Variant> v = [] {
        auto with = [](auto change) {
            DuoSpheresShape s;
            change(s);
            return s;
        };
        return std::vector<Variant>{
            {"default", "two unit spheres, overlap 0.25, resolution 64", DuoSpheresShape{}},
            {"overlap-0.1", "shallow overlap (0.1 of the diameter)", with([](auto& s) { s.overlap = 0.1; })},
            {"overlap-0.45", "deep overlap (0.45 of the diameter)", with([](auto& s) { s.overlap = 0.45; })},
            {"coarse", "coarse tessellation (resolution 32)", with([](auto& s) { s.resolution = 32; })},
            {"fine", "fine tessellation (resolution 128)", with([](auto& s) { s.resolution = 128; })},
            {"smooth-join", "the crease rounded by a fillet of radius 0.3", with([](auto& s) { s.blend = 0.3; })},
            {"unequal", "second sphere of radius 0.6", with([](auto& s) { s.radius2 = 0.6; })},
        };
    }();
    return v;
}

// The seam: the circle where the two spheres' surfaces meet.
struct Seam {
    double x0 = 0, rho = 0;
    double distance(const TriMesh::Point& p) const { return std::hypot(p[0] - x0, std::hypot(p[1], p[2]) - rho); }
};

Seam seam_of(const DuoSpheresShape& shape) {
    const double r1 = shape.radius, r2 = shape.radius2;
    const double d = duo_spheres_distance(r1, r2, shape.overlap);
    Seam s;
    s.x0 = (d * d + r1 * r1 - r2 * r2) / (2 * d);
    s.rho = std::sqrt(std::max(r1 * r1 - s.x0 * s.x0, 0.0));
    return s;
}

std::array<double, 2> iou(const Labels& cut, const Labels& truth) {
    std::array<double, 2> out{};
    for (int part : {0, 1}) {
        std::size_t inter = 0, uni = 0;
        for (std::size_t f = 0; f < cut.size(); ++f) {
            inter += cut[f] == part && truth[f] == part;
            uni += cut[f] == part || truth[f] == part;
        }
        out[static_cast<std::size_t>(part)] = uni ? static_cast<double>(inter) / static_cast<double>(uni) : 0.0;
    }
    return out;
}

// Vertices all of whose faces lie on one sphere.
std::array<std::vector<int>, 2> vertices_by_sphere(const ShapeResult& s) {
    std::array<std::vector<int>, 2> out;
    for (auto v : s.mesh.vertices()) {
        int seen = -1;
        bool mixed = false;
        for (auto f : s.mesh.vf_range(v)) {
            const int l = s.labels[static_cast<std::size_t>(f.idx())];
            if (seen >= 0 && l != seen) mixed = true;
            seen = l;
        }
        if (!mixed && seen >= 0) out[static_cast<std::size_t>(seen)].push_back(v.idx());
    }
    return out;
}

const char* paper_mark(const std::string& w) {
    static const std::map<std::string, const char*> marks = {{"M", "×"},   {"RM", "✓"}, {"KL", "×"},
                                                             {"RKL", "△"}, {"LT", "×"}, {"RLT", "×"}};
    return marks.at(w);
}

}  // namespace

const OptionKeys<StudyOptions>& duo_spheres_study_keys() {
    using O = StudyOptions;
    static const auto keys =
        OptionKeys<O>()
            .text("study.variants", &O::variants, {}, "comma-separated variants to run, or 'all'")
            .number("study.random_pairs", &O::random_pairs, 0, 10000,
                    "random terminal pairs per variant and weight (one vertex per sphere)")
            .number("study.seed", &O::seed, 0, std::numeric_limits<std::int32_t>::max(),
                    "seed of the random terminal pairs")
            .number("study.success_iou", &O::success_iou, 0.5, 1.0,
                    "a cut succeeds when each side's IoU with its sphere reaches this")
            .choice("study.graph", &O::graph, {{"vertices", CutGraphKind::Vertices}, {"faces", CutGraphKind::Faces}},
                    "cut the vertex graph or the face graph")
            .nest(&O::weights, weight_keys());
    return keys;
}

const ConfigSchema& duo_spheres_study_schema() {
    static const ConfigSchema schema = duo_spheres_study_keys().schema();
    return schema;
}

namespace {

// The variants named by study.variants ("all", or a comma-separated list).
std::vector<Variant> chosen_variants(const std::string& spec) {
    if (spec == "all") return variants();
    std::vector<Variant> chosen;
    std::stringstream ss(spec);
    for (std::string item; std::getline(ss, item, ',');) {
        auto it = std::find_if(variants().begin(), variants().end(), [&](const Variant& v) { return v.name == item; });
        if (it == variants().end()) {
            std::string known;
            for (const auto& v : variants()) known += (known.empty() ? "" : ", ") + v.name;
            throw ConfigError(
                fmt::format("config key 'study.variants': unknown variant '{}' (known: {})", item, known));
        }
        chosen.push_back(*it);
    }
    return chosen;
}

// One variant's shape and terminals.
struct StudyShape {
    DuoSpheresShape params;
    ShapeResult shape;
    Seam seam;
    double mean_edge = 0.0;
    int pole1 = 0, pole2 = 0;                       // salient terminals: the poles farthest from the join
    std::vector<std::pair<int, int>> random_pairs;  // one vertex per sphere
};

StudyShape study_shape(const Variant& variant, std::size_t pairs, std::uint64_t seed) {
    StudyShape s{variant.shape, make_shape(variant.shape), {}, 0.0, 0, 0, {}};
    const TriMesh& mesh = s.shape.mesh;
    s.seam = seam_of(s.params);
    s.mean_edge = analyze_mesh(soup_of(mesh)).mean_edge_length;
    for (auto v : mesh.vertices()) {
        if (mesh.point(v)[0] < mesh.point(OpenMesh::VertexHandle(s.pole1))[0]) s.pole1 = v.idx();
        if (mesh.point(v)[0] > mesh.point(OpenMesh::VertexHandle(s.pole2))[0]) s.pole2 = v.idx();
    }
    const auto by_sphere = vertices_by_sphere(s.shape);
    std::mt19937_64 rng(seed);
    for (std::size_t i = 0; i < pairs; ++i) {
        std::uniform_int_distribution<std::size_t> a(0, by_sphere[0].size() - 1), b(0, by_sphere[1].size() - 1);
        s.random_pairs.emplace_back(by_sphere[0][a(rng)], by_sphere[1][b(rng)]);
    }
    return s;
}

// One weight on one variant: the salient cut's agreement with the spheres and its distance from
// the seam (in mean edge lengths), and how many random pairs' cuts separate the spheres.
StudyRow study_row(const Variant& variant, const StudyShape& s, const BinaryCutOptions& cut_opts, double threshold) {
    const TriMesh& mesh = s.shape.mesh;
    StudyRow row;
    row.variant = variant.name;
    row.weight = to_string(cut_opts.weight);
    const BinaryCut salient = binary_cut(mesh, {s.pole1}, {s.pole2}, cut_opts);
    const auto ious = iou(salient.labels, s.shape.labels);
    row.iou_sphere1 = ious[0];
    row.iou_sphere2 = ious[1];
    row.salient_success = ious[0] >= threshold && ious[1] >= threshold;
    row.cut_value = salient.value;
    row.cut_edges = salient.cut_edges.size();
    double dist = 0.0;
    for (int e : salient.cut_edges) {
        const auto h = mesh.halfedge_handle(OpenMesh::EdgeHandle(e), 0);
        dist += s.seam.distance((mesh.point(mesh.from_vertex_handle(h)) + mesh.point(mesh.to_vertex_handle(h))) / 2.0);
    }
    row.seam_distance =
        salient.cut_edges.empty() ? 0.0 : dist / static_cast<double>(salient.cut_edges.size()) / s.mean_edge;
    for (const auto& [a, b] : s.random_pairs) {
        const BinaryCut c = binary_cut(mesh, {a}, {b}, cut_opts);
        const auto r = iou(c.labels, s.shape.labels);
        ++row.random_trials;
        row.random_successes += r[0] >= threshold && r[1] >= threshold;
    }
    const std::size_t trials = 1 + row.random_trials;
    const std::size_t wins = (row.salient_success ? 1 : 0) + row.random_successes;
    row.mark = wins == trials ? "✓" : wins == 0 ? "×" : "△";
    return row;
}

std::string table2_csv(const StudyResult& result) {
    std::string csv =
        "variant,weight,salient_success,iou_sphere1,iou_sphere2,seam_distance_edges,cut_value,cut_edges,"
        "random_trials,random_successes,random_success_rate,mark,paper_mark\n";
    for (const auto& r : result.rows)
        csv += fmt::format(
            "{},{},{},{:.4f},{:.4f},{:.3f},{:.6g},{},{},{},{:.3f},{},{}\n", r.variant, r.weight,
            r.salient_success ? 1 : 0, r.iou_sphere1, r.iou_sphere2, r.seam_distance, r.cut_value, r.cut_edges,
            r.random_trials, r.random_successes,
            r.random_trials ? static_cast<double>(r.random_successes) / static_cast<double>(r.random_trials) : 0.0,
            r.mark, paper_mark(r.weight));
    return csv;
}

// table2.md: the paper's format, then the measurements behind each mark.
std::string table2_md(const StudyResult& result, const std::vector<Variant>& chosen, double threshold,
                      std::size_t pairs) {
    std::string md = "# Table 2, measured: binary segmentation of two overlapping spheres\n\n";
    md += fmt::format(
        "✓ every trial separates the spheres (IoU ≥ {} on both sides), △ some do, × none do. "
        "Trials: the salient poles plus {} seeded random pairs (one vertex per sphere).\n\n",
        threshold, pairs);
    md += "| weight function | | paper |";
    for (const auto& v : chosen) md += fmt::format(" {} |", v.name);
    md += "\n|---|---|---|";
    for (std::size_t i = 0; i < chosen.size(); ++i) md += "---|";
    md += "\n";
    const std::map<std::string, std::string> long_names = {
        {"M", "Stan Melax"},      {"RM", "Reciprocal Melax"},
        {"KL", "Kims-Levin"},     {"RKL", "Reciprocal Kims-Levin"},
        {"LT", "Lindstrom-Turk"}, {"RLT", "Reciprocal Lindstrom-Turk"}};
    for (EdgeWeight w : all_edge_weights()) {
        const std::string name = to_string(w);
        md += fmt::format("| {} | {} | {} |", long_names.at(name), name, paper_mark(name));
        for (const auto& v : chosen)
            for (const auto& r : result.rows)
                if (r.variant == v.name && r.weight == name) md += fmt::format(" {} |", r.mark);
        md += "\n";
    }
    md +=
        "\n## Measurements (salient poles; random pairs as successes/trials)\n\n"
        "| variant | weight | IoU sphere 1 | IoU sphere 2 | seam distance (mean edges) | cut value | cut edges | "
        "random |\n"
        "|---|---|---|---|---|---|---|---|\n";
    for (const auto& r : result.rows)
        md += fmt::format("| {} | {} | {:.3f} | {:.3f} | {:.2f} | {:.4g} | {} | {}/{} |\n", r.variant, r.weight,
                          r.iou_sphere1, r.iou_sphere2, r.seam_distance, r.cut_value, r.cut_edges, r.random_successes,
                          r.random_trials);
    md += "\nVariants:\n\n";
    for (const auto& v : chosen) md += fmt::format("- `{}`: {}\n", v.name, v.description);
    return md;
}

nlohmann::json rows_json(const StudyResult& result) {
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& r : result.rows)
        rows.push_back({{"variant", r.variant},
                        {"weight", r.weight},
                        {"salient_success", r.salient_success},
                        {"iou", {r.iou_sphere1, r.iou_sphere2}},
                        {"seam_distance_edges", r.seam_distance},
                        {"cut_value", r.cut_value},
                        {"cut_edges", r.cut_edges},
                        {"random_trials", r.random_trials},
                        {"random_successes", r.random_successes},
                        {"mark", r.mark},
                        {"paper_mark", paper_mark(r.weight)}});
    return rows;
}

}  // namespace

StudyResult run_duo_spheres_study(const StudyOptions& options, const std::filesystem::path& out_dir) {
    duo_spheres_study_keys().validate(options);
    const std::vector<Variant> chosen = chosen_variants(options.variants);
    BinaryCutOptions cut_opts;
    cut_opts.weights = options.weights;
    cut_opts.graph = options.graph;
    const auto pairs = static_cast<std::size_t>(options.random_pairs);
    const double threshold = options.success_iou;
    Config config(duo_spheres_study_schema());
    duo_spheres_study_keys().write(options, config);

    StudyResult result;
    nlohmann::json variants_json = nlohmann::json::array();
    Progress progress("duo-spheres study", chosen.size() * all_edge_weights().size());
    for (const auto& variant : chosen) {
        const StudyShape s = study_shape(variant, pairs, static_cast<std::uint64_t>(options.seed));
        variants_json.push_back({{"name", variant.name},
                                 {"description", variant.description},
                                 {"vertices", s.shape.mesh.n_vertices()},
                                 {"faces", s.shape.mesh.n_faces()},
                                 {"mean_edge_length", s.mean_edge},
                                 {"salient_terminals", {s.pole1, s.pole2}},
                                 {"shape", shape_config(s.params).to_json()}});
        for (EdgeWeight w : all_edge_weights()) {
            cut_opts.weight = w;
            result.rows.push_back(study_row(variant, s, cut_opts, threshold));
            progress.advance();
        }
    }
    write_text_atomically(out_dir / "table2.csv", table2_csv(result));
    write_text_atomically(out_dir / "table2.md", table2_md(result, chosen, threshold, pairs));
    write_text_atomically(
        out_dir / "report.json",
        nlohmann::json{{"variants", variants_json}, {"rows", rows_json(result)}, {"parameters", config.to_json()}}.dump(
            2) +
            "\n");
    write_config(out_dir / "config.toml", config, "skelseg duo-spheres-study");
    return result;
}

}  // namespace skelseg
