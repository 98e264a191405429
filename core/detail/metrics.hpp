#pragma once
//! Internals of core/metrics.hpp, declared for its tests and benchmarks; not part of the installed API.

#include "core/metrics.hpp"

namespace skelseg::detail {

//! Geodesic distance (shortest paths along mesh edges) from the vertices `sources` to every
//! vertex. With `settle`, the search stops once those vertices have their distances; farther
//! ones may then be left too large.
std::vector<double> geodesic_distance(const TriMesh& mesh, const std::vector<int>& sources,
                                      const std::vector<int>& settle = {});

}  // namespace skelseg::detail
