#pragma once
//! Internals of skeleton/skeleton_graph.hpp, declared for its tests and benchmarks; not part of the installed API.

#include "skeleton/skeleton_graph.hpp"

namespace skelseg::detail {

//! mean_hops by the breadth-first searches on any graph, for tests.
std::vector<double> mean_hops_by_search(const SkeletonGraph& graph, std::size_t exact_limit = kCentricityPoints);

}  // namespace skelseg::detail
