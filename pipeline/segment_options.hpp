#pragma once
//! Every setting of a segmentation (docs/config.md): each stage's options as a value, and the
//! keys that read them from a config.

#include "core/config.hpp"
#include "core/options.hpp"
#include "graphcut/boundary.hpp"
#include "graphcut/salience.hpp"
#include "pipeline/level_cache.hpp"
#include "skeleton/skeleton.hpp"
#include "sweep/sweep.hpp"
#include "voxel/field.hpp"
#include "voxel/voxelize.hpp"

#include <cstdint>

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
    PartCount part_count;        //!< segment.*: a part count asked for
    SegmentOutputs output;       //!< output.*: the optional outputs
};

//! Every key of a segmentation: voxel.*, charges.*, field.*, skeleton.*, sweep.*, zone.*,
//! contour.*, boundary.*, weights.*, cache.*, salience.*, hierarchy.*, crease.*, segment.*, output.*.
const OptionKeys<SegmentOptions>& segment_keys();
//! The schema of segment_keys(): every key with its default, range and help.
const ConfigSchema& segment_schema();
//! The options of a resolved config holding segment_schema() keys.
SegmentOptions segment_options(const Config& config);

}  // namespace skelseg
