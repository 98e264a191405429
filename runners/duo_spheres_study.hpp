#pragma once
//! The duo-spheres study: Table 2 of the duo-spheres paper, measured. Every edge weight cuts
//! two overlapping spheres between terminals on either sphere (the salient poles and seeded
//! random pairs), on several variants of the object.

#include "core/config.hpp"
#include "core/options.hpp"
#include "graphcut/binary_cut.hpp"
#include "graphcut/weights.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace skelseg {

//! What the study runs: which variants of the object, how many random terminal pairs, when a
//! cut counts as a success, on which graph, with which weights' options.
struct StudyOptions {
    std::string variants = "all";                 //!< study.variants: comma-separated, or "all"
    int random_pairs = 20;                        //!< study.random_pairs: per variant and weight
    int seed = 1;                                 //!< study.seed: of the random pairs
    double success_iou = 0.9;                     //!< study.success_iou: each side's IoU with its sphere
    CutGraphKind graph = CutGraphKind::Vertices;  //!< study.graph
    WeightOptions weights;                        //!< weights.*
};

//! study.* keys and weights.*.
const OptionKeys<StudyOptions>& duo_spheres_study_keys();
//! The schema of duo_spheres_study_keys().
const ConfigSchema& duo_spheres_study_schema();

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
//! Throws ConfigError for an option outside its key's range or an unknown variant.
StudyResult run_duo_spheres_study(const StudyOptions& options, const std::filesystem::path& out_dir);

}  // namespace skelseg
