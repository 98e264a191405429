#include "runners/experiment.hpp"

#include "core/atomic_file.hpp"
#include "core/clock.hpp"
#include "core/data_path.hpp"
#include "core/errors.hpp"
#include "core/labels.hpp"
#include "core/mesh_io.hpp"
#include "core/metrics.hpp"
#include "core/program_id.hpp"
#include "pipeline/level_cache.hpp"
#include "pipeline/segment.hpp"
#include "runners/run_support.hpp"
#include "voxel/shapes.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <glob.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <numeric>
#include <set>
#include <sstream>

namespace skelseg {
namespace fs = std::filesystem;
namespace {

// Expands {data}; throws naming the folder when the pattern needs it and it is absent.
std::string expand_data(const std::string& pattern, const fs::path& file) {
    if (pattern.find("{data}") == std::string::npos) return pattern;
    const auto data = data_dir();
    if (!data)
        throw ConfigError(fmt::format("{}: '{}' needs the shared data folder, not found at '{}' (set SKELSEG_DATA)",
                                      file.string(), pattern, data_dir_candidate().string()));
    return replace_all(pattern, "{data}", data->string());
}

std::vector<fs::path> glob_paths(const std::string& pattern) {
    glob_t g{};
    std::vector<fs::path> out;
    if (::glob(pattern.c_str(), 0, nullptr, &g) == 0)
        for (std::size_t i = 0; i < g.gl_pathc; ++i) out.emplace_back(g.gl_pathv[i]);
    ::globfree(&g);
    // Natural order: "10" after "9", so model ids sort as numbers.
    std::sort(out.begin(), out.end(), [](const fs::path& a, const fs::path& b) {
        const std::string x = a.stem().string(), y = b.stem().string();
        const bool nx = !x.empty() && std::all_of(x.begin(), x.end(), ::isdigit),
                   ny = !y.empty() && std::all_of(y.begin(), y.end(), ::isdigit);
        if (nx && ny && a.parent_path() == b.parent_path()) return std::stoll(x) < std::stoll(y);
        return a < b;
    });
    return out;
}

std::map<std::string, std::string> read_categories(const fs::path& tsv) {
    std::ifstream in(tsv);
    if (!in) throw FileError(fmt::format("categories file '{}' cannot be read", tsv.string()));
    std::map<std::string, std::string> out;
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
        std::istringstream row(line);
        std::string id, category;
        if (std::getline(row, id, '\t') && std::getline(row, category, '\t')) out[id] = category;
    }
    return out;
}

double num(const nlohmann::json& j) {
    return j.is_number() ? j.get<double>() : std::nan("");
}

// [experiment]: name, output and where the part counts come from.
void read_experiment_head(const fs::path& file, const toml::table& head, Experiment& ex) {
    for (const auto& [k, v] : head)
        if (k.str() != "name" && k.str() != "output" && k.str() != "parts")
            throw ConfigError(
                fmt::format("{}: unknown key experiment.{} (known: name, output, parts)", file.string(), k.str()));
    if (const auto* parts = head.get("parts")) {
        const auto* p = parts->as_string();
        if (!p || (p->get() != "auto" && p->get() != "human"))
            throw ConfigError(fmt::format("{}: experiment.parts must be \"auto\" or \"human\"", file.string()));
        ex.parts_from_references = p->get() == "human";
    }
    const auto* name = head.get_as<std::string>("name");
    ex.name = name ? name->get() : file.stem().string();
    const auto* output = head.get_as<std::string>("output");
    ex.output = resolve_against(output ? fs::path(output->get()) : fs::path("results") / ex.name, file);
}

// The inputs of one [[inputs]] entry: a built-in shape, or every file its pattern matches with its
// references and category.
std::vector<ExperimentInput> read_input(const fs::path& file, const toml::table& in, const std::string& where) {
    for (const auto& [k, v] : in)
        if (k.str() != "files" && k.str() != "shape" && k.str() != "ground_truth" && k.str() != "categories")
            throw ConfigError(
                fmt::format("{}: unknown key '{}' (known: files, shape, ground_truth, categories)", where, k.str()));
    auto str = [&](const char* key) -> std::optional<std::string> {
        if (const auto* s = in.get_as<std::string>(key)) return s->get();
        if (in.contains(key)) throw ConfigError(fmt::format("{}: '{}' must be a string", where, key));
        return std::nullopt;
    };
    const auto files = str("files"), shape = str("shape"), truth = str("ground_truth"), cats = str("categories");
    if (files.has_value() == shape.has_value()) throw ConfigError(where + " needs exactly one of 'files' and 'shape'");
    if (shape) {
        shape_schema(*shape);  // throws naming the known shapes
        return {{fmt::format("shape-{}", *shape), {}, *shape, {}, "shape"}};
    }
    std::map<std::string, std::string> categories;
    if (cats) categories = read_categories(resolve_against(expand_data(*cats, file), file));
    const std::string pattern = resolve_against(expand_data(*files, file), file).string();
    const auto paths = glob_paths(pattern);
    if (paths.empty()) throw ConfigError(fmt::format("{}: files '{}' match no file", where, pattern));
    std::vector<ExperimentInput> out;
    for (const auto& p : paths) {
        ExperimentInput x;
        x.file = p;
        x.name = p.stem().string();
        if (truth)
            x.ground_truth =
                glob_paths(resolve_against(replace_all(expand_data(*truth, file), "{stem}", x.name), file).string());
        const auto c = categories.find(x.name);
        x.category = c == categories.end() ? "" : c->second;
        out.push_back(std::move(x));
    }
    return out;
}

}  // namespace

