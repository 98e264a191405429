#pragma once
//! Parameter sweeps (`skelseg sweep`): one experiment run at every setting of some config keys.
//! ("Sweep" alone is the sweep stage, sweep/: planes swept along skeleton branches.)
//!
//! A sweep file: `[sweep]` with `base` (an experiment file, relative to the sweep file),
//! `output`, and either `[sweep.grid]` (dotted key = list of values; every combination) or
//! `[[sweep.list]]` (one table of key = value per setting). Grid settings vary the last key
//! fastest. Each setting's runs go into OUTPUT/sNNN/runs/NAME, as an experiment's do.

#include "runners/experiment.hpp"

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace skelseg {

//! A sweep file: its base experiment, output folder and settings.
struct ParameterSweep {
    std::filesystem::path file;                      //!< the sweep file
    Experiment base;                                 //!< the experiment it runs at every setting
    std::filesystem::path output;                    //!< the sweep's folder
    std::vector<std::string> keys;                   //!< swept keys, sorted (TOML tables are unordered)
    std::vector<std::vector<std::string>> settings;  //!< per setting, one value per key (TOML text)
};
//! Reads a sweep file and its base experiment. Throws ConfigError for a malformed file, a key
//! that is not a parameter or a setting whose values are out of range (before anything runs).
ParameterSweep load_parameter_sweep(const std::filesystem::path& file);

//! `--set` overrides of one setting.
std::vector<std::string> setting_sets(const ParameterSweep& sweep, std::size_t setting);
//! The folder of one setting: OUTPUT/sNNN.
std::filesystem::path setting_dir(const ParameterSweep& sweep, std::size_t setting);

//! How a sweep runs locally.
struct ParameterSweepOptions {
    int jobs = 1;        //!< runs at a time
    bool force = false;  //!< rerun finished runs
};

//! Runs every (setting, input) job, `jobs` at a time, with a progress line, then collects.
//! Returns the number of finished jobs.
std::size_t run_parameter_sweep(const ParameterSweep& sweep, const std::vector<std::string>& extra_sets,
                                const ParameterSweepOptions& options);

//! One job of a sweep: its line of jobs.txt (1-based; the Slurm array task), its setting, and its
//! run folder as it stands (collect_run: the input's name, ok, failed or missing, the values).
struct SweepJob {
    std::size_t task = 0;     //!< its line of jobs.txt, 1-based
    std::size_t setting = 0;  //!< its setting's index
    RunRow row;               //!< its run folder's state and values
};
//! Every job, settings in order and inputs within each, as jobs.txt lists them; each run folder
//! read once.
std::vector<SweepJob> sweep_jobs(const ParameterSweep& sweep);

//! Aggregates the jobs into OUTPUT/sweep.csv (one row per job, a column per swept key) and
//! OUTPUT/sweep_means.csv (per setting: runs ok and failed, mean of every metric). Returns the
//! number of finished jobs.
std::size_t write_sweep_tables(const ParameterSweep& sweep, const std::vector<SweepJob>& jobs);
//! write_sweep_tables of sweep_jobs: whatever finished, aggregated.
std::size_t collect_parameter_sweep(const ParameterSweep& sweep);

//! Writes OUTPUT/jobs.txt (one `skelseg run` command per job, with as many threads as
//! SLURM_CPUS_PER_TASK, else 1) and, for slurm, OUTPUT/sweep.slurm (an array job over those
//! lines, `cpus_per_task` each, every task's output in OUTPUT/slurm/task-N.out and .err).
//! `program` is the skelseg executable to call.
void emit_parameter_sweep(const ParameterSweep& sweep, const std::string& what, const std::string& program,
                          const std::vector<std::string>& extra_sets, int cpus_per_task = 1);

}  // namespace skelseg
