#pragma once
//! Part salience (docs/method.md §7): whether the part a boundary cuts off is kept.

#include "core/options.hpp"
#include "graphcut/boundary.hpp"

#include <string>

namespace skelseg {

//! The salience tests' thresholds (salience.* keys, docs/method.md §7).
struct SalienceOptions {
    double min_area = 0.01;       //!< the part and the rest: at least this fraction of the mesh's area
    double min_protrusion = 0.1;  //!< the part's area / cut length² at least this
    double max_strength = -0.4;   //!< the boundary's mean normalized κ_min at most this (concave enough)
};

//! salience.* keys: each key's field, default, range and help.
const OptionKeys<SalienceOptions>& salience_keys();

//! A boundary's protrusion: the part's area / cut length² (0 without a cut).
double protrusion(const Boundary& boundary);

//! Why the part a found boundary cuts off is not salient, or empty when it is: too small (or the
//! rest too small), not protruding, or a weak (not concave enough) boundary. The two cuts of a
//! ring (`ring_cut`) take the area tests only: a handle is thin and its ends need not be concave.
std::string salience_failure(const Boundary& boundary, double total_area, bool ring_cut,
                             const SalienceOptions& options);

}  // namespace skelseg
