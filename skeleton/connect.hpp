#pragma once
//! One skeleton per piece of the object: skeleton components that lie in one connected piece of
//! the interior are joined by medial paths through it.

#include "skeleton/skeleton_graph.hpp"
#include "voxel/grid.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace skelseg {

//! The interior partitioned by nearest skeleton point along medial paths: a multi-source
//! Dijkstra from the voxel of every skeleton point with edges (the first point of a voxel seeds
//! it) over the interior's 26-neighbour steps, each costing its length times the mean of
//! 1 / r² at its ends (r: inscribed radius, at least half a voxel), so paths keep to the middle.
struct MedialRegions {
    std::vector<double> cost;          //!< per voxel; infinity where no path reaches
    std::vector<int> source;           //!< per voxel: the skeleton point its path starts at, or −1
    std::vector<std::int64_t> parent;  //!< per voxel: the voxel before it on that path, or −1
};
MedialRegions medial_regions(const SkeletonGraph& graph, const GridGeometry& geom,
                             const std::vector<std::uint8_t>& interior, const std::vector<float>& distance);

//! The cost of the step between two neighbouring voxels, as medial_regions counts it.
double medial_step(const GridGeometry& geom, const std::vector<float>& distance, std::size_t a, std::size_t b);

//! Puts the medial path through the contact of neighbouring voxels v and w on the skeleton: the
//! voxel centres from source(v) to v, then from w to source(w), chained from point source(v) to
//! point source(w). Returns the number of points added.
std::size_t add_medial_path(SkeletonGraph& g, const GridGeometry& geom, const MedialRegions& m, std::size_t v,
                            std::size_t w);

struct Connection {
    std::size_t joins = 0;         //!< paths added, one per pair of skeleton components joined
    std::size_t points_added = 0;  //!< voxel centres those paths put on the skeleton
};

//! Joins the skeleton components (of points with edges) that lie in one 26-connected piece of
//! `interior` into one. Parts thinner than the force field resolves (a chair's back post, a pair
//! of glasses' frame) leave their skeleton in pieces; the interior still joins them. A
//! multi-source Dijkstra from every skeleton point over the interior voxels (26-neighbour steps,
//! each costing its length over the squared inscribed radius, so paths keep to the middle)
//! partitions the interior by skeleton component; the cheapest contact between two regions gives
//! the path between those components, and the contacts join the components cheapest first
//! (Kruskal), so no cycle is made. Deterministic: ties go to the lower voxel index.
//! `distance`: inscribed radius per voxel (voxels), as interior_distance gives it.
Connection connect_through_interior(SkeletonGraph& graph, const GridGeometry& geom,
                                    const std::vector<std::uint8_t>& interior, const std::vector<float>& distance);

}  // namespace skelseg
