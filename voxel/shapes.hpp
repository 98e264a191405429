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
#include <variant>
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

//! What every shape has beside its own sizes: the grid it is meshed at and a seeded random
//! change of its primitives. `Resolution` is the shape's own default.
template <int Resolution>
struct ShapeGrid {
    int resolution = Resolution;  //!< voxels along the longest side of the grid it is meshed at
    int seed = 0;                 //!< seed of the random perturbation
    double perturb = 0.0;         //!< random relative change of every primitive's sizes and position (0: none)
};

//! Two overlapping spheres (the duo-spheres paper's test object).
struct DuoSpheresShape : ShapeGrid<64> {
    double radius = 1.0;    //!< of the first sphere
    double radius2 = 1.0;   //!< of the second sphere
    double overlap = 0.25;  //!< depth of the overlap as a fraction of the smaller diameter
    double blend = 0.0;     //!< radius of a smooth fillet at the join (0: the sharp crease)
};
//! Two spheres joined by a bar.
struct DumbbellShape : ShapeGrid<64> {
    double radius = 1.0;       //!< of the end spheres
    double bar_radius = 0.35;  //!< of the bar
    double length = 4.0;       //!< between the sphere centres
};
//! The short-cut-rule paper's L: an upright bar on a foot.
struct LShape : ShapeGrid<64> {
    double height = 3.0;     //!< of the upright bar
    double length = 2.5;     //!< of the foot
    double thickness = 1.0;  //!< of both bars
    double rounding = 0.1;   //!< radius of the rounded box edges
};
//! A crossbar on an upright stem.
struct TShape : ShapeGrid<64> {
    double width = 3.0;      //!< length of the crossbar
    double height = 3.0;     //!< total height
    double thickness = 1.0;  //!< of crossbar and stem
    double rounding = 0.1;   //!< radius of the rounded box edges
};
//! A ring torus (genus 1).
struct TorusShape : ShapeGrid<64> {
    double major = 1.0;   //!< radius of the ring
    double minor = 0.35;  //!< radius of the tube
};
//! Two ring tori fused side by side (genus 2).
struct DoubleTorusShape : ShapeGrid<64> {
    double major = 1.0;       //!< radius of each ring
    double minor = 0.35;      //!< radius of each tube
    double separation = 1.8;  //!< between the ring centres
};
//! A thin-walled open cylinder with a bottom and a handle (genus 1).
struct CupShape : ShapeGrid<96> {
    double radius = 1.0;             //!< outer radius of the body
    double height = 2.0;             //!< of the body
    double wall = 0.12;              //!< thickness of the wall and the bottom
    double handle_radius = 0.5;      //!< of the handle's arc (its centre line)
    double handle_thickness = 0.12;  //!< radius of the handle's tube
    double handle_offset = 0.25;     //!< how far outside the wall the arc's centre lies
};
//! The lower half of a thin spherical shell (one part).
struct BowlShape : ShapeGrid<96> {
    double radius = 1.0;  //!< outer radius
    double wall = 0.08;   //!< thickness of the shell
};
//! A spherical body with arms in a plane.
struct StarShape : ShapeGrid<64> {
    int arms = 5;              //!< how many
    double body_radius = 1.0;  //!< of the body
    double arm_length = 2.0;   //!< how far each arm reaches beyond the body
    double arm_radius = 0.3;   //!< of each arm
};
//! A four-legged animal: body, four legs, neck with head, tail.
struct QuadrupedShape : ShapeGrid<64> {
    double body_length = 2.4;   //!< of the body axis
    double body_radius = 0.6;   //!< of the body
    double leg_length = 1.6;    //!< how far the legs reach below the body
    double leg_radius = 0.22;   //!< of the legs
    double neck_length = 1.0;   //!< of the neck
    double head_radius = 0.45;  //!< of the head
    double tail_length = 1.2;   //!< of the tail
    double tail_radius = 0.2;   //!< of the tail
};
//! A body with one limb of constant radius bent at the elbow (the bend does not narrow).
struct BentLimbShape : ShapeGrid<64> {
    double body_radius = 1.0;   //!< of the body
    double limb_radius = 0.3;   //!< of the limb, the same along its length
    double upper_length = 1.8;  //!< of the upper limb outside the body, to the bend
    double lower_length = 1.8;  //!< of the lower limb beyond the bend
    double turn = 90.0;         //!< how far the limb turns at the bend, degrees
    double blend = 0.1;         //!< radius of a smooth fillet at every join (0: sharp creases)
};
//! A thin flat fin standing on an elongated body (a dorsal fin).
struct FinShape : ShapeGrid<64> {
    double body_length = 3.0;    //!< of the body axis
    double body_radius = 0.6;    //!< of the body
    double fin_height = 1.0;     //!< how far the fin stands above the body
    double fin_length = 1.4;     //!< of the fin along the body
    double fin_thickness = 0.1;  //!< of the fin
};
//! A thin frame: two rings joined by a bridge (glasses without temples).
struct GlassesShape : ShapeGrid<192> {
    double ring = 1.0;     //!< radius of each ring (its centre line)
    double frame = 0.06;   //!< radius of the rings' tube
    double gap = 0.5;      //!< between the two rings' tubes (the bridge's span)
    double bridge = 0.05;  //!< radius of the bridge
};
//! An elongated body with two thin wings across its middle (the body does not narrow there).
struct PlaneShape : ShapeGrid<96> {
    double body_length = 4.0;      //!< of the body axis
    double body_radius = 0.35;     //!< of the body
    double span = 1.8;             //!< how far each wing reaches beyond the body
    double chord = 0.9;            //!< width of the wings along the body
    double wing_thickness = 0.24;  //!< of the wings
};

//! A built-in shape with its parameters, in shape_names() order.
using ShapeParams =
    std::variant<DuoSpheresShape, DumbbellShape, LShape, TShape, TorusShape, DoubleTorusShape, CupShape, BowlShape,
                 StarShape, QuadrupedShape, BentLimbShape, FinShape, GlassesShape, PlaneShape>;

//! The names of the built-in shapes, in ShapeParams' order.
const std::vector<std::string>& shape_names();

//! The shape's name (`duo-spheres`, `dumbbell`, ...).
const std::string& shape_name(const ShapeParams& shape);

//! One line saying what a shape is.
const std::string& shape_description(const std::string& name);

//! The config keys of a shape, from its struct (common ones first: resolution, seed, perturb).
//! Throws InputError for an unknown shape name, listing the known ones.
const ConfigSchema& shape_schema(const std::string& name);

//! A shape's parameters at their defaults. Throws InputError for an unknown shape name.
ShapeParams shape_defaults(const std::string& name);

//! A shape's parameters from a resolved config of shape_schema(name).
ShapeParams shape_params(const std::string& name, const Config& params);

//! The parameters as a config of their shape's schema, as `skelseg shape` writes it.
Config shape_config(const ShapeParams& shape);

//! Builds a shape. Throws ConfigError for a parameter outside its key's range and InputError
//! when the parameters are each valid but together make no such shape (e.g. a double torus
//! whose tori do not touch).
ShapeResult make_shape(const ShapeParams& shape);

//! make_shape(shape_params(name, params)).
ShapeResult make_shape(const std::string& name, const Config& params);

//! make_shape with default parameters.
ShapeResult make_shape(const std::string& name);

//! The duo-spheres shape's distance between its centres: spheres of radii r1 and r2 overlapping
//! by `overlap` of the smaller one's diameter.
double duo_spheres_distance(double r1, double r2, double overlap);

}  // namespace skelseg
