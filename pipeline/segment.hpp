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
#include "graphcut/boundary.hpp"
#include "graphcut/salience.hpp"
#include "pipeline/grid_choice.hpp"
#include "pipeline/level_cache.hpp"
#include "skeleton/skeleton.hpp"
#include "sweep/sweep.hpp"
#include "voxel/voxelize.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace skelseg {

//! segment.merge: which two adjacent parts are merged first to come down to segment.parts.
enum class MergeRule { Hierarchy, Concavity, Smallest, Salience };

//! The hierarchy of levels: how deep, and the voxels of a part's own level.
struct HierarchyOptions {
    int max_level = 3;            //!< levels of segmentation (1: no refinement)
    bool same_voxel_size = true;  //!< a part re-voxelized at its parent's voxel size
};

//! The concave creases where the skeleton finds no cut (graphcut/crease.hpp).
struct CreaseSwitches {
    bool enable = true;      //!< on a one-part answer
    bool every_part = true;  //!< also within each part of a several-part answer
};

//! Surface the voxels do not hold (a limb thinner than a voxel) as parts of their own.
struct UnresolvedParts {
    bool enable = true;  //!< each piece of such surface of at least salience.min_area a part
};

//! Flat appendages (fins, wings, ears): thin surface hanging off a thicker body, cut where the
//! medial radius falls (pipeline/sheet_parts.hpp). Fractions of the largest medial radius of
//! the surface being cut.
struct SheetParts {
    bool enable = true;  //!< after the skeleton's cuts, cut thin surface off what is left
    double thin = 0.2;   //!< a face with at most this fraction lies on a sheet (the part's side)
    double thick = 0.5;  //!< a face with at least this fraction lies on the body (the rest's side)
};

//! The level-0 grid chosen from the object's thickness (pipeline/grid_choice.hpp).
struct GridFromThickness {
    double min_radius = 0.0;   //!< voxels the surface's median medial radius must span (0: voxel.resolution as it is)
    int max_resolution = 256;  //!< the finest level-0 grid the choice takes
    //! Where level 0's skeleton holds fewer rings than its ring target (a frame too thin for the
    //! grid to follow), segment again on a grid 1.5 times finer, up to max_resolution.
    bool ring_refine = true;
};

//! A part count asked for.
struct PartCount {
    std::int64_t parts = 0;                 //!< 0: as the salience tests decide
    MergeRule merge = MergeRule::Salience;  //!< which adjacent parts are merged first when there are too many
};

//! What write_segmentation writes beside the always-written outputs.
struct SegmentOutputs {
    bool grids = false;  //!< interior.vdb and field.vdb of level 0
    bool zones = false;  //!< zones.json
};

//! Every setting of a segmentation, each stage's options as a value: one key per field (see
//! segment_keys()). The hierarchy derives a part's options from its parent's as values.
struct SegmentOptions {
    VoxelizeOptions voxel;       //!< its padding is not read: each level pads for field.charge_layers and voxel.shell
    FieldOptions field;          //!< the potential field (charges.*, field.*)
    SkeletonOptions skeleton;    //!< skeleton.*
    SweepOptions sweep;          //!< sweep.*
    BoundaryOptions boundary;    //!< zone.*, contour.*, boundary.*
    WeightOptions weights;       //!< the edge weights of the boundary's graph cut
    CacheOptions cache;          //!< cache.*: the stage cache of the upstream stages
    SalienceOptions salience;    //!< salience.*: which cuts are kept
    HierarchyOptions hierarchy;  //!< hierarchy.*
    CreaseSwitches crease;       //!< crease.*
    UnresolvedParts unresolved;  //!< unresolved.*: surface thinner than the voxels
    SheetParts sheet;            //!< sheet.*: flat appendages off a thicker body
    GridFromThickness grid;      //!< voxel.min_radius, voxel.max_resolution: the level-0 grid from the object
    PartCount segment;           //!< segment.*: a part count asked for
    SegmentOutputs output;       //!< output.*: the optional outputs
};

