#pragma once
//! Skeleton rings against the object's tunnels: the voxel genus of each component bounds the
//! rings its skeleton may have; cycles that are not tunnels are broken.

#include "skeleton/skeleton_graph.hpp"
#include "voxel/grid.hpp"
#include "voxel/topology.hpp"

#include <cstddef>
#include <vector>

namespace skelseg {

struct RingOptions {
    double tunnel_fraction = 0.05;  //!< a cycle whose spanning fan lies this much outside the object encircles a tunnel
    bool keep_others = false;       //!< fill each component's genus with cycles that fail the fan test too
    double close_reach = 3.0;       //!< a terminal may close a missing tunnel to a point this many inscribed radii away
    double step = 0.2;              //!< spacing (voxels) of the points put on a closing edge

    //! Throws ConfigError for a field out of its range (the three ring functions call it):
    //! tunnel_fraction in [0, 1], close_reach in [0, 1000], step in [0.01, 10].
    void validate() const;
};

struct RingBreaking {
    long rings_before = 0, rings_after = 0;
    std::size_t edges_removed = 0;
    std::size_t tunnels_kept = 0;      //!< kept cycles that passed the fan test
    std::size_t others_kept = 0;       //!< kept to reach the genus although the fan test failed
    std::size_t tunnels_closed = 0;    //!< missing tunnels closed by joining a terminal to the skeleton
    std::size_t tunnels_threaded = 0;  //!< missing tunnels closed by a medial path through the interior
};

//! Removes self-loops and duplicate edges (either orientation); returns how many went.
std::size_t simplify_edges(SkeletonGraph& graph);

//! Rings per component of the object: the independent cycles of the skeleton components whose
//! points lie (mostly) in that component. One entry per topology component.
std::vector<long> rings_per_component(const SkeletonGraph& graph, const VoxelTopology& topology,
                                      const GridGeometry& geom);

//! Breaks skeleton cycles until the rings in every object component equal its voxel genus (or
//! fewer where the skeleton has fewer). The candidates are the shortest cycle through each edge
//! outside a BFS spanning forest; a candidate encircles a tunnel when its spanning fan (triangles
//! from its centroid) lies at least `tunnel_fraction` outside the object (by area). Kept, per
//! component up to its genus: tunnels, shortest first (then, with `keep_others`, the others,
//! most enclosing first), each only if it adds exactly one independent cycle. The rest of the graph becomes a maximum
//! spanning forest by inscribed radius, so the edges removed are the thinnest of each false ring.
RingBreaking break_false_rings(SkeletonGraph& graph, const VoxelTopology& topology, const GridGeometry& geom,
                               const std::vector<float>& distance, const RingOptions& options = {});

//! Where a component's skeleton has fewer rings than its voxel genus (a tunnel's skeleton stops
//! short of the part it should join, as a cup's handle does at the wall), joins terminals to
//! the nearest skeleton point within `close_reach` inscribed radii that lies far along the
//! skeleton, sees the terminal through the object, and makes a cycle that passes the fan test;
//! nearest joins first, until the rings reach the genus. Returns the number of joins.
std::size_t close_missing_tunnels(SkeletonGraph& graph, const VoxelTopology& topology, const GridGeometry& geom,
                                  const std::vector<float>& distance, const RingOptions& options = {});

//! Where a component still has fewer rings than its voxel genus (a tunnel through parts too thin
//! for the field to trace: a chair's back, a vase's handle), threads medial paths through the
//! interior: the contacts between the medial regions of two skeleton points (medial_regions),
//! cheapest first, whose points are far apart along the skeleton (farther than twice the
//! contact path plus both inscribed radii) and whose cycle passes the fan test, until the rings
//! reach the genus. Returns the number of paths added.
std::size_t thread_missing_tunnels(SkeletonGraph& graph, const VoxelTopology& topology, const GridGeometry& geom,
                                   const std::vector<std::uint8_t>& interior, const std::vector<float>& distance,
                                   const RingOptions& options = {});

}  // namespace skelseg