Experiment load_experiment(const fs::path& file) {
    const toml::table t = parse_toml(file, "experiment");
    Experiment ex;
    ex.file = file;
    const auto* head = t["experiment"].as_table();
    if (!head) throw ConfigError(fmt::format("{}: no [experiment] table (name, output)", file.string()));
    read_experiment_head(file, *head, ex);
    const auto* inputs = t["inputs"].as_array();
    if (!inputs || inputs->empty()) throw ConfigError(fmt::format("{}: no [[inputs]] (files or shape)", file.string()));
    std::set<std::string> names;
    for (std::size_t i = 0; i < inputs->size(); ++i) {
        const auto* in = (*inputs)[i].as_table();
        const std::string where = fmt::format("{}: inputs[{}]", file.string(), i);
        if (!in) throw ConfigError(where + " is not a table");
        for (auto& x : read_input(file, *in, where)) {
            if (!names.insert(x.name).second)
                throw ConfigError(fmt::format("{}: two inputs are named '{}'", where, x.name));
            ex.inputs.push_back(std::move(x));
        }
    }
    return ex;
}

Config experiment_config(const Experiment& ex, const std::vector<std::string>& sets) {
    Config config(segment_schema());
    apply_config_file(config, ex.file, {"experiment", "inputs"});
    for (const auto& o : sets) {
        const auto eq = o.find('=');
        if (eq == std::string::npos || eq == 0)
            throw ConfigError(fmt::format("--set '{}' is not of the form key=value", o));
        config.set_from_string(o.substr(0, eq), o.substr(eq + 1));
    }
    return config;
}

const std::vector<std::string>& run_columns() {
    static const std::vector<std::string> cols = [] {
        std::vector<std::string> c = {
            "faces",       "parts",   "human_parts", "references",  "cutting_points",  "cuts_accepted", "seconds",
            "s_voxelize",  "s_field", "s_skeleton",  "s_sweep",     "s_boundary",      "s_graph",       "peak_rss_mb",
            "voxel_genus", "rings",   "rings_match", "ring_target", "rings_on_target", "part_failures"};
        c.insert(c.end(), metric_names().begin(), metric_names().end());
        return c;
    }();
    return cols;
}

