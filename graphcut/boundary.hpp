#pragma once
//! Cut boundaries inside restricting zones (docs/method.md §7): the zone, concave feature
//! contours, and the min cut that closes the boundary.
//!
//! A zone is the slab |(x − c)·n| ≤ d around a cutting point c, limited to the surface piece
//! around the local cross-section (faces reached from the face nearest c without leaving the
//! slab, that project onto the connected piece of the section or near it — or, without a
//! section, within `zone.radius_scale` inscribed radii of c) and to the part (label) being cut.
//! Faces just beyond the part-side plane are tied to the source, those beyond the other plane to
//! the sink; the min cut of the face graph between them is a closed loop through the zone.
//!
//! The three `boundary.method`s differ only in the edge capacities of that cut:
//! - `graphcut`: the `boundary.capacity` of each edge;
//! - `contour`: edge length, cheaper on concave edges (1/(1 + max(0, −κ̂))), and the longest
//!   surviving feature contour's edges scaled by `boundary.contour_bias`. On the annulus a zone
//!   is, this min cut is the shortest closed path around the part that follows the contour: the
//!   contour "completed to a closed loop by a shortest path";
//! - `contour+graphcut`: the `boundary.capacity` with the contour's edges scaled by
//!   `boundary.contour_bias`.
//! With a contour method, a zone with no surviving contour gives no cut.
//!
//! `boundary.capacity` is `curvature` (length / (ε + κ̂²), κ̂ the normalized κ_min of the fitted
//! curvature: the RM weight's continuous form, measured at a scale set by the voxels, so a finer
//! tessellation of the same surface gives the same cut) or `weight` (one of the duo-spheres
//! paper's six, `boundary.weight`, the short-cut paper's RM by default; each from the one-ring).

#include "core/config.hpp"
#include "core/labels.hpp"
#include "core/mesh.hpp"
#include "graphcut/weights.hpp"

