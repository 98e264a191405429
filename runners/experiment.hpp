#pragma once
//! Experiments (`skelseg run`): a segment config run over many inputs (runners/parameter_sweep.hpp
//! runs one over many settings).
//!
//! An experiment file is a segment config (the same `[voxel]`, `[sweep]`, ... tables) plus an
//! `[experiment]` table (name, output folder) and `[[inputs]]` entries: `files` (a path or glob,
//! `{data}` standing for the shared data folder) with an optional `ground_truth` pattern
//! (`{stem}` is the input's file name without extension) and `categories` (a TSV of id and
//! category), or `shape` (a built-in shape, its parts as ground truth). Each input becomes a run
//! folder `OUTPUT/runs/NAME` with `config.toml`, the segment outputs and `report.json`, written
//! last: a folder with a complete report is a finished run. A failed run writes `error.json`.
//! The experiment writes `summary.csv` and `summary.md` into OUTPUT.

#include "core/config.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace skelseg {

//! One input of an experiment: a mesh file or a built-in shape, with its references.
struct ExperimentInput {
    std::string name;                                 //!< run folder name: the file stem, or shape-NAME
    std::filesystem::path file;                       //!< the mesh, for file inputs
    std::string shape;                                //!< the built-in shape, for shape inputs
    std::vector<std::filesystem::path> ground_truth;  //!< reference .seg files (shape: its parts)
    std::string category;                             //!< from a categories TSV, or "shape"
};

//! An experiment file: its name, output folder and inputs.
struct Experiment {
    std::string name;                     //!< `[experiment] name`
    std::filesystem::path file;           //!< the experiment's TOML file
    std::filesystem::path output;         //!< resolved against the file's folder
    std::vector<ExperimentInput> inputs;  //!< every input, expanded from the globs
    //! `parts = "human"`: each model segmented into as many parts as its references have most
    //! often (the benchmark's "by model" protocol: segment.parts set per model); "auto" (default):
    //! as the config says.
    bool parts_from_references = false;
};

//! Reads an experiment file and expands its inputs. Throws ConfigError for a malformed file, a
//! glob that matches nothing, a `{data}` pattern when the data folder is absent (naming it),
//! or two inputs with the same name.
Experiment load_experiment(const std::filesystem::path& file);

//! segment_schema() values: defaults, the experiment file's parameter tables, then `sets`.
Config experiment_config(const Experiment& experiment, const std::vector<std::string>& sets);

//! One input's outcome, as summary.csv holds it.
struct RunRow {
    std::string name;                      //!< the run folder's name
    std::string input;                     //!< the mesh file or shape
    std::string category;                  //!< from the categories TSV
    std::string status;                    //!< "ok" (run now), "cached" (finished earlier), "failed"
    std::string error;                     //!< the failure's message
    std::map<std::string, double> values;  //!< faces, parts, human_parts, timings, metrics, ...
};

//! The columns of summary.csv after name, input, category, status and error.
const std::vector<std::string>& run_columns();

//! How an experiment runs.
struct RunOptions {
    bool force = false;               //!< rerun finished runs
    int jobs = 1;                     //!< inputs run in parallel
    std::optional<std::string> only;  //!< run just this input (by name)
    bool quiet_progress = false;      //!< no progress line
};

//! Runs (or resumes) every input into `output/runs/NAME`, then writes the summaries. A failing
//! input is recorded and the others go on.
std::vector<RunRow> run_experiment(const Experiment& ex, const Config& given, const std::filesystem::path& output,
                                   const RunOptions& o);

//! The row of a run folder as it stands (finished, failed or missing).
RunRow collect_run(const ExperimentInput& input, const std::filesystem::path& run_dir);

//! Writes summary.csv (one row per input) and summary.md (overall, per-category and per-model
//! means) into dir.
void write_summary(const std::filesystem::path& dir, const Experiment& experiment, const std::vector<RunRow>& rows);

//! An experiment's config with its stage cache beside the output (OUTPUT/cache) unless it names one.
Config with_cache(Config config, const std::filesystem::path& output);

//! One input's run into `dir`: a finished run with the same parameters and program is kept
//! ("cached") unless `force`; otherwise it runs, and a failure is written to error.json and comes
//! back as a "failed" row. With `parts_from_references`, segment.parts is the part count the
//! references give most often.
RunRow run_or_resume(const ExperimentInput& in, const Config& base, const std::filesystem::path& dir, bool force,
                     bool parts_from_references);

//! Runs `count` jobs, `parallel` at a time, and logs one progress line per finished job (unless
//! `quiet`): done/total, the job's label and status, failures so far, elapsed time and ETA.
//! `job(i)` returns the job's label and row.
void run_jobs(std::size_t count, int parallel, bool quiet,
              const std::function<std::pair<std::string, RunRow>(std::size_t)>& job);

}  // namespace skelseg