RunRow collect_run(const ExperimentInput& input, const fs::path& dir) {
    RunRow row{input.name, input.file.empty() ? input.shape : input.file.string(), input.category, "missing", "", {}};
    const auto report = read_json(dir / "report.json");
    if (report.is_object() && report.value("complete", false)) {
        row.status = "ok";
        auto& v = row.values;
        v["faces"] = num(report["faces"]);
        v["parts"] = num(report["parts"]);
        v["cutting_points"] = num(report["cutting_points"]);
        v["cuts_accepted"] = num(report["cuts_accepted"]);
        const auto& s = report["seconds"];
        v["seconds"] = num(s["total"]);
        v["s_voxelize"] = num(s["voxelize"]);
        v["s_field"] = num(s["field"]);
        v["s_skeleton"] = num(s["skeleton"]);
        v["s_sweep"] = num(s["sweep"]);
        v["s_boundary"] = num(s["boundary"]);
        v["s_graph"] = num(s["graph"]);
        v["peak_rss_mb"] = num(report["peak_rss_kb"]) / 1024.0;
        v["part_failures"] =
            report.contains("part_failures") ? static_cast<double>(report["part_failures"].size()) : 0.0;
        if (report.contains("topology")) {
            const auto& t = report["topology"];
            v["voxel_genus"] = num(t["voxel_genus"]);
            v["rings"] = num(t["rings"]);
            v["rings_match"] = t.value("rings_match_genus", false) ? 1.0 : 0.0;
            if (t.contains("ring_target")) {
                v["ring_target"] = num(t["ring_target"]);
                v["rings_on_target"] = t.value("rings_match_target", false) ? 1.0 : 0.0;
            }
        }
        v["human_parts"] = report.contains("human_parts") ? num(report["human_parts"]) : std::nan("");
        v["references"] = report.contains("metrics") ? num(report["metrics"]["count"]) : 0.0;
        if (report.contains("metrics")) {
            const auto& m = report["metrics"]["mean"];
            v["cd"] = num(m["cut_discrepancy"]);
            v["hd"] = num(m["hamming"]);
            v["rm"] = num(m["hamming_rm"]);
            v["rf"] = num(m["hamming_rf"]);
            v["one_minus_ri"] = num(m["one_minus_rand_index"]);
            v["gce"] = num(m["gce"]);
            v["lce"] = num(m["lce"]);
            v["gce_area"] = num(m["gce_area"]);
            v["lce_area"] = num(m["lce_area"]);
        }
        return row;
    }
    const auto error = read_json(dir / "error.json");
    if (error.is_object()) {
        row.status = "failed";
        row.error = error.value("error", std::string("unknown error"));
    }
    return row;
}

