#pragma once
//! Procedural shapes with ground-truth parts, built by CSG of level sets in OpenVDB.
//!
//! Each shape is a union of analytic primitives (spheres, capsules, rounded boxes, tori), each
//! belonging to one part. Every primitive is sampled as a narrow-band level set, the level sets
//! are united with OpenVDB's CSG, and the union is meshed with `volumeToMesh`. A face's label
//! is the part of the primitive that owns it: the one whose surface passes through its centroid
//! (smallest signed distance; ties go to the primitive listed first).

#include "core/config.hpp"
#include "core/labels.hpp"
#include "core/mesh.hpp"

#include <string>
#include <vector>

namespace skelseg {

//! A built-in shape: its mesh and ground-truth parts.
struct ShapeResult {
    TriMesh mesh;                         //!< closed, outward-oriented triangle mesh
    Labels labels;                        //!< one part per face, mesh face order
    std::vector<std::string> part_names;  //!< part i is label i
    int expected_genus = 0;               //!< genus the construction implies
    double voxel_size = 0.0;              //!< grid spacing the shape was meshed at
};

//! The names of the built-in shapes, in a fixed order.
const std::vector<std::string>& shape_names();

//! One line saying what a shape is.
const std::string& shape_description(const std::string& name);

//! The parameters of a shape (common ones first: resolution, seed, perturb). Throws InputError
//! for an unknown shape name, listing the known ones.
const ParamSchema& shape_schema(const std::string& name);

//! Builds a shape from resolved parameters (see shape_schema). Throws InputError when the
//! parameters are individually valid but together make no such shape (e.g. a double torus
//! whose tori do not touch).
ShapeResult make_shape(const std::string& name, const Config& params);

//! make_shape with default parameters.
ShapeResult make_shape(const std::string& name);

//! The duo-spheres shape's distance between its centres: spheres of radii r1 and r2 overlapping
//! by `overlap` of the smaller one's diameter.
double duo_spheres_distance(double r1, double r2, double overlap);

}  // namespace skelseg
