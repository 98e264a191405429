#pragma once
//! The Princeton Segmentation Benchmark metrics (Chen, Golovinskiy, Funkhouser 2009),
//! following the conventions of the benchmark's own evaluator (docs/method.md §11 and
//! ../shared/data/psb-dev/REFERENCE_SCORES.tsv). Lower is better everywhere.

#include "core/labels.hpp"
#include "core/mesh.hpp"

#include <nlohmann/json_fwd.hpp>

#include <string>
#include <vector>

namespace skelseg {

//! The benchmark's metrics of one segmentation against one reference (lower is better).
struct SegmentationScores {
    double cut_discrepancy = 0.0;  //!< NaN when either segmentation has no cut
    double hamming = 0.0;          //!< (Rm + Rf) / 2, faces weighted by area
    double hamming_rm = 0.0;       //!< missing rate: reference regions against their best match
    double hamming_rf = 0.0;       //!< false-alarm rate: segmentation regions against their best match
    double rand_index = 0.0;       //!< 1 − RI, face pairs
    double gce = 0.0;              //!< consistency errors, faces counted
    double lce = 0.0;              //!< consistency errors, faces counted
    double gce_area = 0.0;         //!< region sizes by area
    double lce_area = 0.0;         //!< region sizes by area
};

//! Scores `segmentation` against `reference` (one label per face each; labels are arbitrary).
SegmentationScores score_segmentation(const TriMesh& mesh, const Labels& segmentation, const Labels& reference);

//! The benchmark's protocol: the mean over references (cut discrepancy over those where it is
//! defined).
SegmentationScores mean_scores(const std::vector<SegmentationScores>& all);

//! The scores as `skelseg eval --json` writes them.
nlohmann::json to_json(const SegmentationScores& s);

//! A segmentation scored against each of its references, and the benchmark's mean over them.
struct ReferenceScores {
    std::vector<SegmentationScores> each;  //!< per reference, in order
    SegmentationScores mean;               //!< their mean
};

//! Scores `segmentation` against every reference, computing its own side (areas, cut, distances) once.
ReferenceScores score_against(const TriMesh& mesh, const Labels& segmentation, const std::vector<Labels>& references);

//! {"count", "references": [scores with "reference": its name], "mean"}: what report.json and
//! `skelseg eval --json` hold; `names` names the references (none: unnamed).
nlohmann::json to_json(const ReferenceScores& s, const std::vector<std::string>& names = {});

}  // namespace skelseg
