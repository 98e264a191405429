#pragma once
//! Minimum s–t cuts over Kolmogorov's maxflow library (Boykov & Kolmogorov 2004), the library
//! the duo-spheres paper used. Used for the interactive binary segmentation and, later, for
//! boundaries inside restricting zones, so it takes any node subset and terminal sets.

#include "core/mesh.hpp"

#include <cstdint>
#include <utility>
#include <vector>

namespace skelseg {

//! An undirected capacitated graph with hard source and sink sets.
struct CutGraph {
    std::size_t nodes = 0;                   //!< nodes 0..nodes−1
    std::vector<std::pair<int, int>> edges;  //!< node pairs
    std::vector<double> capacity;            //!< one per edge, ≥ 0
    std::vector<int> sources;                //!< nodes tied to the source (hard constraints)
    std::vector<int> sinks;                  //!< nodes tied to the sink
};

//! A minimum s–t cut.
struct CutResult {
    std::vector<std::uint8_t> source_side;  //!< per node: 1 on the source side
    double value = 0.0;                     //!< the max flow = capacity of the cut edges
    std::vector<std::size_t> cut_edges;     //!< indices into CutGraph::edges
    double seconds = 0.0;                   //!< the max-flow's time
};

//! Solves the cut. Throws InputError when a node is both source and sink, or an index is out of
//! range. Nodes unreachable from either terminal fall on the source side.
CutResult min_cut(const CutGraph& graph);

//! The mesh's vertex graph restricted to `active` vertices (all when empty), capacities from
//! per-edge weights (OpenMesh edge index). Node i is active vertex i in vertex order;
//! `node_of` maps every vertex to its node (−1 when inactive) and `edge_of` every graph edge
//! to its mesh edge.
struct MeshCutGraph {
    CutGraph graph;              //!< the graph to cut
    std::vector<int> node_of;    //!< per mesh vertex, its node or −1
    std::vector<int> vertex_of;  //!< per node, its mesh vertex
    std::vector<int> edge_of;    //!< per graph edge, its mesh edge
};
//! The vertex graph of `mesh` (see MeshCutGraph) with `sources` and `sinks` as hard terminals.
MeshCutGraph vertex_cut_graph(const TriMesh& mesh, const std::vector<double>& w, const std::vector<int>& sources,
                              const std::vector<int>& sinks, const std::vector<std::uint8_t>& active = {});

//! The dual graph: a node per face, an edge per interior mesh edge with that edge's weight.
MeshCutGraph face_cut_graph(const TriMesh& mesh, const std::vector<double>& w, const std::vector<int>& sources,
                            const std::vector<int>& sinks);

//! Per-face side of a vertex cut: the side of the majority of the face's three vertices (a
//! triangle always has a strict majority). 1 = source side.
std::vector<int> face_sides_from_vertices(const TriMesh& mesh, const std::vector<std::uint8_t>& vertex_source_side);

}  // namespace skelseg
