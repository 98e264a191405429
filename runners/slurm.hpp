#pragma once
//! A parameter sweep on a Slurm cluster: its array job submitted with sbatch, the tasks still
//! queued or running read from squeue, and the failed or missing ones sent again.
//!
//! The array is OUTPUT/sweep.slurm over OUTPUT/jobs.txt (emit_parameter_sweep): task i runs line
//! i, the job of sweep_jobs()[i - 1]. The cluster is the one the environment names (SLURM_CONF,
//! or the system's); scripts/slurm-up starts one on this machine.

#include "runners/parameter_sweep.hpp"

#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace skelseg {

//! A shell command's exit status (-1 when it could not be run) and its stdout and stderr together.
struct CommandResult {
    int status = -1;
    std::string output;
};
//! Runs `command` through /bin/sh and waits for it.
CommandResult run_shell(const std::string& command);

//! `s` quoted for the shell: 'it'\''s'.
std::string shell_quote(const std::string& s);

//! Array task indices as sbatch's --array list, runs joined: {1, 2, 3, 5} → "1-3,5".
std::string array_spec(std::vector<std::size_t> tasks);

//! From squeue's `-h -r -o "%K %T %o"` lines (task index, state, batch script): the tasks whose
//! script is `script`, by index, with their state (PENDING, RUNNING, ...).
std::map<std::size_t, std::string> parse_squeue_tasks(const std::string& squeue_output, const std::string& script);

//! The tasks of this sweep's array jobs still queued or running. Empty when none was submitted
//! (no OUTPUT/slurm/submitted.tsv); throws InputError when squeue fails.
std::map<std::size_t, std::string> active_sweep_tasks(const ParameterSweep& sweep);

//! Submits OUTPUT/sweep.slurm: every task, or only `tasks`. Returns the job id and appends it to
//! OUTPUT/slurm/submitted.tsv. Throws InputError (with sbatch's message) when sbatch fails or the
//! script was never emitted.
std::string submit_sweep(const ParameterSweep& sweep, const std::vector<std::size_t>& tasks = {});

}  // namespace skelseg
