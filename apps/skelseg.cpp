// skelseg: the command-line program. One line on stderr and a non-zero exit for any error.

#include "apps/config_reference.hpp"
#include "core/clock.hpp"
#include "core/config.hpp"
#include "core/decimate.hpp"
#include "core/errors.hpp"
#include "core/interrupt.hpp"
#include "core/labels.hpp"
#include "core/mesh_info.hpp"
#include "core/mesh_io.hpp"
#include "core/metrics.hpp"
#include "core/progress.hpp"
#include "core/version.hpp"
#include "graphcut/binary_cut.hpp"
#include "pipeline/segment.hpp"
#include "pipeline/upstream.hpp"
#include "runners/demo.hpp"
#include "runners/duo_spheres_study.hpp"
#include "runners/experiment.hpp"
#include "runners/parameter_sweep.hpp"
#include "runners/serve.hpp"
#include "runners/slurm.hpp"
#include "runners/view.hpp"
#include "skeleton/skeleton.hpp"
#include "voxel/field.hpp"
#include "voxel/shapes.hpp"
#include "voxel/topology.hpp"
#include "voxel/voxelize.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <CLI/CLI.hpp>

#include <malloc.h>
#include <unistd.h>
#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <new>

namespace fs = std::filesystem;
using namespace skelseg;

