#pragma once
//! The six edge weights of the duo-spheres paper (docs/method.md §8): Melax (M), Kim–Levin (KL),
//! Lindström–Turk (LT), and their reciprocals RM, RKL, RLT.
//!
//! All are computed on the mesh scaled to a unit bounding-box diagonal (LT's volume term grows
//! with length⁶). Degenerate faces get a zero normal and boundary edges a one-sided stencil, so
//! no weight is NaN or infinite.

#include "core/config.hpp"
#include "core/mesh.hpp"
#include "core/options.hpp"

#include <string>
#include <utility>
#include <vector>

namespace skelseg {

//! The duo-spheres paper's six edge weights: Melax, Kim–Levin, Lindström–Turk and their reciprocals.
enum class EdgeWeight { M, RM, KL, RKL, LT, RLT };

//! "M", "RM", ... and back (throws InputError naming the six for an unknown name).
const char* to_string(EdgeWeight w);
//! The weight of a name (throws InputError naming the six for an unknown one).
EdgeWeight edge_weight_from_string(const std::string& name);
//! The six, in the paper's order.
const std::vector<EdgeWeight>& all_edge_weights();

//! The weights' options (weights.* keys).
struct WeightOptions {
    //! Melax's cost is directed; the edge weight takes min (the paper's edge), max or mean of
    //! the two directions.
    std::string melax_symmetry = "min";
    //! Reciprocals are 1/(w + ε·mean(w)): ε relative to the weight's mean over the mesh.
    double epsilon = 1e-12;
    //! Lindström–Turk: λ·f_V + (1 − λ)·L²·f_B.
    double lambda = 0.5;

    //! Throws ConfigError for a field outside its key's range (edge_weights calls it).
    void validate() const;
    //! Equal in every field.
    bool operator==(const WeightOptions&) const = default;
};

//! The six weights by name ("M", "RM", ...), for configs.
std::vector<std::pair<std::string, EdgeWeight>> edge_weight_names();

//! weights.* keys: each key's field, default, range and help.
const OptionKeys<WeightOptions>& weight_keys();
//! The schema of weight_keys().
ConfigSchema weight_schema();
//! The options of a resolved config holding weight_schema() keys.
WeightOptions weight_options(const Config& config);

//! One weight per mesh edge (OpenMesh edge index). Finite and ≥ 0.
std::vector<double> edge_weights(const TriMesh& mesh, EdgeWeight which, const WeightOptions& options = {});

//! Melax's directed collapse cost u→v (docs/method.md §8), on the mesh as given (not rescaled).
double melax_cost(const TriMesh& m, OpenMesh::HalfedgeHandle uv);

//! Kim–Levin's |κ1| + |κ2| per vertex from the discrete K and H with the A/3 area, on the mesh
//! as given (not rescaled).
std::vector<double> kim_levin_curvature(const TriMesh& mesh);

//! Lindström–Turk's collapse cost of an edge at its optimal placement (the least-squares
//! minimiser of the cost closest to the midpoint), on the mesh as given.
double lindstrom_turk_cost(const TriMesh& mesh, OpenMesh::EdgeHandle e, double lambda = 0.5);

}  // namespace skelseg
