#pragma once
//! The core skeleton by force following (docs/method.md §4), the level-1 skeleton from
//! divergence minima, and the skeleton graph.

#include "core/config.hpp"
#include "core/options.hpp"
#include "skeleton/critical_points.hpp"
#include "skeleton/rings.hpp"
#include "skeleton/skeleton_graph.hpp"
#include "voxel/field.hpp"
#include "voxel/section.hpp"
#include "voxel/volume.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace skelseg {

//! The skeleton stage's options (skeleton.* keys, docs/method.md §3–§5).
struct SkeletonOptions {
    double step = 0.2;                 //!< σ, voxels
    int max_steps = 6000;              //!< per trace
    double divergence_percent = 10;    //!< level-1 seeds: this % of the divergence minima (0: core only)
    int min_segment_points = 5;        //!< level-1 segments shorter than this are dropped
    double level1_min_distance = 4.0;  //!< level-1 seeds this close (voxels) to the skeleton are skipped
    bool extend_terminals = true;      //!< extend terminal attractors against the flow to the limb's end
    double prune_length = 8.0;         //!< terminal branches shorter than this (voxels) are pruned
    double sheet_spur_scale =
        0.5;  //!< terminal branches across a sheet shorter than this × its width there are pruned (0: never)
    double sheet_aspect = kSheetAspect;  //!< a section this many times as long as thick is a sheet's
    std::size_t level1_max_traces = 64;  //!< level-1 traces kept at most (seed order)
    double level1_spur_scale =
        1.5;  //!< level-1 terminal branches ending within this × the node's inscribed radius are pruned
    double bridge_distance = 6.0;  //!< join components this close (voxels) through the object; 0: never
    double smooth_sigma = 0.2;     //!< rubber-band sleeve radius, voxels (σ, as the step; 0: no smoothing)
    //! How critical points are found and merged (skeleton.merge_distance: merge_distance,
    //! skeleton.cell_subdivision: min_depth).
    CriticalPointOptions critical;
    bool break_rings = true;  //!< break cycles until each component's rings equal its voxel genus
    bool connect = true;      //!< join skeleton pieces that one piece of the interior holds (connect_through_interior)
    //! The object's genus where the surface says it (one connected piece, closed or bounded;
    //! −1: unknown). The ring target of the interior is its voxel genus capped by this (the
    //! largest interior pieces served first): parts closer than a voxel join in the voxels into
    //! tunnels the object does not have, and a re-voxelized open part is full of such.
    long genus_cap = -1;
    RingOptions rings;  //!< the ring rules: tunnels kept, false rings broken, missing tunnels threaded

    //! Throws ConfigError for a field outside its key's range (compute_skeleton calls it).
    void validate() const;
};

//! How a trace ended.
enum class TraceEnd { CriticalPoint, Segment, Reversal, LeftObject, StepLimit, Dropped };

//! The skeleton of one field: its points and graph, their analysis, and what each step did.
struct SkeletonResult {
    std::vector<CriticalPoint> critical_points;    //!< found ones, then reversal points added by traces
    SkeletonGraph graph;                           //!< the skeleton's points and edges, smoothed
    SkeletonAnalysis analysis;                     //!< node types, branches, centricity, priorities
    std::size_t core_traces = 0;                   //!< traces from the saddles
    std::size_t level1_seeds = 0;                  //!< divergence minima taken as level-1 seeds
    std::size_t level1_traces = 0;                 //!< level-1 traces kept
    std::size_t bridges = 0;                       //!< edges added to join components
    std::size_t connections = 0;                   //!< medial paths through the interior joining the pieces left
    std::size_t connection_points = 0;             //!< points those paths added
    std::size_t extensions = 0;                    //!< terminals extended to their limb's end
    std::size_t pruned = 0;                        //!< spurs pruned
    std::size_t sheet_spurs = 0;                   //!< terminal branches pruned as lying across a sheet
    std::array<std::size_t, 6> trace_ends{};       //!< count per TraceEnd
    std::size_t duplicate_edges = 0;               //!< self-loops and repeated edges removed
    std::vector<VoxelComponent> voxel_components;  //!< the object's topology (the field's interior)
    std::vector<long> component_rings;             //!< per voxel component: the final skeleton's rings
    std::vector<long> ring_target;                 //!< per voxel component: the rings aimed at (genus, capped)
    RingBreaking ring_breaking;                    //!< what the ring rules did
    double smoothing_max_move = 0.0;               //!< the smoothing's largest point move, voxels
    double smoothing_length_before = 0.0;          //!< the skeleton's length before smoothing, voxels
    double smoothing_length_after = 0.0;           //!< and after, voxels
    double seconds_topology = 0.0;                 //!< seconds of the voxel topology
    double seconds_critical = 0.0;                 //!< seconds finding critical points
    double seconds_core = 0.0;                     //!< seconds of the core traces
    double seconds_level1 = 0.0;                   //!< seconds of the level-1 traces
    double seconds_graph = 0.0;                    //!< seconds building and analyzing the graph
    double seconds_smooth = 0.0;                   //!< seconds smoothing
};

//! Computes the skeleton of a field. Traces run in parallel and are merged in seed order, so
//! the result is the same at any thread count. `volume`: the field's mask with its distances and
//! topology (interior_volume), made once and shared with the sweep.
SkeletonResult compute_skeleton(const ForceField& field, const InteriorVolume& volume,
                                const SkeletonOptions& options = {});
//! The same, with the volume made from the field's own mask.
SkeletonResult compute_skeleton(const ForceField& field, const SkeletonOptions& options = {});

//! skeleton.* keys: each key's field, default, range and help.
const OptionKeys<SkeletonOptions>& skeleton_keys();
//! The schema of skeleton_keys().
ConfigSchema skeleton_schema();
//! The keys of `skelseg skeleton`: volume_schema() and skeleton_schema().
const ConfigSchema& skeleton_command_schema();
//! The options of a resolved config holding skeleton_schema() keys.
SkeletonOptions skeleton_options(const Config& config);

//! The object's voxel topology beside the skeleton's rings: per voxel component its voxels, χ,
//! cavities, genus and skeleton rings; their sums; whether every component's rings equal its
//! genus; what the ring breaking and the edge clean-up removed.
nlohmann::json topology_json(const SkeletonResult& s);

//! Writes skeleton.obj (l lines), skeleton.cg, critical_points.csv, branches.csv and report.json
//! (with `extra` merged in) into dir, in world coordinates.
void write_skeleton(const std::filesystem::path& dir, const SkeletonResult& s, const GridGeometry& geom,
                    const nlohmann::json& extra);

}  // namespace skelseg
