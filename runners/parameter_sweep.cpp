#include "runners/parameter_sweep.hpp"

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "pipeline/segment.hpp"
#include "runners/run_support.hpp"
#include "runners/slurm.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

namespace skelseg {
namespace fs = std::filesystem;

namespace {

// A sweep value as the text a --set would give it.
std::string sweep_value(const fs::path& file, const toml::node& n, const std::string& key) {
    if (const auto* str = n.as_string()) return str->get();
    if (const auto* i = n.as_integer()) return fmt::format("{}", i->get());
    if (const auto* d = n.as_floating_point()) return fmt::format("{}", d->get());
    if (const auto* b = n.as_boolean()) return b->get() ? "true" : "false";
    throw ConfigError(fmt::format("{}: sweep value of '{}' must be a number, boolean or string", file.string(), key));
}

void check_sweep_key(const fs::path& file, const std::string& key) {
    if (!segment_schema().find(key))
        throw ConfigError(fmt::format("{}: sweep key '{}' is not a parameter", file.string(), key));
}

// [sweep.grid]: every combination of the lists' values, the last key fastest.
void read_grid(const fs::path& file, const toml::table& grid, ParameterSweep& sw) {
    std::vector<std::vector<std::string>> values;
    for (const auto& [k, v] : grid) {
        const std::string key(k.str());
        check_sweep_key(file, key);
        const auto* arr = v.as_array();
        if (!arr || arr->empty())
            throw ConfigError(fmt::format("{}: sweep.grid.\"{}\" must be a non-empty list", file.string(), key));
        sw.keys.push_back(key);
        values.emplace_back();
        for (const auto& x : *arr) values.back().push_back(sweep_value(file, x, key));
    }
    std::vector<std::size_t> idx(values.size(), 0);
    while (!values.empty()) {
        std::vector<std::string> setting;
        for (std::size_t i = 0; i < values.size(); ++i) setting.push_back(values[i][idx[i]]);
        sw.settings.push_back(setting);
        std::size_t i = values.size();
        while (i > 0 && ++idx[i - 1] == values[i - 1].size()) idx[--i] = 0;
        if (i == 0) break;
    }
}

// [[sweep.list]]: one setting per entry; the keys are all entries' keys, unset ones empty.
void read_list(const fs::path& file, const toml::array& list, ParameterSweep& sw) {
    for (const auto& item : list) {
        const auto* tab = item.as_table();
        if (!tab) throw ConfigError(fmt::format("{}: every [[sweep.list]] entry must be a table", file.string()));
        for (const auto& [k, v] : *tab) {
            const std::string key(k.str());
            check_sweep_key(file, key);
            if (std::find(sw.keys.begin(), sw.keys.end(), key) == sw.keys.end()) sw.keys.push_back(key);
        }
    }
    for (const auto& item : list) {
        const auto* tab = item.as_table();
        std::vector<std::string> setting;
        for (const auto& key : sw.keys) {
            const auto* n = tab->get(key);
            setting.push_back(n ? sweep_value(file, *n, key) : std::string());
        }
        sw.settings.push_back(setting);
    }
}

}  // namespace

ParameterSweep load_parameter_sweep(const fs::path& file) {
    const toml::table t = parse_toml(file, "sweep");
    const auto* s = t["sweep"].as_table();
    if (!s) throw ConfigError(fmt::format("{}: no [sweep] table (base, output, grid or list)", file.string()));
    ParameterSweep sw;
    sw.file = file;
    const auto* base = s->get_as<std::string>("base");
    if (!base) throw ConfigError(fmt::format("{}: sweep.base (the experiment file) is missing", file.string()));
    sw.base = load_experiment(resolve_against(base->get(), file));
    const auto* output = s->get_as<std::string>("output");
    sw.output = resolve_against(output ? output->get() : "results/" + file.stem().string(), file);
    if (const auto* grid = s->get_as<toml::table>("grid"))
        read_grid(file, *grid, sw);
    else if (const auto* list = s->get_as<toml::array>("list"))
        read_list(file, *list, sw);
    else
        throw ConfigError(fmt::format("{}: the sweep needs [sweep.grid] or [[sweep.list]]", file.string()));
    // Every setting must be valid before anything runs.
    for (std::size_t i = 0; i < sw.settings.size(); ++i) experiment_config(sw.base, setting_sets(sw, i));
    return sw;
}

std::vector<std::string> setting_sets(const ParameterSweep& sw, std::size_t setting) {
    std::vector<std::string> sets;
    for (std::size_t k = 0; k < sw.keys.size(); ++k)
        if (!sw.settings[setting][k].empty()) sets.push_back(sw.keys[k] + "=" + sw.settings[setting][k]);
    return sets;
}

fs::path setting_dir(const ParameterSweep& sw, std::size_t setting) {
    return sw.output / fmt::format("s{:03}", setting);
}

namespace {
std::vector<std::string> joined(std::vector<std::string> a, const std::vector<std::string>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
}
}  // namespace

std::size_t run_parameter_sweep(const ParameterSweep& sw, const std::vector<std::string>& extra,
                                const ParameterSweepOptions& o) {
    struct Job {
        std::size_t setting;
        const ExperimentInput* input;
    };
    std::vector<Job> jobs;
    std::vector<Config> configs;
    for (std::size_t s = 0; s < sw.settings.size(); ++s) {
        configs.push_back(with_cache(experiment_config(sw.base, joined(setting_sets(sw, s), extra)), sw.output));
        fs::create_directories(setting_dir(sw, s));
        write_config(setting_dir(sw, s) / "config.toml", configs.back(), "skelseg sweep " + sw.file.string());
        for (const auto& in : sw.base.inputs) jobs.push_back({s, &in});
    }
    run_jobs(jobs.size(), o.jobs, false, [&](std::size_t j) {
        const Job& job = jobs[j];
        const RunRow row =
            run_or_resume(*job.input, configs[job.setting], setting_dir(sw, job.setting) / "runs" / job.input->name,
                          o.force, sw.base.parts_from_references);
        return std::pair<std::string, RunRow>{fmt::format("s{:03} {}", job.setting, job.input->name), row};
    });
    return collect_parameter_sweep(sw);
}

namespace {

// One setting's rows of sweep.csv and its line of sweep_means.csv, from its jobs; the runs that finished.
std::size_t collect_setting(const ParameterSweep& sw, std::size_t s, const std::vector<SweepJob>& jobs,
                            const std::vector<std::string>& averaged, std::string& all, std::string& means) {
    const std::string prefix = fmt::format("s{:03}", s);
    std::string values;
    for (const auto& v : sw.settings[s]) values += ',' + csv_field(v);
    std::size_t ok = 0, bad = 0;
    std::map<std::string, std::pair<double, std::size_t>> sums;
    for (const SweepJob& job : jobs) {
        if (job.setting != s) continue;
        const RunRow& r = job.row;
        all += prefix + values + ',' + csv_field(r.name) + ',' + r.status + ',' + csv_field(r.error);
        for (const auto& c : run_columns()) {
            const auto it = r.values.find(c);
            all += ',' + (it == r.values.end() ? std::string() : fmt_value(it->second));
        }
        all += '\n';
        bad += r.status == "failed";
        if (r.status != "ok") continue;
        ++ok;
        for (const auto& c : averaged)
            if (const auto it = r.values.find(c); it != r.values.end() && std::isfinite(it->second)) {
                sums[c].first += it->second;
                ++sums[c].second;
            }
    }
    means += fmt::format("{}{},{},{},{}", prefix, values, sw.base.inputs.size(), ok, bad);
    for (const auto& c : averaged) {
        const auto it = sums.find(c);
        const bool none = it == sums.end() || !it->second.second;
        means += ',' + (none ? std::string() : fmt_value(it->second.first / static_cast<double>(it->second.second)));
    }
    means += '\n';
    return ok;
}

}  // namespace

std::vector<SweepJob> sweep_jobs(const ParameterSweep& sw) {
    std::vector<SweepJob> jobs;
    for (std::size_t s = 0; s < sw.settings.size(); ++s)
        for (const auto& in : sw.base.inputs)
            jobs.push_back({jobs.size() + 1, s, collect_run(in, setting_dir(sw, s) / "runs" / in.name)});
    return jobs;
}

std::size_t write_sweep_tables(const ParameterSweep& sw, const std::vector<SweepJob>& jobs) {
    std::string all = "setting", means = "setting";
    for (const auto& k : sw.keys) {
        all += ',' + csv_field(k);
        means += ',' + csv_field(k);
    }
    all += ",name,status,error";
    for (const auto& c : run_columns()) all += ',' + c;
    all += '\n';
    means += ",runs,ok,failed";
    const std::vector<std::string> averaged = joined(metric_names(), {"parts", "human_parts", "seconds"});
    for (const auto& c : averaged) means += ",mean_" + c;
    means += '\n';
    std::size_t finished = 0;
    for (std::size_t s = 0; s < sw.settings.size(); ++s) finished += collect_setting(sw, s, jobs, averaged, all, means);
    fs::create_directories(sw.output);
    write_text_atomically(sw.output / "sweep.csv", all);
    write_text_atomically(sw.output / "sweep_means.csv", means);
    return finished;
}

std::size_t collect_parameter_sweep(const ParameterSweep& sw) {
    return write_sweep_tables(sw, sweep_jobs(sw));
}

void emit_parameter_sweep(const ParameterSweep& sw, const std::string& what, const std::string& program,
                          const std::vector<std::string>& extra, int cpus_per_task) {
    if (cpus_per_task < 1) throw ConfigError("--cpus-per-task must be at least 1");
    fs::create_directories(sw.output);
    std::ostringstream jobs;
    std::size_t n = 0;
    for (std::size_t s = 0; s < sw.settings.size(); ++s) {
        const std::vector<std::string> sets = joined(setting_sets(sw, s), extra);
        // The stage cache the local run would use (one for every setting, unless the config names one).
        const std::string cache =
            with_cache(experiment_config(sw.base, sets), fs::absolute(sw.output)).get_string("cache.dir");
        for (const auto& in : sw.base.inputs) {
            // As many threads as Slurm gave the task; one elsewhere (a line run by hand or by xargs).
            jobs << shell_quote(program) << " --threads \"${SLURM_CPUS_PER_TASK:-1}\" run "
                 << shell_quote(fs::absolute(sw.base.file).string()) << " -o "
                 << shell_quote(fs::absolute(setting_dir(sw, s)).string()) << " --only " << shell_quote(in.name);
            for (const auto& x : sets) jobs << " --set " << shell_quote(x);
            jobs << " --set " << shell_quote("cache.dir=" + cache) << '\n';
            ++n;
        }
    }
    write_text_atomically(sw.output / "jobs.txt", jobs.str());
    if (what == "slurm") {
        // Each task's stdout and stderr in its own files under OUTPUT/slurm (Slurm does not create
        // the folder); a resubmitted task writes over its earlier attempt's.
        const fs::path logs = fs::absolute(sw.output / "slurm").lexically_normal();
        fs::create_directories(logs);
        const fs::path script = fs::absolute(sw.output / "sweep.slurm").lexically_normal();
        const std::string text = fmt::format(
            "#!/bin/bash\n"
            "# skelseg sweep {0}: {1} jobs, one per line of jobs.txt. Submit with: skelseg sweep {0} --submit\n"
            "# (or: sbatch {2}); then: skelseg sweep {0} --collect, and --resubmit for what failed.\n"
            "# Options on sbatch's command line (or SBATCH_* variables) override these lines.\n"
            "#SBATCH --job-name=skelseg-sweep\n"
            "#SBATCH --array=1-{1}\n"
            "#SBATCH --cpus-per-task={3}\n"
            "#SBATCH --output={4}/task-%a.out\n"
            "#SBATCH --error={4}/task-%a.err\n"
            "set -euo pipefail\n"
            "eval \"$(sed -n \"${{SLURM_ARRAY_TASK_ID}}p\" {5})\"\n",
            sw.file.string(), n, shell_quote(script.string()), cpus_per_task, logs.string(),
            shell_quote(fs::absolute(sw.output / "jobs.txt").lexically_normal().string()));
        write_text_atomically(sw.output / "sweep.slurm", text);
    }
}

}  // namespace skelseg
