#pragma once
//! Interactive binary segmentation (the duo-spheres paper): a min cut between user terminals
//! with one of the six edge weights.

#include "core/config.hpp"
#include "core/labels.hpp"
#include "core/mesh.hpp"
#include "graphcut/weights.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace skelseg {

//! Which graph the binary cut cuts: the mesh's vertices and edges, or its faces and their adjacency.
enum class CutGraphKind { Vertices, Faces };

//! The binary cut's options (cut.* and weights.* keys).
struct BinaryCutOptions {
    EdgeWeight weight = EdgeWeight::RM;           //!< the capacity of an edge
    CutGraphKind graph = CutGraphKind::Vertices;  //!< the graph cut
    WeightOptions weights;                        //!< the weights' own options

    //! Throws ConfigError where the weights' options are out of range (binary_cut calls it).
    void validate() const { weights.validate(); }
};

//! A binary segmentation: the two sides, the cut and its value.
struct BinaryCut {
    Labels labels;                       //!< per face: 0 source side, 1 sink side
    std::vector<int> cut_edges;          //!< mesh edges across the cut
    std::vector<double> edge_weight;     //!< per mesh edge, the weight used
    double value = 0.0;                  //!< cut value (sum of the cut edges' weights)
    std::array<std::size_t, 2> faces{};  //!< faces per side
    std::array<double, 2> area{};        //!< surface area per side
    double seconds_weights = 0.0;        //!< seconds computing the weights
    double seconds_cut = 0.0;            //!< seconds of the max-flow
};

//! Cuts between the source and sink vertex sets. With CutGraphKind::Faces each terminal vertex
//! contributes its incident faces. A vertex graph labels a face with the side of the majority
//! of its three vertices (a triangle has no ties).
BinaryCut binary_cut(const TriMesh& mesh, const std::vector<int>& sources, const std::vector<int>& sinks,
                     const BinaryCutOptions& options);

//! The same with the weights given: `weights` as edge_weights(mesh, options.weight,
//! options.weights) gives them, one per mesh edge (computed once by a caller that cuts many times,
//! as `skelseg serve` does). Throws InputError where there is not one per edge.
BinaryCut binary_cut(const TriMesh& mesh, const std::vector<int>& sources, const std::vector<int>& sinks,
                     const BinaryCutOptions& options, std::vector<double> weights);

//! "12" is vertex 12; "0.5,1,-2" is the vertex nearest that point. Throws InputError otherwise.
int parse_vertex(const TriMesh& mesh, const std::string& spec);

//! cut.* and weights.* keys: each key's field, default, range and help.
const OptionKeys<BinaryCutOptions>& cut_keys();
//! The schema of cut_keys().
ConfigSchema cut_schema();
//! The options of a resolved config holding cut_schema() keys.
BinaryCutOptions cut_options(const Config& config);

//! Writes labels.seg, segmented.ply, cut_edges.csv, cut_edges.obj and report.json into dir.
void write_binary_cut(const std::filesystem::path& dir, const TriMesh& mesh, const BinaryCut& cut,
                      const nlohmann::json& extra_report);

}  // namespace skelseg
