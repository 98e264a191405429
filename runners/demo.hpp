#pragma once
//! `skelseg demo`: the main job on the built-in shapes, running every stage that exists.

#include "core/config.hpp"
#include "core/options.hpp"
#include "pipeline/segment_options.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace skelseg {

//! What `skelseg demo` runs: which shapes, meshed how finely, segmented how.
struct DemoOptions {
    std::string shapes = "all";  //!< demo.shapes: comma-separated built-in shapes, or "all"
    int resolution = 64;         //!< demo.resolution: the grid the shapes are meshed at
    SegmentOptions segment;      //!< every segmentation key
};

//! demo.* and every segmentation key.
const OptionKeys<DemoOptions>& demo_keys();
//! The schema of demo_keys().
const ConfigSchema& demo_schema();

//! What the demo found for one built-in shape, against what the shape has.
struct DemoShapeResult {
    std::string shape;                    //!< the shape's name
    bool ok = false;                      //!< every stage ran
    std::string error;                    //!< why the shape failed, when !ok
    std::size_t vertices = 0;             //!< of the meshed shape
    std::size_t faces = 0;                //!< of the meshed shape
    std::size_t parts_expected = 0;       //!< the shape's parts
    std::size_t parts_labelled = 0;       //!< parts that label at least one face
    int genus_expected = 0;               //!< the shape's genus
    long genus = -1;                      //!< measured; -1 when undefined
    bool closed = false;                  //!< the mesh has no boundary edge
    std::size_t components = 0;           //!< connected components of the mesh
    std::size_t interior_voxels = 0;      //!< of the voxelized shape
    std::size_t charge_voxels = 0;        //!< the field's charges
    double field_seconds = 0.0;           //!< seconds computing the field
    std::size_t skeleton_terminals = 0;   //!< terminal nodes of the skeleton
    long skeleton_rings = 0;              //!< independent cycles of the skeleton
    std::size_t parts_segmented = 0;      //!< parts `segment` found
    double one_minus_rand = 0.0;          //!< 1 − Rand Index of that segmentation against the shape's parts
    std::size_t skeleton_components = 0;  //!< connected pieces of the skeleton
    double seconds = 0.0;                 //!< the shape's whole time
};

//! Every shape's result and where they were written.
struct DemoResult {
    std::vector<DemoShapeResult> shapes;  //!< in demo.shapes order
    std::filesystem::path out_dir;        //!< the output folder
    //! Every shape ran.
    bool all_ok() const;
};

//! Builds each shape named by demo.shapes, and for each writes into `out_dir/<shape>/`:
//! `mesh.ply` (faces coloured by part), `labels.seg`, `info.json`, `shape.toml` (resolved
//! shape parameters) and `field.vdb` (the repulsive force field and its divergence at
//! voxel.resolution), `skeleton/` (the skeleton's outputs, see write_skeleton) and `segment/`
//! (the segmentation's outputs, see write_segmentation). A shape that fails is recorded with its error and the others
//! go on. Writes `out_dir/summary.json` and `out_dir/config.toml`.
//! Throws ConfigError for an option outside its key's range and InputError for an unknown shape.
DemoResult run_demo(const std::filesystem::path& out_dir, const DemoOptions& options);

}  // namespace skelseg
