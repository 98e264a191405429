#include "runners/slurm.hpp"

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "runners/run_support.hpp"

#include <fmt/format.h>

#include <sys/wait.h>
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace skelseg {
namespace fs = std::filesystem;

CommandResult run_shell(const std::string& command) {
    CommandResult r;
    FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
    if (!pipe) return r;
    std::array<char, 4096> buf{};
    for (std::size_t n; (n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0;) r.output.append(buf.data(), n);
    const int status = ::pclose(pipe);
    r.status = status >= 0 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

std::string shell_quote(const std::string& s) {
    return fmt::format("'{}'", replace_all(s, "'", "'\\''"));
}

std::string array_spec(std::vector<std::size_t> tasks) {
    std::sort(tasks.begin(), tasks.end());
    tasks.erase(std::unique(tasks.begin(), tasks.end()), tasks.end());
    std::string spec;
    for (std::size_t i = 0; i < tasks.size();) {
        std::size_t j = i;
        while (j + 1 < tasks.size() && tasks[j + 1] == tasks[j] + 1) ++j;
        if (!spec.empty()) spec += ',';
        spec += j == i ? fmt::format("{}", tasks[i]) : fmt::format("{}-{}", tasks[i], tasks[j]);
        i = j + 1;
    }
    return spec;
}

std::map<std::size_t, std::string> parse_squeue_tasks(const std::string& squeue_output, const std::string& script) {
    std::map<std::size_t, std::string> tasks;
    std::istringstream in(squeue_output);
    for (std::string line; std::getline(in, line);) {
        std::istringstream fields(line);
        std::string index, state, command;
        if (!(fields >> index >> state)) continue;
        std::getline(fields >> std::ws, command);
        // A task that has not been split off its array yet shows as "N" once -r is given; a
        // job that is not an array shows "N/A" and is not ours.
        if (command != script || index.empty() ||
            !std::all_of(index.begin(), index.end(), [](char c) { return c >= '0' && c <= '9'; }))
            continue;
        tasks[static_cast<std::size_t>(std::stoull(index))] = state;
    }
    return tasks;
}

namespace {

fs::path script_path(const ParameterSweep& sw) {
    return fs::absolute(sw.output / "sweep.slurm").lexically_normal();
}

fs::path submitted_path(const ParameterSweep& sw) {
    return sw.output / "slurm" / "submitted.tsv";
}

// The first line of a tool's message, for one error line.
std::string first_line(const std::string& s) {
    const std::string t = s.substr(0, s.find('\n'));
    return t.empty() ? "no output" : t;
}

}  // namespace

std::map<std::size_t, std::string> active_sweep_tasks(const ParameterSweep& sw) {
    if (!fs::exists(submitted_path(sw))) return {};
    const CommandResult r = run_shell("squeue -h -r -o '%K %T %o'");
    if (r.status != 0)
        throw InputError(
            fmt::format("squeue failed (is the cluster up and SLURM_CONF set?): {}", first_line(r.output)));
    return parse_squeue_tasks(r.output, script_path(sw).string());
}

std::string submit_sweep(const ParameterSweep& sw, const std::vector<std::size_t>& tasks) {
    const fs::path script = script_path(sw);
    if (!fs::exists(script) || !fs::exists(sw.output / "jobs.txt"))
        throw InputError(fmt::format("{} and jobs.txt not found: emit them first (skelseg sweep {} --submit)",
                                     script.string(), sw.file.string()));
    const std::string command = fmt::format(
        "sbatch --parsable{} {}", tasks.empty() ? std::string() : fmt::format(" --array={}", array_spec(tasks)),
        shell_quote(script.string()));
    const CommandResult r = run_shell(command);
    std::string id = first_line(r.output);
    id = id.substr(0, id.find(';'));  // "JOBID;CLUSTER" on a federation
    const bool numeric = !id.empty() && std::all_of(id.begin(), id.end(), [](char c) { return c >= '0' && c <= '9'; });
    if (r.status != 0 || !numeric)
        throw InputError(
            fmt::format("sbatch failed (is the cluster up and SLURM_CONF set?): {}", first_line(r.output)));
    // A log of the submissions: job id, tasks, time. Appended, so earlier lines are never lost.
    fs::create_directories(submitted_path(sw).parent_path());
    const bool fresh = !fs::exists(submitted_path(sw));
    std::ofstream log(submitted_path(sw), std::ios::app);
    if (fresh) log << "job\ttasks\tsubmitted_unix\n";
    const auto now =
        std::chrono::duration_cast<std::chrono::seconds>(std::chrono::system_clock::now().time_since_epoch());
    log << id << '\t' << (tasks.empty() ? "all" : array_spec(tasks)) << '\t' << now.count() << '\n';
    if (!log) throw FileError(fmt::format("cannot append to {}", submitted_path(sw).string()));
    return id;
}

}  // namespace skelseg
