#pragma once
//! `skelseg segment`: the short-cut-rule segmentation end to end (docs/method.md §9).
//!
//! voxelize → field → skeleton → (branch of maximal priority → sweep → cutting points →
//! zone, contours, min cut → salience → label; remove the part's skeleton, recompute
//! centricity) until no branch is left; then, up to `hierarchy.max_level`, each part is
//! segmented again on its own.

#include "core/config.hpp"
#include "core/labels.hpp"
#include "core/mesh.hpp"
#include "pipeline/grid_choice.hpp"
#include "pipeline/segment_options.hpp"
#include "pipeline/segment_records.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace skelseg {

//! A part of the hierarchy that could not be refined (it stays one part).
struct PartFailure {
    int level = 0;          //!< the level its refinement would have been
    int parent_label = -1;  //!< the part's label at the level above
    std::string error;      //!< the error's one-line message
};

//! A segmentation: labels per face, the parts' places in the hierarchy, every cut and level run.
struct SegmentResult {
    Labels labels;          //!< one per face, 0..parts-1
    std::size_t parts = 0;  //!< the number of parts
    //! Per part, its place in the hierarchy: its ancestor's label at each depth, coarsest first
    //! (level 0's part, then the part of it that level 1 cut, ...; the crease regions of a part
    //! one deeper). Two parts were separated at the first depth where their paths differ.
    std::vector<std::vector<int>> paths;
    std::vector<CutRecord> cuts;             //!< every cutting point of every level run
    std::vector<SegmentLevel> levels;        //!< level 0 first, then refinements
    std::vector<PartFailure> part_failures;  //!< refinements that failed, in the order tried
    std::size_t crease_regions = 0;          //!< crease.enable on a one-part answer: regions between the creases
    std::size_t crease_parts = 0;            //!< and the parts they gave (0: the answer stayed one part)
    std::size_t parts_requested = 0;         //!< segment.parts (0: automatic)
    int salience_relaxed = 0;                //!< relaxation steps taken to reach segment.parts (0–3)
    std::size_t parts_merged = 0;            //!< merges made to come down to segment.parts
    double seconds_prepare = 0.0;            //!< curvature and weights
    GridChoice grid;                         //!< the level-0 grid chosen (voxel.min_radius)
    double seconds_total = 0.0;              //!< wall time
    //! The wall time in consecutive phases of the calling thread, in order, adding up to
    //! seconds_total: "grid" (the checks, the orientation, the grid choice), "level 0", "parts"
    //! (the refinement of level 0's parts, in parallel), "crease", "hierarchy" (its own work
    //! between them: joining parts, relabelling), "finer grid" (the runs again on a finer grid,
    //! whole), "part count" (segment.parts' reruns and merges); a phase that did not run is
    //! absent. report.json adds "start" (a command's) and "read" before them, "score" and
    //! "write" after.
    std::vector<std::pair<std::string, double>> wall;
    double seconds_start = 0.0;  //!< from the process's start to reading (process_age), set by a command
    double seconds_read = 0.0;   //!< reading the mesh (and references), set by the caller that read them
    double seconds_score = 0.0;  //!< scoring against references, set by the caller that scored
    long peak_rss_kb = 0;        //!< the process's peak resident memory
};

//! Segments a mesh. Throws InputError when the mesh cannot be voxelized or has no faces, and
//! ConfigError for options out of range; a mesh whose skeleton has no cutting point comes back as
//! one part.
SegmentResult segment_mesh(const TriMesh& mesh, const SegmentOptions& options);
//! The same with a resolved config (segment_schema keys).
SegmentResult segment_mesh(const TriMesh& mesh, const Config& config);

//! Writes labels.seg, segmented.ply, skeleton/ (level 0), cutting_points.csv, profiles.csv,
//! boundaries.obj, zones.obj and report.json (with `extra` merged in) into dir; with
//! output.grids, also interior.vdb and field.vdb of level 0; with output.zones, zones.json (each
//! cut's zone faces, half width and feature contours, by cutting_points.csv row). report.json is
//! written last; the report is returned.
nlohmann::json write_segmentation(const std::filesystem::path& dir, const TriMesh& mesh, const SegmentResult& result,
                                  const Config& config, const nlohmann::json& extra);

//! The report.json object (without `extra`).
nlohmann::json segmentation_report(const TriMesh& mesh, const SegmentResult& result, const Config& config);

}  // namespace skelseg