#include <Eigen/Core>

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace skelseg {

//! boundary.method: the capacities of the zone's min cut (docs/method.md §7).
enum class BoundaryMethod { Contour, GraphCut, ContourGraphCut };
//! The method's config name.
const char* to_string(BoundaryMethod m);

//! boundary.capacity: what an edge costs in the min cut of the graphcut methods.
enum class BoundaryCapacity { Curvature, Weight };

//! The boundary stage's options (zone.*, contour.*, boundary.* keys).
struct BoundaryOptions {
    BoundaryMethod method = BoundaryMethod::ContourGraphCut;  //!< boundary.method
    double zone_scale = 3.0;          //!< d = zone_scale · max(σ · voxel size, mean edge length)
    double zone_sigma = 1.0;          //!< σ of that formula, voxels (docs/method.md §7: not skeleton.step)
    double zone_radius_scale = 2.0;   //!< zone faces lie within this many inscribed radii of c (plus d)
    double contour_threshold = -1.0;  //!< concave feature vertices: normalized κ_min below this
    double contour_angle = 45.0;      //!< degrees: a contour's plane normal must be this close to n
    double contour_bias = 0.1;        //!< capacity factor of the contour's edges
    bool contour_required = false;    //!< with a contour method, a zone without a surviving contour gives no cut
    //! The graphcut methods' edge capacity: length / (ε + κ̂²) from the fitted curvature, or
    //! `weight`.
    BoundaryCapacity capacity = BoundaryCapacity::Curvature;
    //! ε of the curvature capacity, in units of κ̂² (κ̂ = 1 is the mesh's mean curvature): an edge
    //! where the surface is flat or bends only along the cut costs 1/ε = 100 times one at mean
    //! curvature, per unit length.
    double curvature_epsilon = 0.01;
    EdgeWeight weight = EdgeWeight::RM;  //!< the edge capacity with `capacity = weight`
    //! Zones limited to the surface around the cross-section's connected piece (ZoneRequest::
    //! around_section, which the caller builds with this margin); false: balls of zone_radius_scale radii.
    bool zone_footprint = true;
    double footprint_margin = 2.0;  //!< voxels beyond d that a face may project off that piece
    //! Voxels: the curvature fit of each vertex holds every vertex this close (and at least its
    //! 2-ring), so the feature contours and creases do not depend on how finely the surface is
    //! tessellated. 0: the 2-ring alone.
    double curvature_radius = 2.0;
    //! Where the zone's cut leaves part and rest joined (the zone's band does not go all round
    //! the part), cut again over the whole part's surface with the edges off the zone
    //! `close_penalty` times dearer: the cut keeps to the zone and closes its loop across the gap.
    //! Not for a branch on a cycle, where one cut alone must not separate (docs/method.md §7).
    bool close_loops = true;
    //! The boundary between part and rest may end where the surface ends: on the mesh's border
    //! (a part of the hierarchy is open where it was cut).
    bool open_ends = true;
    double close_penalty = 10.0;  //!< capacity factor of the edges off the zone in that cut

    //! Throws ConfigError for a field outside its key's range (find_boundary calls it).
    void validate() const;
};

//! d, the zones' half width (world): zone_scale · max(zone_sigma voxels, the mesh's mean edge).
double zone_half_width(const BoundaryOptions& options, double voxel_size, double mean_edge);

//! zone.* , contour.* and boundary.* keys: each key's field, default, range and help.
const OptionKeys<BoundaryOptions>& boundary_keys();
//! The schema of boundary_keys().
ConfigSchema boundary_schema();
//! The options of a resolved config holding boundary_schema() keys.
BoundaryOptions boundary_options(const Config& config);
//! The edge weight the options' min cut reads, or none (the curvature capacity, the contour method).
std::optional<EdgeWeight> boundary_edge_weight(const BoundaryOptions& options);

//! Everything about a mesh the boundary stage needs, computed once per mesh.
struct BoundaryMesh {
    const TriMesh* mesh = nullptr;                  //!< the mesh it was prepared from
    std::vector<Eigen::Vector3d> centroid;          //!< per face
    std::vector<double> face_area;                  //!< per face
    std::vector<std::array<int, 3>> face_vertices;  //!< per face, its corners
    std::vector<std::array<int, 3>> face_edges;     //!< edge opposite nothing: the three edges of the face
    std::vector<std::array<int, 3>> face_across;    //!< neighbour face across each edge, −1 on the border
    std::vector<std::array<int, 2>> edge_vertices;  //!< per edge, its two vertices
    std::vector<double> edge_length;                //!< per edge
    std::vector<double> kappa;                      //!< normalized κ_min per vertex
    std::vector<double> weight;                     //!< the chosen weight per edge (empty: none chosen)
    double mean_edge = 0.0;                         //!< mean edge length
    double total_area = 0.0;                        //!< the mesh's area
};
//! `orientation`: as principal_curvatures takes it (0: from this mesh; a part passes its mesh's).
//! `curvature_radius`: as principal_curvatures takes it (world; 0: the 2-ring alone).
//! `weight`: the edge weight to compute (boundary_edge_weight), or none.
BoundaryMesh prepare_boundary_mesh(const TriMesh& mesh, std::optional<EdgeWeight> weight, double orientation = 0.0,
                                   const WeightOptions& weights = {}, double curvature_radius = 0.0);

//! One restricting zone.
struct ZoneRequest {
    Eigen::Vector3d center;       //!< world
    Eigen::Vector3d to_part;      //!< unit, world: the normal pointing into the part being cut off
    double half_width = 0.0;      //!< d, world
    double radius = 0.0;          //!< inscribed radius at the centre, world
    bool require_contour = true;  //!< with a contour method: no surviving contour, no cut
    //! The surface piece around the local cross-section: whether a face centroid (world) belongs
    //! to it. Empty: within `zone.radius_scale` inscribed radii (plus d) of the centre.
    std::function<bool(const Eigen::Vector3d&)> around_section;
};

//! What one zone held: its faces and feature contours.
struct ZoneResult {
    std::vector<int> faces;                  //!< zone faces
    std::vector<std::vector<int>> contours;  //!< thinned concave contours (vertex indices), all found
    std::vector<std::uint8_t> contour_kept;  //!< per contour: passed the angle test
    int used_contour = -1;                   //!< the longest kept one, or −1
};

//! A cut boundary: the part it cuts off, its loops and measures, or why there is none.
struct Boundary {
    bool ok = false;                      //!< a boundary was found and it separates the part
    std::string reason;                   //!< why not, when !ok
    bool leaks = false;                   //!< !ok because part and rest stay joined (one cut of a ring)
    int region = -1;                      //!< the label of the part that was cut
    std::vector<int> part_faces;          //!< faces of the part cut off (sorted)
    std::vector<int> cut_edges;           //!< mesh edges of the boundary
    std::vector<std::vector<int>> loops;  //!< the boundary as vertex loops (an open path's ends on the border)
    std::vector<std::uint8_t> open;       //!< per loop: 1 for an open path (boundary.open_ends)
    std::vector<ZoneResult> zones;        //!< per zone requested
    double cut_length = 0.0;              //!< world
    double cut_value = 0.0;               //!< the min cut's capacity
    double strength = 0.0;                //!< mean normalized κ_min of the boundary's vertices
    double part_area = 0.0;               //!< the part's area, world
};

//! Cuts the part of `labels` that holds the zones into two pieces: the part beyond the zones'
//! part-side planes and the rest. Several zones are cut together (the two cuts of a ring).
//! Never throws for geometry: a zone that cannot give a closed, separating boundary returns
//! !ok with the reason. Where zones limited to their section's surface (around_section) give
//! none, balls are tried: such a zone leaks where the part's own surface flares out within the
//! slab (a dumbbell's end beyond its neck).
Boundary find_boundary(const BoundaryMesh& bm, const Labels& labels, const std::vector<ZoneRequest>& zones,
                       const BoundaryOptions& options);

//! Cuts region `region` of `labels` between hard terminals, without zones: the min cut of the
//! face graph over `faces` (faces of the region; those off it are ignored), each tied by `tie`
//! (+1: the part, −1: the rest, 0: free; one per entry of `faces`), with the capacities of
//! `options`. The part is the source side's connected piece holding the most part-tied faces;
//! the boundary must be one closed loop (or an open path with boundary.open_ends). Never throws
//! for geometry.
Boundary find_boundary_between(const BoundaryMesh& bm, const Labels& labels, int region, const std::vector<int>& faces,
                               const std::vector<int>& tie, const BoundaryOptions& options);

//! The outline of each zone of a boundary: the edges of its faces that border a face outside it
//! (or the mesh's border), as vertex pairs.
std::vector<std::array<int, 2>> zone_outline(const BoundaryMesh& bm, const std::vector<ZoneResult>& zones);

}  // namespace skelseg
