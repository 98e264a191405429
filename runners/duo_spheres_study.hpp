#pragma once
//! The duo-spheres study: Table 2 of the duo-spheres paper, measured. Every edge weight cuts
//! two overlapping spheres between terminals on either sphere (the salient poles and seeded
//! random pairs), on several variants of the object.

#include "core/config.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace skelseg {

//! study.* keys (with weights.*).
ParamSchema duo_spheres_study_schema();

struct StudyRow {
    std::string variant;
    std::string weight;
    bool salient_success = false;
    double iou_sphere1 = 0.0, iou_sphere2 = 0.0;  //!< salient terminals
    double seam_distance = 0.0;  //!< mean distance of cut edges to the seam circle, in mean edge lengths
    double cut_value = 0.0;
    std::size_t cut_edges = 0;
    std::size_t random_trials = 0, random_successes = 0;
    std::string mark;  //!< ✓ all trials succeed, × none, △ some
};

struct StudyResult {
    std::vector<StudyRow> rows;
};

//! Runs the study and writes table2.csv, table2.md, report.json and config.toml into out_dir.
StudyResult run_duo_spheres_study(const Config& config, const std::filesystem::path& out_dir);

}  // namespace skelseg