namespace {

// Runs one input into its folder; report.json is written last, so a crash leaves no report.
void run_one(const ExperimentInput& input, const Config& config, const fs::path& dir) {
    fs::create_directories(dir);
    fs::remove(dir / "error.json");
    fs::remove(dir / "report.json");
    write_config(dir / "config.toml", config, "skelseg run: " + input.name);
    TriMesh mesh;
    std::vector<Labels> refs;
    const auto t_read = Clock::now();  // reading (or making) the mesh and its references
    if (!input.shape.empty()) {
        ShapeResult shape = make_shape(input.shape);
        mesh = std::move(shape.mesh);
        refs.push_back(shape.labels);
        write_seg(dir / "ground_truth.seg", shape.labels);
    } else {
        LoadedMesh loaded = load_mesh(input.file);
        mesh = std::move(loaded.mesh.tri);
        for (const auto& g : input.ground_truth) refs.push_back(read_seg(g, mesh.n_faces()));
    }
    const double seconds_read = seconds_since(t_read);
    SegmentResult r = segment_mesh(mesh, config);
    r.seconds_read = seconds_read;
    nlohmann::json extra = {{"input", input.file.empty() ? input.shape : input.file.string()}, {"name", input.name}};
    const auto t_score = Clock::now();
    if (!refs.empty()) {
        std::vector<std::string> names;
        for (const auto& g : input.ground_truth) names.push_back(g.string());
        extra["metrics"] = to_json(score_against(mesh, r.labels, refs), names);
        double human_parts = 0.0;
        for (const auto& ref : refs) human_parts += static_cast<double>(count_labels(ref));
        extra["human_parts"] = human_parts / static_cast<double>(refs.size());
        r.seconds_score = seconds_since(t_score);
    }
    // The report is written last, after every other output: "complete" marks the finished run.
    extra["complete"] = true;
    write_segmentation(dir, mesh, r, config, extra);
}

// The parameters that decide a run's results: all but the stage cache's (cache.*: it changes
// how long a run takes, not what it finds).
nlohmann::json deciding_parameters(nlohmann::json parameters) {
    static const ConfigSchema cache = cache_schema();
    for (const auto& p : cache.params()) parameters.erase(p.key);
    return parameters;
}

// A finished run is reused only if the same parameters and the same build of the program made it.
bool same_parameters(const fs::path& dir, const Config& config) {
    const auto report = read_json(dir / "report.json");
    return report.is_object() && report.contains("parameters") && report["parameters"].is_object() &&
           deciding_parameters(report["parameters"]) == deciding_parameters(config.to_json()) &&
           report.value("program", std::string()) == program_id();
}

// The part count the references give most often (the smaller on a tie).
std::int64_t reference_part_count(const ExperimentInput& in) {
    std::map<std::size_t, int> votes;
    if (!in.shape.empty()) ++votes[count_labels(make_shape(in.shape).labels)];
    for (const auto& g : in.ground_truth) ++votes[count_labels(read_seg(g))];
    std::size_t best = 0;
    int most = 0;
    for (const auto& [parts, n] : votes)
        if (n > most) best = parts, most = n;
    return static_cast<std::int64_t>(best);
}

}  // namespace

// An experiment or sweep keeps its stage cache beside its output unless the config names one.
Config with_cache(Config config, const fs::path& output) {
    if (config.get_string("cache.dir").empty()) config.set("cache.dir", (output / "cache").string());
    return config;
}

RunRow run_or_resume(const ExperimentInput& in, const Config& base, const fs::path& dir, bool force,
                     bool parts_from_references) {
    Config config = base;
    if (parts_from_references) {
        try {
            config.set("segment.parts", reference_part_count(in));
        } catch (const std::exception&) {
            // An unreadable reference fails the run below, with its own message.
        }
    }
    RunRow row = collect_run(in, dir);
    if (!force && row.status == "ok" && same_parameters(dir, config)) {
        row.status = "cached";
        return row;
    }
    try {
        run_one(in, config, dir);
        return collect_run(in, dir);
    } catch (const std::exception& e) {
        write_text_atomically(dir / "error.json",
                              nlohmann::json{{"input", in.name}, {"error", e.what()}}.dump(2) + "\n");
        row = collect_run(in, dir);
        row.error = e.what();
        row.status = "failed";
        return row;
    }
}

void run_jobs(std::size_t count, int parallel, bool quiet,
              const std::function<std::pair<std::string, RunRow>(std::size_t)>& job) {
    std::atomic<std::size_t> done{0}, failed{0};
    std::mutex log;
    const auto t0 = Clock::now();
    tbb::task_arena arena(std::max(1, parallel));
    arena.execute([&] {
        tbb::parallel_for(std::size_t{0}, count, std::size_t{1}, [&](std::size_t i) {
            const auto [label, row] = job(i);
            if (row.status == "failed") ++failed;
            const std::size_t n = ++done;
            const double el = seconds_since(t0);
            const double eta = el / static_cast<double>(n) * static_cast<double>(count - n);
            std::lock_guard lock(log);
            if (!quiet)
                spdlog::info("[{}/{}] {} {}{} ({} failed, {:.0f} s elapsed, ETA {:.0f} s)", n, count, label, row.status,
                             row.error.empty() ? "" : ": " + row.error, failed.load(), el, eta);
        });
    });
}