namespace {

struct ConfigArgs {
    std::optional<fs::path> file;
    std::vector<std::string> sets;
};

void add_config_options(CLI::App* cmd, ConfigArgs& args, const std::string& set_help) {
    cmd->add_option("--config", args.file, "TOML file of parameters")->check(CLI::ExistingFile);
    cmd->add_option("--set", args.sets, set_help)->type_name("KEY=VALUE")->allow_extra_args(false);
}

std::string shapes_footer() {
    std::string s = "\nShapes and their parameters (--set key=value):\n";
    for (const auto& name : shape_names()) {
        s += fmt::format("\n{}: {}\n", name, shape_description(name));
        s += shape_schema(name).describe();
    }
    return s;
}

// For a mesh of several pieces: which of them overlap into one volume (segmented as that volume)
// and which lie apart (parts of their own), voxelized as `segment` does by default. Per volume,
// the face counts of its pieces, largest first; the last entry holds pieces no interior reaches.
std::vector<std::vector<std::size_t>> volumes_of_pieces(const TriangleSoup& soup) {
    const VoxelizeResult vox = voxelize(soup, VoxelizeOptions{});
    const VoxelTopology topo = voxel_topology(vox.mask);
    std::vector<Eigen::Vector3d> centroids;
    centroids.reserve(soup.triangles.size());
    for (const auto& t : soup.triangles)
        centroids.push_back((soup.points[static_cast<std::size_t>(t[0])] + soup.points[static_cast<std::size_t>(t[1])] +
                             soup.points[static_cast<std::size_t>(t[2])]) /
                            3.0);
    const SurfacePieces pieces = surface_pieces(soup.triangles, soup.points.size(), centroids, vox.mask.geom, topo);
    std::map<int, std::vector<std::size_t>> by_volume;
    for (std::size_t p = 0; p < pieces.volume.size(); ++p)
        by_volume[pieces.volume[p] < 0 ? INT_MAX : pieces.volume[p]].push_back(pieces.triangles[p]);
    std::vector<std::vector<std::size_t>> out;
    for (auto& [v, faces] : by_volume) {
        std::sort(faces.rbegin(), faces.rend());
        out.push_back(faces);
    }
    return out;
}

int run_info(const fs::path& mesh_path, bool json) {
    const LoadedMesh loaded = load_mesh(mesh_path);
    const MeshInfo info = analyze_mesh(loaded.soup, loaded.mesh.repair);
    std::vector<std::vector<std::size_t>> volumes;
    if (info.components.size() > 1) {
        try {
            volumes = volumes_of_pieces(loaded.soup);
        } catch (const InputError&) {
            // A mesh with no volume (flat, out of range) has no volumes to tell.
        }
    }
    if (json) {
        auto j = to_json(info);
        j["file"] = mesh_path.string();
        if (!volumes.empty()) j["volumes"] = volumes;
        std::cout << j.dump(2) << '\n';
    } else {
        std::cout << fmt::format("{:<24}{}\n", "file", mesh_path.string()) << to_text(info);
        if (!volumes.empty()) {
            std::cout << fmt::format(
                "{:<24}{} (at {}³: pieces apart are parts of their own, pieces that overlap are one volume)\n",
                "volumes", volumes.size(), VoxelizeOptions{}.resolution);
            for (std::size_t v = 0; v < volumes.size(); ++v)
                std::cout << fmt::format("  volume {:<15}{} piece{} ({} faces)\n", v, volumes[v].size(),
                                         volumes[v].size() == 1 ? "" : "s", fmt::join(volumes[v], ", "));
        }
    }
    return 0;
}

int run_shape(const std::string& name, const ConfigArgs& cfg, const fs::path& out,
              const std::optional<fs::path>& labels_out) {
    mesh_format_of(out);  // reject an unknown output format before the work
    const ConfigSchema& schema = shape_schema(name);
    const Config params = resolve_config(schema, cfg.file, cfg.sets);
    const ShapeResult shape = make_shape(name, params);
    write_mesh(out, shape.mesh);
    if (labels_out) write_seg(*labels_out, shape.labels);
    fs::path config_path = out;
    config_path.replace_extension(".config.toml");
    write_config(config_path, params, fmt::format("skelseg shape {}", name));
    spdlog::info("{}: {} vertices, {} faces, {} parts, voxel size {:.4g} -> {}", name, shape.mesh.n_vertices(),
                 shape.mesh.n_faces(), shape.part_names.size(), shape.voxel_size, out.string());
    return 0;
}

fs::path config_beside(fs::path out) {
    return out.replace_extension(".config.toml");
}

// What voxelizing did, on stdout; `topology`: the mask's, where counted (else the components are).
void print_voxelization(const fs::path& mesh_path, const VoxelizeResult& vox, const VoxelTopology* topology) {
    const auto& g = vox.mask.geom;
    std::cout << fmt::format(
        "{:<24}{}\n{:<24}{} x {} x {} ({} voxels), voxel size {:.6g}\n{:<24}{}\n{:<24}{} ({:.6g} cubic units)\n",
        "mesh", mesh_path.string(), "grid", g.dims[0], g.dims[1], g.dims[2], g.size(), g.voxel_size, "method",
        to_string(vox.method), "interior voxels", vox.mask.count, vox.mask.volume());
    // The components' sizes, from the topology where voxelize counted it.
    std::vector<std::size_t> parts;
    if (topology) {
        for (const auto& c : topology->components) parts.push_back(c.voxels);
        std::sort(parts.begin(), parts.end(), std::greater<>());
    } else {
        parts = interior_components(vox.mask);
    }
    std::cout << fmt::format(
        "{:<24}{} (voxels: {})\n", "interior components", parts.size(),
        fmt::join(parts.begin(), parts.begin() + static_cast<long>(std::min<std::size_t>(parts.size(), 8)), ", "));
    if (vox.specks_removed) std::cout << fmt::format("{:<24}{}\n", "specks removed", vox.specks_removed);
    if (vox.gaps.added + vox.gaps.removed)
        std::cout << fmt::format("{:<24}{} in, {} out (the level set's sign against the surface's crossings)\n",
                                 "centres corrected", vox.gaps.added, vox.gaps.removed);
    if (vox.gaps.voxels)
        std::cout << fmt::format("{:<24}{} voxels ({} face-neighbour pairs across the surface)\n", "gaps opened",
                                 vox.gaps.voxels, vox.gaps.edges);
    if (vox.perforations.voxels)
        std::cout << fmt::format("{:<24}{} voxels (voxel genus {} -> {})\n", "perforations filled",
                                 vox.perforations.voxels, vox.perforations.genus_before, vox.perforations.genus_after);
    if (vox.holes_filled) std::cout << fmt::format("{:<24}{}\n", "holes filled", vox.holes_filled);
    if (vox.method == VoxelizeMethod::Shell) std::cout << fmt::format("{:<24}{}\n", "shell voxels", vox.shell_voxels);
    std::cout << fmt::format("{:<24}{:.3f}\n", "voxelize seconds", vox.seconds);
}

VoxelizeResult voxelize_file(const fs::path& mesh_path, const TriangleSoup& soup, const Config& config,
                             bool for_field) {
    VoxelizeResult vox = for_field ? voxelize_for_field(soup, config) : voxelize(soup, volume_voxelize_options(config));
    print_voxelization(mesh_path, vox, vox.topology ? &*vox.topology : nullptr);
    return vox;
}

int run_voxelize(const fs::path& mesh_path, const ConfigArgs& cfg, const fs::path& out) {
    const Config config = resolve_config(volume_schema(), cfg.file, cfg.sets);
    const VoxelizeResult vox = voxelize_file(mesh_path, read_soup(mesh_path), config, false);
    write_mask_vdb(out, vox.mask);
    write_config(config_beside(out), config, "skelseg voxelize " + mesh_path.string());
    return 0;
}

int run_field(const fs::path& mesh_path, const ConfigArgs& cfg, const fs::path& out) {
    const Config config = resolve_config(volume_schema(), cfg.file, cfg.sets);
    const VoxelizeResult vox = voxelize_file(mesh_path, read_soup(mesh_path), config, true);
    const ForceField field = compute_field(vox.mask, field_options(config));
    std::cout << fmt::format(
        "{:<24}{}\n{:<24}{}\n{:<24}{:.3f} (charges {:.3f}, sum {:.3f}, normalize+divergence {:.3f})\n"
        "{:<24}{:.1f} MB\n",
        "charge voxels", field.charge_voxels, "field method", to_string(field.method), "field seconds",
        field.seconds_charges + field.seconds_sum + field.seconds_post, field.seconds_charges, field.seconds_sum,
        field.seconds_post, "sum working memory", static_cast<double>(field.working_bytes) / 1e6);
    write_field_vdb(out, field);
    write_config(config_beside(out), config, "skelseg field " + mesh_path.string());
    return 0;
}

int run_cut(const fs::path& mesh_path, const std::vector<std::string>& source_specs,
            const std::vector<std::string>& sink_specs, const std::optional<std::string>& weight,
            const std::optional<std::string>& graph, const ConfigArgs& cfg, const fs::path& out) {
    std::vector<std::string> sets = cfg.sets;
    if (weight) sets.push_back("cut.weight=" + *weight);
    if (graph) sets.push_back("cut.graph=" + *graph);
    const Config config = resolve_config(cut_schema(), cfg.file, sets);
    const LoadedMesh loaded = load_mesh(mesh_path);
    const TriMesh& mesh = loaded.mesh.tri;
    std::vector<int> sources, sinks;
    for (const auto& s : source_specs) sources.push_back(parse_vertex(mesh, s));
    for (const auto& s : sink_specs) sinks.push_back(parse_vertex(mesh, s));
    const BinaryCutOptions options = cut_options(config);
    const BinaryCut cut = binary_cut(mesh, sources, sinks, options);
    write_binary_cut(out, mesh, cut,
                     {{"mesh", mesh_path.string()},
                      {"weight", to_string(options.weight)},
                      {"graph", config.get_string("cut.graph")},
                      {"sources", sources},
                      {"sinks", sinks},
                      {"parameters", config.to_json()}});
    write_config(out / "config.toml", config, "skelseg cut " + mesh_path.string());
    std::cout << fmt::format(
        "{:<16}{}\n{:<16}{} ({} graph)\n{:<16}{:.6g}\n{:<16}{}\n{:<16}{} faces, area {:.6g}\n"
        "{:<16}{} faces, area {:.6g}\n{:<16}{:.3f} (weights {:.3f}, cut {:.3f})\n",
        "mesh", mesh_path.string(), "weight", to_string(options.weight), config.get_string("cut.graph"), "cut value",
        cut.value, "cut edges", cut.cut_edges.size(), "source side", cut.faces[0], cut.area[0], "sink side",
        cut.faces[1], cut.area[1], "seconds", cut.seconds_weights + cut.seconds_cut, cut.seconds_weights,
        cut.seconds_cut);
    return 0;
}

int run_study(const ConfigArgs& cfg, const fs::path& out) {
    const Config config = resolve_config(duo_spheres_study_schema(), cfg.file, cfg.sets);
    const StudyResult result = run_duo_spheres_study(duo_spheres_study_keys().read(config), out);
    std::cout << fmt::format("{:<14}{:<7}{:>8}{:>8}{:>8}{:>10}{:>9}  {}\n", "variant", "weight", "IoU 1", "IoU 2",
                             "seam", "random", "mark", "");
    for (const auto& r : result.rows)
        std::cout << fmt::format("{:<14}{:<7}{:>8.3f}{:>8.3f}{:>8.2f}{:>6}/{:<3}{:>6}\n", r.variant, r.weight,
                                 r.iou_sphere1, r.iou_sphere2, r.seam_distance, r.random_successes, r.random_trials,
                                 r.mark);
    std::cout << "table2.md and table2.csv in " << out.string() << "\n";
    return 0;
}

int run_eval(const fs::path& mesh_path, const fs::path& seg_path, const std::vector<fs::path>& refs, bool json) {
    const LoadedMesh loaded = load_mesh(mesh_path);
    const std::size_t faces = loaded.mesh.n_faces();
    const Labels seg = read_seg(seg_path, faces);
    std::vector<Labels> references;
    std::vector<std::string> names;
    for (const auto& r : refs) {
        references.push_back(read_seg(r, faces));
        names.push_back(r.string());
    }
    const ReferenceScores scores = score_against(loaded.mesh.tri, seg, references);
    if (json) {
        nlohmann::json j = {
            {"mesh", mesh_path.string()}, {"segmentation", seg_path.string()}, {"segments", count_labels(seg)}};
        j.update(to_json(scores, names));
        std::cout << j.dump(2) << '\n';
        return 0;
    }
    auto row = [](const std::string& name, const SegmentationScores& x) {
        const std::string cd = std::isfinite(x.cut_discrepancy) ? fmt::format("{:.6f}", x.cut_discrepancy) : "-";
        return fmt::format("{:<28}{:>10}{:>10.6f}{:>10.6f}{:>10.6f}{:>10.6f}{:>10.6f}{:>10.6f}{:>10.6f}{:>10.6f}\n",
                           name, cd, x.hamming, x.hamming_rm, x.hamming_rf, x.rand_index, x.gce, x.lce, x.gce_area,
                           x.lce_area);
    };
    std::cout << fmt::format("{:<28}{:>10}{:>10}{:>10}{:>10}{:>10}{:>10}{:>10}{:>10}{:>10}\n", "reference", "CD", "HD",
                             "Rm", "Rf", "1-RI", "GCE", "LCE", "GCE_area", "LCE_area");
    for (std::size_t i = 0; i < refs.size(); ++i) std::cout << row(refs[i].filename().string(), scores.each[i]);
    if (refs.size() > 1) std::cout << row("mean", scores.mean);
    return 0;
}

int run_skeleton(const fs::path& mesh_path, const ConfigArgs& cfg, const fs::path& out) {
    const Config config = resolve_config(skeleton_command_schema(), cfg.file, cfg.sets);
    const auto t0 = Clock::now();
    const TriangleSoup soup = read_soup(mesh_path);
    const Upstream up = compute_upstream(soup, upstream_options(config, build_mesh(soup).tri));
    print_voxelization(mesh_path, up.vox, &up.volume.topology);
    const ForceField& field = up.field;
    const SkeletonResult& sk = up.skeleton;
    const double total = seconds_since(t0);
    const auto& a = sk.analysis;
    std::size_t terminals = 0, branch_nodes = 0;
    for (std::size_t i = 0; i < a.degree.size(); ++i) {
        terminals += a.degree[i] == 1;
        branch_nodes += a.degree[i] >= 3;
    }
    std::cout << fmt::format(
        "{:<24}{}\n{:<24}{} ({} branch nodes, {} terminals), {} branches, {} rings, {} components\n"
        "{:<24}{:.3f} (field {:.3f}, critical points {:.3f}, core {:.3f}, level 1 {:.3f}, graph {:.3f}, smoothing "
        "{:.3f})\n",
        "critical points", sk.critical_points.size(), "skeleton points", sk.graph.points.size(), branch_nodes,
        terminals, a.branches.size(), a.rings, a.components, "seconds", total,
        field.seconds_charges + field.seconds_sum + field.seconds_post, sk.seconds_critical, sk.seconds_core,
        sk.seconds_level1, sk.seconds_graph, sk.seconds_smooth);
    nlohmann::json extra = {{"mesh", mesh_path.string()}, {"parameters", config.to_json()}};
    extra["seconds"] = {{"voxelize", up.vox.seconds},
                        {"field", field.seconds_charges + field.seconds_sum + field.seconds_post},
                        {"total", total}};
    write_skeleton(out, sk, field.geom, extra);
    write_config(out / "config.toml", config, "skelseg skeleton " + mesh_path.string());
    return 0;
}

int run_segment(const fs::path& mesh_path, const ConfigArgs& cfg, const fs::path& out,
                const std::vector<fs::path>& truth) {
    const Config config = resolve_config(segment_schema(), cfg.file, cfg.sets);
    const double seconds_start = process_age();
    const auto t_read = Clock::now();
    // Segmenting reads the half-edge mesh alone: the file's soup goes once it is built.
    const Mesh mesh = std::move(load_mesh(mesh_path).mesh);
    std::vector<Labels> refs;
    std::vector<std::string> names;
    for (const auto& t : truth) {
        refs.push_back(read_seg(t, mesh.n_faces()));
        names.push_back(t.string());
    }
    const double seconds_read = seconds_since(t_read);
    SegmentResult r = segment_mesh(mesh.tri, config);
    r.seconds_start = seconds_start;
    r.seconds_read = seconds_read;
    nlohmann::json extra = {{"mesh", mesh_path.string()}};
    if (!refs.empty()) {
        const auto t_score = Clock::now();
        extra["metrics"] = to_json(score_against(mesh.tri, r.labels, refs), names);
        r.seconds_score = seconds_since(t_score);
    }
    write_config(out / "config.toml", config, "skelseg segment " + mesh_path.string());
    const nlohmann::json report = write_segmentation(out, mesh.tri, r, config, extra);
    std::size_t accepted = 0;
    for (const auto& c : r.cuts) accepted += c.accepted;
    const auto& sec = report["seconds"];
    std::cout << fmt::format(
        "{:<20}{}\n{:<20}{} faces\n{:<20}{} ({} cutting points, {} accepted)\n"
        "{:<20}{:.3f} (voxelize {:.3f}, field {:.3f}, skeleton {:.3f}, sweep {:.3f}, boundary {:.3f}, graph {:.3f}, "
        "sheet {:.3f}, prepare {:.3f})\n",
        "mesh", mesh_path.string(), "faces", mesh.n_faces(), "parts", r.parts, r.cuts.size(), accepted, "seconds",
        sec["total"].get<double>(), sec["voxelize"].get<double>(), sec["field"].get<double>(),
        sec["skeleton"].get<double>(), sec["sweep"].get<double>(), sec["boundary"].get<double>(),
        sec["graph"].get<double>(), sec["sheet"].get<double>(), sec["prepare"].get<double>());
    if (extra.contains("metrics")) {
        const auto& m = extra["metrics"]["mean"];
        const auto& cd = m["cut_discrepancy"];  // null when neither side has a boundary
        std::cout << fmt::format("{:<20}1-RI {:.4f}, HD {:.4f}, GCE {:.4f}, LCE {:.4f}, CD {}\n", "vs ground truth",
                                 m["one_minus_rand_index"].get<double>(), m["hamming"].get<double>(),
                                 m["gce"].get<double>(), m["lce"].get<double>(),
                                 cd.is_number() ? fmt::format("{:.4f}", cd.get<double>()) : "n/a");
    }
    std::cout << "outputs in " << out.string() << "\n";
    return 0;
}

int run_run(const fs::path& file, const std::vector<std::string>& sets, const std::optional<fs::path>& out, bool force,
            int jobs, const std::optional<std::string>& only) {
    const Experiment ex = load_experiment(file);
    const Config config = experiment_config(ex, sets);
    const fs::path output = out ? *out : ex.output;
    RunOptions o;
    o.force = force;
    o.jobs = jobs;
    o.only = only;
    const auto rows = run_experiment(ex, config, output, o);
    std::size_t ok = 0, cached = 0, failed = 0;
    for (const auto& r : rows) {
        ok += r.status == "ok";
        cached += r.status == "cached";
        failed += r.status == "failed";
    }
    std::cout << fmt::format(
        "{}: {} inputs, {} run, {} finished earlier, {} failed\nsummary.csv and summary.md in {}\n", ex.name,
        rows.size(), ok, cached, failed, output.string());
    return failed ? 1 : 0;
}

struct SweepCommand {
    fs::path file;
    std::vector<std::string> sets;
    int jobs = 1;
    bool force = false;
    std::string emit;
    bool collect = false, submit = false, resubmit = false;
    int cpus_per_task = 1;
};

// The last non-empty line of a text file; empty when there is none.
std::string last_line_of(const fs::path& path) {
    std::ifstream in(path);
    std::string line, last;
    while (std::getline(in, line))
        if (!line.empty()) last = line;
    return last;
}

// After --collect: every job that did not finish, with its Slurm state where it is still queued
// or running; the count of those --resubmit would send.
std::size_t report_unfinished(const ParameterSweep& sw, const std::vector<SweepJob>& jobs) {
    std::map<std::size_t, std::string> active;
    try {
        active = active_sweep_tasks(sw);
    } catch (const InputError& e) {
        spdlog::warn("{}; queued and running tasks show as missing", e.what());
    }
    std::size_t resend = 0;
    for (const SweepJob& j : jobs) {
        const RunRow& r = j.row;
        if (r.status == "ok") continue;
        const auto a = active.find(j.task);
        std::string state = a != active.end() ? fmt::format("{} in Slurm", a->second)
                            : r.error.empty() ? r.status
                                              : r.status + ": " + r.error;
        // A task that ended without a result (cancelled, killed, out of time) says why in its log.
        const fs::path log = sw.output / "slurm" / fmt::format("task-{}.err", j.task);
        if (a == active.end() && r.status == "missing")
            if (const std::string last = last_line_of(log); !last.empty())
                state += fmt::format(" ({}: {})", log.string(), last);
        std::cout << fmt::format("s{:03} {} (task {}): {}\n", j.setting, r.name, j.task, one_line(state));
        resend += a == active.end();
    }
    if (resend > 0)
        std::cout << fmt::format("{} failed or missing: skelseg sweep {} --resubmit sends them again\n", resend,
                                 sw.file.string());
    return resend;
}

int run_parameter_sweep_cmd(const SweepCommand& c, const std::string& program) {
    const ParameterSweep sw = load_parameter_sweep(c.file);
    const std::size_t total = sw.settings.size() * sw.base.inputs.size();
    if (c.submit) {
        emit_parameter_sweep(sw, "slurm", program, c.sets, c.cpus_per_task);
        const std::string id = submit_sweep(sw);
        std::cout << fmt::format(
            "submitted job {}: {} tasks ({}); task output in {}\nthen: skelseg sweep {} --collect\n", id, total,
            (sw.output / "sweep.slurm").string(), (sw.output / "slurm").string(), c.file.string());
        return 0;
    }
    if (c.resubmit) {
        const std::map<std::size_t, std::string> active = active_sweep_tasks(sw);
        std::vector<std::size_t> tasks;
        for (const SweepJob& j : sweep_jobs(sw))
            if (j.row.status != "ok" && !active.contains(j.task)) tasks.push_back(j.task);
        if (tasks.empty()) {
            std::cout << fmt::format("nothing to resubmit: {} of {} tasks finished, {} queued or running\n",
                                     total - active.size(), total, active.size());
            return 0;
        }
        const std::string id = submit_sweep(sw, tasks);
        std::cout << fmt::format("resubmitted {} tasks ({}) as job {}\n", tasks.size(), array_spec(tasks), id);
        return 0;
    }
    if (!c.emit.empty()) {
        emit_parameter_sweep(sw, c.emit, program, c.sets, c.cpus_per_task);
        std::cout << fmt::format("{} jobs written to {}{}\n", total, (sw.output / "jobs.txt").string(),
                                 c.emit == "slurm" ? " and " + (sw.output / "sweep.slurm").string() : "");
        return 0;
    }
    std::size_t finished = 0;
    std::vector<SweepJob> jobs;
    if (c.collect) {
        jobs = sweep_jobs(sw);  // read once: for the tables and the list of what did not finish
        finished = write_sweep_tables(sw, jobs);
    } else {
        ParameterSweepOptions o;
        o.jobs = c.jobs;
        o.force = c.force;
        finished = run_parameter_sweep(sw, c.sets, o);
    }
    std::cout << fmt::format("{} settings x {} inputs: {} runs finished\nsweep.csv and sweep_means.csv in {}\n",
                             sw.settings.size(), sw.base.inputs.size(), finished, sw.output.string());
    if (c.collect) report_unfinished(sw, jobs);
    return finished == total ? 0 : 1;
}

int run_decimate(const fs::path& mesh_path, std::size_t faces, const fs::path& out) {
    const LoadedMesh loaded = load_mesh(mesh_path);
    if (faces < 4) throw InputError("decimate: --faces must be at least 4");
    const TriMesh coarse = decimate(loaded.mesh.tri, faces);
    write_mesh(out, coarse);
    std::cout << fmt::format("{}: {} faces -> {} faces, {}\n", mesh_path.string(), loaded.mesh.n_faces(),
                             coarse.n_faces(), out.string());
    return 0;
}

int run_demo_cmd(const fs::path& out, const ConfigArgs& cfg) {
    const Config config = resolve_config(demo_schema(), cfg.file, cfg.sets);
    const DemoResult result = run_demo(out, demo_keys().read(config));
    std::cout << fmt::format("{:<14}{:>9}{:>9}{:>7}{:>7}{:>7}{:>7}{:>10}{:>9}{:>8}{:>7}{:>7}{:>7}{:>8}{:>8}  {}\n",
                             "shape", "vertices", "faces", "parts", "found", "genus", "want", "interior", "charges",
                             "field s", "ends", "rings", "seg", "1-RI", "total s", "status");
    for (const auto& s : result.shapes) {
        if (!s.ok) {
            std::cout << fmt::format("{:<14}{:>117}  FAILED: {}\n", s.shape, "", s.error);
            continue;
        }
        const bool good =
            s.closed && s.components == 1 && s.genus == s.genus_expected && s.parts_labelled == s.parts_expected;
        std::cout << fmt::format(
            "{:<14}{:>9}{:>9}{:>7}{:>7}{:>7}{:>7}{:>10}{:>9}{:>8.2f}{:>7}{:>7}{:>7}{:>8.4f}{:>8.2f}  {}\n", s.shape,
            s.vertices, s.faces, s.parts_expected, s.parts_labelled, s.genus, s.genus_expected, s.interior_voxels,
            s.charge_voxels, s.field_seconds, s.skeleton_terminals, s.skeleton_rings, s.parts_segmented,
            s.one_minus_rand, s.seconds, good ? "ok" : "MISMATCH");
    }
    std::cout << "outputs in " << out.string() << "\n";
    if (!result.all_ok()) throw InputError("demo: some shapes failed (see summary.json)");
    return 0;
}

// Output paths are checked before any work, without writing anything: a folder where a folder
// goes, a file where a file goes, and a nearest existing ancestor that is a folder we may write in
// (the outputs are made when there is something to write).
void check_creatable(const fs::path& p) {
    std::error_code ec;
    fs::path up = fs::absolute(p).parent_path();
    while (!up.empty() && !fs::exists(up, ec) && up != up.parent_path()) up = up.parent_path();
    if (!fs::is_directory(up, ec))
        throw InputError(fmt::format("-o {}: {} is a file, not a folder", p.string(), up.string()));
    if (::access(up.c_str(), W_OK | X_OK) != 0)
        throw InputError(
            fmt::format("-o {}: cannot create it in {}: {}", p.string(), up.string(), std::strerror(errno)));
}

void check_folder_out(const fs::path& p) {
    std::error_code ec;
    if (fs::exists(p, ec) && !fs::is_directory(p, ec))
        throw InputError(fmt::format("-o {}: a file is there; the output is a folder", p.string()));
    if (!fs::exists(p, ec)) check_creatable(p);
}

void check_file_out(const fs::path& p) {
    std::error_code ec;
    if (fs::is_directory(p, ec))
        throw InputError(fmt::format("-o {}: a folder is there; the output is a file", p.string()));
    check_creatable(p);
}

// A subcommand: what checks its outputs before any work, and what runs it.
struct Command {
    const CLI::App* app;
    std::function<void()> check_outputs;
    std::function<int()> run;
};

int skelseg_main(int argc, char** argv) {
    CLI::App app{"skelseg: skeleton-driven segmentation of 3-D meshes"};
    app.require_subcommand(0, 1);
    app.set_version_flag("--version", fmt::format("skelseg {} (commit {})", version(), commit()));
    int threads = 0;
    std::string log_level = "info";
    bool quiet = false, progress = false;
    app.add_option("--threads", threads, "worker threads (default: all cores)")->check(CLI::Range(1, 1024));
    app.add_option("--log-level", log_level, "trace, debug, info, warn, error or off")
        ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
    app.add_flag("--quiet", quiet, "only warnings and errors; no progress");
    app.add_flag("--progress", progress, "show progress even when stderr is not a terminal");

    fs::path info_mesh;
    bool info_json = false;
    auto* info = app.add_subcommand("info", "counts, size and topology of a mesh (OFF, OBJ, PLY, STL)");
    info->add_option("MESH", info_mesh, "mesh file")->required();
    info->add_flag("--json", info_json, "print JSON instead of text");

    std::string shape_name;
    fs::path shape_out;
    std::optional<fs::path> shape_labels;
    ConfigArgs shape_cfg;
    auto* shape = app.add_subcommand("shape", "a procedural shape with ground-truth part labels");
    shape->add_option("NAME", shape_name, "shape name (see below)")->required();
    shape->add_option("-o,--output", shape_out, "output mesh (.off .obj .ply .stl)")->required();
    shape->add_option("--labels", shape_labels, "also write per-face part labels (.seg)");
    add_config_options(shape, shape_cfg, "set a shape parameter, e.g. --set radius=1.5 (repeatable)");
    shape->footer(shapes_footer());

    fs::path vox_mesh, vox_out;
    ConfigArgs vox_cfg;
    auto* vox = app.add_subcommand("voxelize", "voxelize a mesh into an interior mask (.vdb BoolGrid \"interior\")");
    vox->add_option("MESH", vox_mesh, "mesh file")->required();
    vox->add_option("-o,--output", vox_out, "output .vdb")->required();
    add_config_options(vox, vox_cfg, "set a parameter, e.g. --set voxel.resolution=128 (repeatable)");
    vox->footer("\nParameters:\n" + volume_schema().describe());

    fs::path field_mesh, field_out;
    ConfigArgs field_cfg;
    auto* field =
        app.add_subcommand("field", "the repulsive force field and its divergence (.vdb: force, divergence, interior)");
    field->add_option("MESH", field_mesh, "mesh file")->required();
    field->add_option("-o,--output", field_out, "output .vdb")->required();
    add_config_options(field, field_cfg, "set a parameter, e.g. --set field.method=direct (repeatable)");
    field->footer("\nParameters:\n" + volume_schema().describe());

    fs::path cut_mesh, cut_out;
    std::vector<std::string> cut_sources, cut_sinks;
    std::optional<std::string> cut_weight, cut_graph;
    ConfigArgs cut_cfg;
    auto* cut =
        app.add_subcommand("cut", "interactive binary segmentation: a min cut between source and sink vertices");
    cut->add_option("MESH", cut_mesh, "mesh file")->required();
    cut->add_option("--source", cut_sources, "source vertex: an index or a point x,y,z (nearest vertex); repeatable")
        ->required()
        ->allow_extra_args(false);
    cut->add_option("--sink", cut_sinks, "sink vertex: an index or a point x,y,z (nearest vertex); repeatable")
        ->required()
        ->allow_extra_args(false);
    cut->add_option("--weight", cut_weight, "edge weight: M, RM (default), KL, RKL, LT, RLT");
    cut->add_option("--graph", cut_graph, "vertices (default) or faces");
    cut->add_option("-o,--output", cut_out, "output folder")->required();
    add_config_options(cut, cut_cfg, "set a parameter, e.g. --set weights.epsilon=1e-9 (repeatable)");
    cut->footer("\nParameters:\n" + cut_schema().describe());

    fs::path study_out;
    ConfigArgs study_cfg;
    auto* study = app.add_subcommand("duo-spheres-study",
                                     "the duo-spheres paper's Table 2, measured (every weight, every variant)");
    study->add_option("-o,--output", study_out, "output folder")->required();
    add_config_options(study, study_cfg, "set a parameter, e.g. --set study.random_pairs=50 (repeatable)");
    study->footer("\nParameters:\n" + duo_spheres_study_schema().describe());

    fs::path eval_mesh, eval_seg;
    std::vector<fs::path> eval_refs;
    bool eval_json = false;
    auto* eval = app.add_subcommand("eval", "score a segmentation against references with the PSB metrics");
    eval->add_option("MESH", eval_mesh, "mesh file")->required();
    eval->add_option("SEG", eval_seg, "the segmentation (.seg, one label per face)")->required();
    eval->add_option("REF", eval_refs, "reference segmentations (.seg)")->required();
    eval->add_flag("--json", eval_json, "print JSON instead of a table");

    fs::path skel_mesh, skel_out = "skeleton-out";
    ConfigArgs skel_cfg;
    auto* skel = app.add_subcommand("skeleton",
                                    "the core and level-1 skeleton by force following (OBJ lines, .cg, CSV, report)");
    skel->add_option("MESH", skel_mesh, "mesh file")->required();
    skel->add_option("-o,--output", skel_out, "output folder")->capture_default_str();
    add_config_options(skel, skel_cfg, "set a parameter, e.g. --set skeleton.divergence_percent=0 (repeatable)");
    skel->footer("\nParameters:\n" + skeleton_command_schema().describe());

    fs::path seg_mesh, seg_out = "segment-out";
    std::vector<fs::path> seg_truth;
    ConfigArgs seg_cfg;
    auto* segment = app.add_subcommand(
        "segment", "the short-cut-rule segmentation (labels.seg, segmented.ply, skeleton, profiles, report)");
    segment->add_option("MESH", seg_mesh, "mesh file")->required();
    segment->add_option("-o,--output", seg_out, "output folder")->capture_default_str();
    segment->add_option("--ground-truth", seg_truth, "reference segmentations (.seg) to score against (repeatable)");
    add_config_options(segment, seg_cfg, "set a parameter, e.g. --set sweep.peak=0.5 (repeatable)");
    segment->footer("\nParameters:\n" + segment_schema().describe());

    fs::path run_file;
    std::vector<std::string> run_sets;
    std::optional<fs::path> run_out;
    bool run_force = false;
    int run_jobs = 1;
    std::optional<std::string> run_only;
    auto* run = app.add_subcommand(
        "run", "run an experiment file: every input segmented, resumable, summary.csv and summary.md");
    run->add_option("EXPERIMENT", run_file, "experiment file (.toml)")->required();
    run->add_option("--set", run_sets, "override a parameter, e.g. --set voxel.resolution=64 (repeatable)");
    run->add_option("-o,--output", run_out, "output folder (default: the experiment's experiment.output)");
    run->add_flag("--force", run_force, "rerun inputs that finished earlier");
    run->add_option("--jobs", run_jobs, "inputs run in parallel")->check(CLI::Range(1, 256))->capture_default_str();
    run->add_option("--only", run_only, "run only the input of this name");

    SweepCommand sw_cmd;
    auto* sweep = app.add_subcommand("sweep", "a parameter sweep over an experiment: sweep.csv and per-setting means");
    sweep->add_option("SWEEP", sw_cmd.file, "sweep file (.toml)")->required();
    sweep->add_option("--set", sw_cmd.sets, "a parameter for every setting (repeatable)");
    sweep->add_option("--jobs", sw_cmd.jobs, "jobs run in parallel")->check(CLI::Range(1, 256))->capture_default_str();
    sweep->add_flag("--force", sw_cmd.force, "rerun jobs that finished earlier");
    auto* emit_opt =
        sweep
            ->add_option("--emit", sw_cmd.emit,
                         "write the job list instead of running: list (jobs.txt) or slurm (jobs.txt + sweep.slurm)")
            ->check(CLI::IsMember({"list", "slurm"}));
    auto* collect_opt =
        sweep->add_flag("--collect", sw_cmd.collect, "only aggregate the jobs that finished and list the others");
    auto* submit_opt = sweep->add_flag("--submit", sw_cmd.submit,
                                       "emit sweep.slurm and submit it with sbatch (the cluster of SLURM_CONF)");
    auto* resubmit_opt = sweep->add_flag("--resubmit", sw_cmd.resubmit,
                                         "submit again the tasks that failed or are missing (not queued or running)");
    sweep->add_option("--cpus-per-task", sw_cmd.cpus_per_task, "CPUs (and threads) of each Slurm task")
        ->check(CLI::Range(1, 1024))
        ->capture_default_str();
    emit_opt->excludes(collect_opt, submit_opt, resubmit_opt);
    collect_opt->excludes(submit_opt, resubmit_opt);
    submit_opt->excludes(resubmit_opt);

    fs::path dec_mesh, dec_out;
    std::size_t dec_faces = 0;
    auto* dec = app.add_subcommand("decimate", "a coarser level of detail (OpenMesh quadric decimater)");
    dec->add_option("MESH", dec_mesh, "mesh file")->required();
    dec->add_option("--faces", dec_faces, "target face count")->required();
    dec->add_option("-o,--output", dec_out, "output mesh (format by extension)")->required();

    fs::path view_dir;
    std::optional<fs::path> view_out;
    auto* view =
        app.add_subcommand("view",
                           "one self-contained HTML page (three.js) of a segment or skeleton folder, or an index of an "
                           "experiment or sweep folder");
    view->add_option("DIR", view_dir, "a segment, skeleton, experiment or sweep output folder")->required();
    ViewOptions view_options;
    view->add_option("--max-faces", view_options.max_faces,
                     "show a mesh above this many faces decimated to about this many, each part's boundary kept (0: "
                     "the whole mesh)")
        ->capture_default_str();
    view->add_option("-o,--output", view_out,
                     "the page (default DIR/view.html; DIR/index.html for an experiment or sweep, whose runs get "
                     "their own view.html)");

    fs::path serve_input;
    ServeOptions serve_options;
    ConfigArgs serve_cfg;
    auto* serve = app.add_subcommand(
        "serve", "a local server of one mesh: brush source and sink, see the min cut; run the segmentation");
    serve->add_option("MESH_OR_FOLDER", serve_input, "a mesh file, or a segment output folder (its mesh and labels)")
        ->required();
    serve->add_option("--port", serve_options.port, "the port (0: any free one)")
        ->capture_default_str()
        ->check(CLI::Range(0, 65535));
    serve->add_option("--host", serve_options.host, "the address to listen on (beyond 127.0.0.1: a warning)")
        ->capture_default_str();
    serve->add_option("--token", serve_options.token, "the token every request must carry (default: a random one)");
    add_config_options(serve, serve_cfg,
                       "set a segment or cut parameter, e.g. --set cut.weight=RKL (repeatable; requests may override)");

    fs::path demo_out = "demo-out";
    ConfigArgs demo_cfg;
    auto* demo = app.add_subcommand("demo", "run every existing stage on the built-in shapes");
    demo->add_option("-o,--output", demo_out, "output folder")->capture_default_str();
    add_config_options(demo, demo_cfg, "set a parameter, e.g. --set demo.resolution=48 (repeatable)");
    demo->footer("\nParameters:\n" + demo_schema().describe());

    bool config_markdown = false;
    auto* config_cmd = app.add_subcommand("config", "every config key with its default, range and help");
    config_cmd->add_flag("--markdown", config_markdown, "print docs/config.md (Markdown tables) instead of text");

    const fs::path program = fs::absolute(fs::path(argv[0]));
    const std::vector<Command> commands = {
        {info, {}, [&] { return run_info(info_mesh, info_json); }},
        {shape, [&] { check_file_out(shape_out); },
         [&] { return run_shape(shape_name, shape_cfg, shape_out, shape_labels); }},
        {vox, [&] { check_file_out(vox_out); }, [&] { return run_voxelize(vox_mesh, vox_cfg, vox_out); }},
        {field, [&] { check_file_out(field_out); }, [&] { return run_field(field_mesh, field_cfg, field_out); }},
        {cut, [&] { check_folder_out(cut_out); },
         [&] { return run_cut(cut_mesh, cut_sources, cut_sinks, cut_weight, cut_graph, cut_cfg, cut_out); }},
        {study, [&] { check_folder_out(study_out); }, [&] { return run_study(study_cfg, study_out); }},
        {skel, [&] { check_folder_out(skel_out); }, [&] { return run_skeleton(skel_mesh, skel_cfg, skel_out); }},
        {eval, {}, [&] { return run_eval(eval_mesh, eval_seg, eval_refs, eval_json); }},
        {segment, [&] { check_folder_out(seg_out); },
         [&] { return run_segment(seg_mesh, seg_cfg, seg_out, seg_truth); }},
        {run,
         [&] {
             if (run_out) check_folder_out(*run_out);
         },
         [&] { return run_run(run_file, run_sets, run_out, run_force, run_jobs, run_only); }},
        {sweep, {}, [&] { return run_parameter_sweep_cmd(sw_cmd, program.string()); }},
        {dec, [&] { check_file_out(dec_out); }, [&] { return run_decimate(dec_mesh, dec_faces, dec_out); }},
        {view,
         [&] {
             if (view_out) check_file_out(*view_out);
         },
         [&] {
             const fs::path page = write_view(view_dir, view_out, view_options);
             std::cout << "view in " << page.string() << "\n";
             return 0;
         }},
        {demo, [&] { check_folder_out(demo_out); }, [&] { return run_demo_cmd(demo_out, demo_cfg); }},
        {serve,
         {},
         [&] {
             serve_options.config = serve_cfg.file;
             serve_options.sets = serve_cfg.sets;
             return run_serve(serve_input, serve_options);
         }},
        {config_cmd,
         {},
         [&] {
             std::cout << (config_markdown ? config_reference_markdown() : config_reference_text());
             return 0;
         }},
    };

    install_interrupt_handler();
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return app.exit(e);
        std::fprintf(stderr, "skelseg: error: %s (see --help)\n", one_line(e.what()).c_str());
        return 2;
    }