//! Every key of a segmentation: voxel.*, charges.*, field.*, skeleton.*, sweep.*, zone.*,
//! contour.*, boundary.*, weights.*, cache.*, salience.*, hierarchy.*, crease.*, segment.*, output.*.
const OptionKeys<SegmentOptions>& segment_keys();
//! The schema of segment_keys(): every key with its default, range and help.
const ParamSchema& segment_schema();
//! The options of a resolved config holding segment_schema() keys.
SegmentOptions segment_options(const Config& config);

//! One cutting point and what became of it.
struct CutRecord {
    int level = 0;                 //!< depth in the hierarchy (several level runs share one)
    std::size_t run = 0;           //!< index into SegmentResult::levels: the level run whose profile it is on
    std::size_t profile = 0;       //!< index into that level run's profiles (none for kind Sheet)
    std::size_t sample = 0;        //!< the profile's sample it lies at (none for kind Sheet)
    CutKind kind = CutKind::Peak;  //!< which rule made it
    Eigen::Vector3d position;      //!< world
    Eigen::Vector3d to_part;       //!< unit
    bool accepted = false;         //!< its cut was kept
    std::string reason;            //!< why not, when rejected
    std::string paired_with;       //!< an accepted pair of lone ring cuts: the other one ("profile P sample S")
    int label = -1;                //!< the part's label, when accepted
    double part_area = 0.0;        //!< the part's area, world units²
    double cut_length = 0.0;       //!< the boundary's length, world units
    double strength = 0.0;         //!< mean normalized κ_min on the boundary (negative: concave)
    double protrusion = 0.0;       //!< part area / cut length²
    //! Indices below are of the input mesh's vertices and faces, at every level.
    std::vector<std::vector<int>> loops;           //!< the boundary's vertex loops
    std::vector<std::uint8_t> loop_open;           //!< per loop: 1 for an open path ending on the part's border
    std::vector<std::array<int, 2>> zone_outline;  //!< zone outline edges as vertex pairs
    double zone_half_width = 0.0;                  //!< d of the zones, world
    std::vector<int> zone_faces;                   //!< faces of the zones (sorted)
    //! The zones' concave feature contours (thinned vertex sets) and what became of each: 0
    //! dropped by the angle test, 1 kept, 2 the one the boundary followed.
    std::vector<std::vector<int>> contours;  //!< the contours' vertices
    std::vector<int> contour_state;          //!< per contour: 0 dropped, 1 kept, 2 followed
};

//! One level run: one part (or the mesh) segmented at one depth, with what it computed.
struct SegmentLevel {
    int level = 0;                           //!< depth in the hierarchy
    int parent_label = -1;                   //!< the part of the level above it refines (−1: the mesh)
    GridGeometry geom;                       //!< the part's voxel grid
    SkeletonResult skeleton;                 //!< the part's skeleton
    std::vector<BranchProfile> profiles;     //!< every swept branch, in processing order
    std::vector<Eigen::Vector3d> cut_world;  //!< accepted cutting points, world
    std::size_t volume_pieces = 1;           //!< pieces of the mesh apart in the volume (each a part of its own)
    bool upstream_cached = false;  //!< voxelize, field and skeleton from the stage cache (cache.dir) or an earlier run
                                   //!< of the same segmentation
    std::shared_ptr<const InteriorMask> mask;  //!< kept with output.grids (level 0 only)
    std::shared_ptr<const ForceField> field;   //!< kept with output.grids (level 0 only)
    double seconds_voxelize = 0;               //!< seconds voxelizing
    double seconds_field = 0;                  //!< seconds computing the field
    double seconds_skeleton = 0;               //!< seconds extracting the skeleton
    double seconds_sweep = 0;                  //!< seconds sweeping branches
    double seconds_boundary = 0;               //!< seconds finding boundaries
    double seconds_graph = 0;                  //!< seconds re-analyzing the skeleton between branches
    double seconds_sheet = 0;                  //!< seconds of the sheet cuts (medial radii and their min cuts)
};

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