std::vector<RunRow> run_experiment(const Experiment& ex, const Config& given, const fs::path& output,
                                   const RunOptions& o) {
    const Config config = with_cache(given, output);
    std::vector<const ExperimentInput*> todo;
    for (const auto& in : ex.inputs)
        if (!o.only || in.name == *o.only) todo.push_back(&in);
    if (o.only && todo.empty())
        throw ConfigError(fmt::format("--only '{}' names no input of {}", *o.only, ex.file.string()));
    fs::create_directories(output);
    write_config(output / "config.toml", config, "skelseg run " + ex.file.string());
    std::vector<RunRow> rows(todo.size());
    run_jobs(todo.size(), o.jobs, o.quiet_progress, [&](std::size_t i) {
        rows[i] = run_or_resume(*todo[i], config, output / "runs" / todo[i]->name, o.force, ex.parts_from_references);
        return std::pair<std::string, RunRow>{todo[i]->name, rows[i]};
    });
    write_summary(output, ex, rows);
    return rows;
}

namespace {

using Rows = std::vector<const RunRow*>;

std::string summary_csv(const std::vector<RunRow>& rows) {
    std::string csv = "name,input,category,status,error";
    for (const auto& c : run_columns()) csv += ',' + c;
    csv += '\n';
    for (const auto& r : rows) {
        csv += csv_field(r.name) + ',' + csv_field(r.input) + ',' + csv_field(r.category) + ',' + r.status + ',' +
               csv_field(r.error);
        for (const auto& c : run_columns()) {
            const auto it = r.values.find(c);
            csv += ',' + (it == r.values.end() ? std::string() : fmt_value(it->second));
        }
        csv += '\n';
    }
    return csv;
}

// The mean of a value over the rows that have it finite; NaN when none does.
double mean_of(const Rows& rs, const std::string& key) {
    double s = 0;
    std::size_t n = 0;
    for (const auto* r : rs) {
        const auto it = r->values.find(key);
        if (it != r->values.end() && std::isfinite(it->second)) {
            s += it->second;
            ++n;
        }
    }
    return n ? s / static_cast<double>(n) : std::nan("");
}

std::string cell(double v, int digits = 3) {
    return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : std::string("–");
}

bool flag(const RunRow* r, const char* key) {
    const auto m = r->values.find(key);
    return m != r->values.end() && m->second == 1.0;
}

constexpr const char* kSetHeader =
    "| {} | models | failed | CD | Hamming | GCE | LCE | 1 − RI | parts | human parts | one-part | rings = genus | "
    "rings = target | s / model |\n"
    "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";

// One line of the summary table for a set of runs: failures, mean metrics and ring counts.
std::string set_line(const std::string& label, const Rows& all) {
    Rows ok;
    std::size_t failed = 0, one = 0, match = 0, on_target = 0;
    for (const auto* r : all) {
        if (r->status == "failed" || r->status == "missing") {
            ++failed;
            continue;
        }
        ok.push_back(r);
        one += r->values.at("parts") == 1.0;
        match += flag(r, "rings_match");
        on_target += flag(r, "rings_on_target");
    }
    std::string s = fmt::format("| {} | {} | {} |", label, all.size(), failed);
    for (const char* k : {"cd", "hd", "gce_area", "lce_area", "one_minus_ri"})
        s += fmt::format(" {} |", cell(mean_of(ok, k)));
    s += fmt::format(" {} | {} | {} | {} of {} | {} of {} | {} |\n", cell(mean_of(ok, "parts"), 1),
                     cell(mean_of(ok, "human_parts"), 1), one, match, ok.size(), on_target, ok.size(),
                     cell(mean_of(ok, "seconds"), 2));
    return s;
}

// The slowest three, for the cost bound.
std::string slowest_note(const Rows& all) {
    Rows timed;
    for (const auto* r : all)
        if (r->values.count("seconds") && std::isfinite(r->values.at("seconds"))) timed.push_back(r);
    std::stable_sort(timed.begin(), timed.end(), [](const RunRow* a, const RunRow* b) {
        return a->values.at("seconds") > b->values.at("seconds");
    });
    if (timed.empty()) return "";
    std::string md = "\nSlowest:";
    for (std::size_t i = 0; i < std::min<std::size_t>(3, timed.size()); ++i)
        md += fmt::format("{} {} {:.2f} s", i ? "," : "", timed[i]->name, timed[i]->values.at("seconds"));
    return md + ".\n";
}

// Where the rings differ from the voxel genus, and why: at the surface's smaller genus (parts
// closer than a voxel join in the voxels), or short of the target.
std::string ring_notes(const Rows& all) {
    std::string capped, short_of;
    for (const auto* r : all) {
        const auto g = r->values.find("voxel_genus"), k = r->values.find("rings"), t = r->values.find("ring_target");
        if (g == r->values.end() || k == r->values.end() || !std::isfinite(g->second) ||
            r->values.at("rings_match") == 1.0)
            continue;
        const bool on = flag(r, "rings_on_target");
        const double aim = t != r->values.end() && std::isfinite(t->second) ? t->second : g->second;
        std::string& list = on ? capped : short_of;
        list += fmt::format(
            "{}{} ({:.0f}{})", list.empty() ? "" : ", ", r->name, g->second,
            on ? fmt::format(" → {:.0f}", k->second) : fmt::format(", target {:.0f}, rings {:.0f}", aim, k->second));
    }
    std::string md;
    if (!capped.empty())
        md +=
            "\nRings at the surface's genus, below the voxel genus (parts closer than a voxel, or passing through "
            "each other, join in the voxels; `voxel.carve_gaps` and `voxel.correct_sign` open such joins): " +
            capped + ".\n";
    if (!short_of.empty()) md += "\nRings short of the target: " + short_of + ".\n";
    return md;
}

std::string model_table(const std::vector<RunRow>& rows) {
    std::string md =
        "\n| model | category | status | CD | Hamming | GCE | LCE | 1 − RI | parts | human parts | voxel genus | ring "
        "target | rings | seconds |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& r : rows) {
        auto v = [&](const std::string& k, int d = 3) {
            const auto it = r.values.find(k);
            return it == r.values.end() ? std::string("–") : cell(it->second, d);
        };
        md +=
            fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", r.name, r.category,
                        r.status == "failed" ? "failed: " + replace_all(r.error, "|", "/") : r.status, v("cd"), v("hd"),
                        v("gce_area"), v("lce_area"), v("one_minus_ri"), v("parts", 0), v("human_parts", 1),
                        v("voxel_genus", 0), v("ring_target", 0), v("rings", 0), v("seconds", 2));
    }
    return md;
}

}  // namespace

