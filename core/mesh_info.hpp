#pragma once
//! What `skelseg info` reports about a mesh: counts, size, and topology as the file gave it.

#include "core/mesh.hpp"

#include <nlohmann/json_fwd.hpp>

#include <optional>
#include <string>
#include <vector>

namespace skelseg {

//! One connected component (faces joined through shared vertices).
struct ComponentInfo {
    std::size_t faces = 0;           //!< its faces
    std::size_t vertices = 0;        //!< its vertices
    std::size_t edges = 0;           //!< its edges
    std::size_t boundary_edges = 0;  //!< its edges with one face
    bool closed = false;             //!< every edge has exactly two faces
    bool manifold = false;           //!< no non-manifold edge or vertex
    bool oriented = false;           //!< every interior edge is used once in each direction
    long euler = 0;                  //!< V − E + F
    //! (2 − χ)/2, defined for closed, manifold, oriented components only.
    std::optional<long> genus;
};

//! What `skelseg info` reports of a mesh: counts, size, defects and topology.
struct MeshInfo {
    std::size_t vertices = 0;               //!< as in the file
    std::size_t unreferenced_vertices = 0;  //!< vertices no face uses
    std::size_t faces = 0;                  //!< triangles (after fanning polygons)
    std::size_t faces_in_file = 0;          //!< faces the file declares
    std::size_t polygons_triangulated = 0;  //!< file faces with more than 3 corners
    std::size_t faces_kept = 0;             //!< faces of the half-edge mesh (always == faces)
    BoundingBox bbox;                       //!< of the referenced vertices
    std::size_t edges = 0;                  //!< distinct edges
    double mean_edge_length = 0.0;          //!< over those edges
    std::size_t boundary_edges = 0;         //!< edges with one face
    std::size_t non_manifold_edges = 0;     //!< edges with more than two faces
    std::size_t non_manifold_vertices = 0;  //!< vertices whose faces form more than one fan
    std::size_t misoriented_edges = 0;      //!< two-face edges used twice in one direction
    std::size_t degenerate_faces = 0;       //!< zero area or a repeated corner
    std::vector<ComponentInfo> components;  //!< largest first
    bool closed = false;                    //!< no boundary edge
    MeshRepair repair;                      //!< what loading changed to keep every face
};

//! Analyses the soup as read; `repair` is what build_mesh reported for it.
MeshInfo analyze_mesh(const TriangleSoup& soup, const MeshRepair& repair = {});

//! The genus of a mesh of one connected piece, closed or bounded: (2 − χ − boundary loops) / 2
//! over the half-edge mesh (which build_mesh keeps manifold); nullopt for several pieces or none.
std::optional<long> surface_genus(const TriMesh& mesh);

//! Per connected component of the half-edge mesh (faces joined through shared vertices, in
//! analyze_mesh's order: most faces first, ties in order of their first face), its genus where it
//! is closed, else nullopt: what analyze_mesh(soup_of(mesh)) reports per component, without the
//! soup.
std::vector<std::optional<long>> component_genus(const TriMesh& mesh);

//! `skelseg info --json`.
nlohmann::json to_json(const MeshInfo& info);
//! `skelseg info`'s text.
std::string to_text(const MeshInfo& info);

}  // namespace skelseg