    try {
        auto logger = spdlog::stderr_color_mt("skelseg");
        logger->set_pattern("%^%l%$: %v");
        spdlog::set_default_logger(logger);
        spdlog::set_level(quiet ? spdlog::level::warn : spdlog::level::from_str(log_level));
        Progress::set_mode(quiet ? ProgressMode::Never : progress ? ProgressMode::Always : ProgressMode::Auto);
        const int n_threads = threads > 0 ? threads : tbb::info::default_concurrency();
        tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism,
                                        static_cast<std::size_t>(n_threads));

        for (const Command& c : commands) {
            if (!*c.app) continue;
            if (c.check_outputs) c.check_outputs();
            return c.run();
        }
        std::fprintf(stderr,
                     "skelseg: error: a command is required: info, shape, voxelize, field, skeleton, segment, run, "
                     "sweep, cut, duo-spheres-study, eval, decimate, view, serve, demo or config (see --help)\n");
        return 2;
    } catch (const InputError& e) {
        std::fprintf(stderr, "skelseg: error: %s\n", one_line(e.what()).c_str());
        return 1;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "skelseg: error: out of memory\n");
        return 3;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "skelseg: internal error: %s\n", one_line(e.what()).c_str());
        return 3;
    } catch (...) {
        std::fprintf(stderr, "skelseg: internal error: unknown exception\n");
        return 3;
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    // The grids and FFT buffers of every hierarchy level are allocated and freed again and again:
    // from the heap rather than fresh mmaps, and kept rather than trimmed, their pages are not
    // faulted in and zeroed by the kernel at every level (bench/README.md, "Allocation").
    mallopt(M_MMAP_THRESHOLD, 256 << 20);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    try {
        return skelseg_main(argc, argv);
    } catch (...) {
        std::fputs("skelseg: internal error: unknown exception\n", stderr);
        return 3;
    }
}
