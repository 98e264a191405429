#pragma once
//! Space sweeping along skeleton branches and the critical cutting points (docs/method.md §6).
//!
//! A branch is resampled at `sweep.spacing` voxels; at each sample a plane normal to the local
//! tangent cuts the interior, and AreaCS is the area of the connected piece of that section
//! containing the sample (in voxels², sampled on a lattice of half-voxel spacing). The profile
//! G(p) = (AreaCS(p+1) − AreaCS(p)) / AreaCS(p) marks cutting points at troughs that rise back
//! through zero and at peaks. Decision: "p+1" is the sample one local inscribed radius further
//! (`sweep.g_step_radius`), not the next sample: the paper leaves the spacing of skeleton points
//! open, and a per-sample G shrinks with the resolution (at 1-voxel samples the L-shape's corner
//! never passes −0.15 or 0.4), while a per-radius G measures the same change at any resolution.
//! Decision: AreaCS(p+1) is the section of the plane swept on from p, keeping p's normal, to
//! that sample; the sampled plane of a turning skeleton tilts out of the part it turns into
//! (at the L's corner it never meets the whole upright).

#include "core/config.hpp"
#include "core/options.hpp"
#include "skeleton/skeleton_graph.hpp"
#include "voxel/grid.hpp"
#include "voxel/section.hpp"
#include "voxel/volume.hpp"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace skelseg {

//! A peak's cut: at G's maximum with its zone reaching on to the growth (where the swept plane's
//! section grows most in one sample), at the growth, or at the maximum alone.
enum class PeakAt { Span, Growth, Peak };

//! The sweep's options (sweep.* keys, docs/method.md §6).
struct SweepOptions {
    double trough = -0.1;           //!< a negative pulse must reach below this (spec: −0.15; dev split: −0.1)
    double peak = 0.3;              //!< a positive pulse must exceed this (spec: 0.4; dev split: 0.3)
    double spacing = 1.0;           //!< resampling of the branch, voxels
    int tangent_window = 3;         //!< tangent from the samples this many steps either side
    double end_sphere_scale = 0.5;  //!< exclusion sphere at P_end: this × its distance to the surface
    bool exclusion = true;          //!< collapse candidates in the same space (the L-shape rule)
    //! Samples on a sheet are not swept: where the section is at least this many times as long as
    //! it is thick (AreaCS / (2r)²) and longer (AreaCS / 2r) than the branch (0: sweep all).
    double sheet_aspect = kSheetAspect;
    double g_step_radius = 1.0;       //!< G compares sections this many local radii apart (0: next sample)
    double cap_scale = 1.5;           //!< terminal cap: samples within this × the running max radius of P_start
    double end_tolerance = 0.1;       //!< two ends whose sections differ by less than this fraction are equally thick
    bool swept_plane = true;          //!< G from the plane swept on with p's normal (false: each sample's own plane)
    PeakAt peak_at = PeakAt::Span;    //!< where a peak's cut goes (sweep.peak_at)
    double same_space_strides = 1.0;  //!< same-space reach: larger radius × (1 + this × g_step_radius)
    //! A peak where the branch runs on through its branch node: within this angle (degrees) of a
    //! branch there as thick as it, at a node no thicker (0: keep every peak).
    double through_angle = 30.0;
    double through_ratio = 1.25;  //!< "as thick": radii within this factor
    //! G from the sections' cores: the cells at least this × the sample's inscribed radius deep
    //! (0: the whole section).
    double core_depth = 0.0;

    //! Throws ConfigError for a field outside its sweep.* key's range (sweep_branch calls it).
    void validate() const;
};

//! sweep.* keys: each key's field, default, range and help.
const OptionKeys<SweepOptions>& sweep_keys();
//! The schema of sweep_keys().
ConfigSchema sweep_schema();
//! The options of a resolved config holding sweep_schema() keys.
SweepOptions sweep_options(const Config& config);

//! Which rule made a cutting point: a trough's rising edge, a peak, or the ring constraint.
enum class CutKind {
    Trough,  //!< a negative pulse of G(p)
    Peak,    //!< a positive pulse of G(p)
    Ring,    //!< a cut on a skeleton cycle
    Sheet,   //!< a flat appendage cut where the medial radius falls (on no branch's profile)
};
//! The kind's name in outputs.
const char* to_string(CutKind kind);

//! A candidate cut on a swept branch.
struct CuttingPoint {
    std::size_t sample = 0;        //!< index into the profile's samples
    Eigen::Vector3d position;      //!< voxel coordinates
    Eigen::Vector3d normal;        //!< unit sweep direction there (from the part towards P_end)
    CutKind kind = CutKind::Peak;  //!< the rule that made it
    double strength = 0.0;         //!< |G| of the trough or peak
    bool kept = true;              //!< false: removed by the exclusion rule
    double span = 0.0;     //!< voxels along `normal` from the position to a peak's growth: the zone reaches that far on
    bool through = false;  //!< a peak where the tube runs on through the junction (not kept)
};

//! One swept branch: its samples, sections, G(p) and candidates.
struct BranchProfile {
    std::size_t branch = 0;                 //!< index into the analysis' branches
    std::vector<Eigen::Vector3d> samples;   //!< voxel coordinates, P_start first
    std::vector<Eigen::Vector3d> tangents;  //!< unit, sweep direction
    std::vector<int> graph_point;           //!< nearest skeleton graph point of each sample
    std::vector<double> area;               //!< AreaCS per sample
    std::vector<double> ahead;              //!< AreaCS a stride further, with p's normal (the swept plane)
    std::vector<double> g;                  //!< G(p) = (ahead − area) / area, last sample 0
    std::vector<int> stride;                //!< samples between p and the section G(p) compares it with
    std::vector<std::uint8_t> swept;        //!< 0: inside an exclusion sphere (no candidates)
    std::vector<CuttingPoint> candidates;   //!< in sweep order; `kept` after exclusion
    bool reversed = false;                  //!< swept from the branch's last point
    bool start_terminal = false;            //!< the sweep's first end is a terminal node
    bool end_terminal = false;              //!< the sweep's last end is a terminal node
};

//! Sweeps one branch: direction (terminal → branch node; otherwise from the end with the
//! smaller cross-section, and between equally thick ends the one whose first cutting point
//! comes sooner), profile, candidates and the exclusion rule.
BranchProfile sweep_branch(const InteriorVolume& volume, const SkeletonGraph& graph, const SkeletonAnalysis& analysis,
                           std::size_t branch, const SweepOptions& options);

//! Unit direction from a cutting point into the part it cuts off: towards the nearer terminal
//! end of the branch (a protrusion hangs from a terminal); between two branch nodes, towards the
//! side where the section is smaller a stride away.
Eigen::Vector3d part_direction(const BranchProfile& profile, const CuttingPoint& cut);

//! The ring constraint: a branch on a cycle of the skeleton with fewer than two kept cutting
//! points gets them, so the cycle is divided. A ring (`closed`) at the smallest cross-section and
//! the sample opposite it; a branch between branch nodes at the smallest swept sections of its
//! two halves (or of its longer side, a quarter of the branch away from its one cutting point).
void ring_constraint(BranchProfile& profile, bool closed);

}  // namespace skelseg
