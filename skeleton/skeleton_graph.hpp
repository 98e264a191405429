#pragma once
//! The skeleton as a graph of points, and its analysis (docs/method.md §5): node types, branches
//! between feature points, centricity, branch type and priority, rings.

#include <Eigen/Core>

#include <cstdint>
#include <utility>
#include <vector>

namespace skelseg {

//! The skeleton: points and the edges between them.
struct SkeletonGraph {
    std::vector<Eigen::Vector3d> points;     //!< voxel-index coordinates
    std::vector<std::pair<int, int>> edges;  //!< undirected
    std::vector<int> critical_point;         //!< per point: index into the critical points, or −1
};

//! A point's role by its degree: 0 isolated, 1 terminal, 2 common, 3 or more a branch node.
enum class NodeType { Isolated, Terminal, Common, Branch };

//! A branch's kind by its ends: its value is how many of them are terminals, Type(b) of the
//! branch priority (docs/method.md §5).
enum class BranchType : int {
    BetweenBranchNodes = 0,    //!< both ends branch nodes, or a ring
    TerminalToBranchNode = 1,  //!< a limb: one end a terminal
    BetweenTerminals = 2,      //!< the whole skeleton: both ends terminals
};

//! A maximal chain of points between two feature points (or a ring).
struct SkeletonBranch {
    std::vector<int> points;  //!< in order, both feature ends included (a ring repeats its start)
    BranchType type = BranchType::BetweenBranchNodes;  //!< its kind by its ends
    double priority = 0.0;                             //!< Type(b) + mean centricity of its points
    bool ring = false;                                 //!< a cycle with no feature point
    bool on_cycle = false;  //!< a ring, or a branch whose ends stay joined without it (not a bridge)
};

//! The graph's analysis (docs/method.md §5).
struct SkeletonAnalysis {
    std::vector<int> degree;               //!< per point
    std::vector<NodeType> node_type;       //!< per point
    std::vector<double> centricity;        //!< C(t) = avgH(t) / max avgH
    std::vector<SkeletonBranch> branches;  //!< every branch
    std::size_t components = 0;            //!< over points with at least one edge
    long rings = 0;                        //!< independent cycles: E − V + components
};

//! The points centricity counts exactly (mean_hops, analyze_skeleton): beyond, an even sample of
//! this many. On a graph with cycles each counted point is a breadth-first search, and a level
//! recomputes centricity after every accepted cut, so the segmentation, the skeleton's report and
//! `skelseg skeleton` all use this one limit.
inline constexpr std::size_t kCentricityPoints = 512;

//! avgH(t) per point: the mean hop count to every point of its component for graphs up to
//! `exact_limit` points with edges, and to an even sample of that many beyond (deterministic);
//! 0 for points without edges. Linear in the graph where it is a forest (the sums rerooted from
//! parent to child); otherwise a breadth-first search from every counted point, O(min(n, limit) · n),
//! the one costly part of the analysis.
std::vector<double> mean_hops(const SkeletonGraph& graph, std::size_t exact_limit = kCentricityPoints);

//! Analyses the graph. Centricity uses exact hop counts to every point for graphs up to
//! `exact_limit` points, and to an even sample of that many points beyond (deterministic).
SkeletonAnalysis analyze_skeleton(const SkeletonGraph& graph, std::size_t exact_limit = kCentricityPoints);

//! The same analysis with avgH given per point (e.g. kept from before some points were removed):
//! C(t) = avgH(t) / max avgH over the points with edges. Linear in the size of the graph.
SkeletonAnalysis analyze_skeleton(const SkeletonGraph& graph, const std::vector<double>& hops);

//! The graph without the given points (and their edges), renumbered; the sweep stage calls this
//! after each cut and re-analyses (centricity is recomputed on what remains).
SkeletonGraph remove_points(const SkeletonGraph& graph, const std::vector<std::uint8_t>& remove);

}  // namespace skelseg