void write_summary(const fs::path& dir, const Experiment& ex, const std::vector<RunRow>& rows) {
    write_text_atomically(dir / "summary.csv", summary_csv(rows));
    // summary.md: overall, per category, per model.
    Rows all;
    std::vector<std::string> categories;
    for (const auto& r : rows) {
        all.push_back(&r);
        if (!r.category.empty() && std::find(categories.begin(), categories.end(), r.category) == categories.end())
            categories.push_back(r.category);
    }
    std::string md = fmt::format(
        "# {}\n\nExperiment `{}`; metrics are means over each model's references, then over models "
        "(lower is better; GCE and LCE weight faces by area, Hamming is (Rm + Rf) / 2). "
        "Parameters: `config.toml` beside this file.\n\n",
        ex.name, ex.file.filename().string());
    md += fmt::format(fmt::runtime(kSetHeader), "set") + set_line("all", all);
    if (categories.size() > 1) {
        md += "\n" + fmt::format(fmt::runtime(kSetHeader), "category");
        for (const auto& c : categories) {
            Rows in;
            for (const auto* r : all)
                if (r->category == c) in.push_back(r);
            md += set_line(c, in);
        }
    }
    md += slowest_note(all) + ring_notes(all) + model_table(rows);
    write_text_atomically(dir / "summary.md", md);
}

}  // namespace skelseg
