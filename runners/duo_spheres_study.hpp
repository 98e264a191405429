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

//! One weight on one variant of the duo-spheres object: a row of Table 2.
struct StudyRow {
    std::string variant;               //!< the object's variant
    std::string weight;                //!< the edge weight's name
    bool salient_success = false;      //!< the cut between the salient terminals recovers both spheres
    double iou_sphere1 = 0.0;          //!< salient terminals: each side's IoU with its sphere
    double iou_sphere2 = 0.0;          //!< the same for the second sphere
    double seam_distance = 0.0;        //!< mean distance of cut edges to the seam circle, in mean edge lengths
    double cut_value = 0.0;            //!< the salient cut's capacity
    std::size_t cut_edges = 0;         //!< edges it cuts
    std::size_t random_trials = 0;     //!< random terminal pairs tried
    std::size_t random_successes = 0;  //!< of which recovered both spheres
    std::string mark;                  //!< ✓ all trials succeed, × none, △ some
};

//! The study's table.
struct StudyResult {
    std::vector<StudyRow> rows;  //!< variants in order, weights within each
};

//! Runs the study and writes table2.csv, table2.md, report.json and config.toml into out_dir.
StudyResult run_duo_spheres_study(const Config& config, const std::filesystem::path& out_dir);

}  // namespace skelseg
