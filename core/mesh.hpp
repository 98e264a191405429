#pragma once
//! The mesh type of skelseg and the triangle soup it is built from.
//!
//! Face order is the input file's order everywhere: face i of a Mesh is triangle i of the soup
//! it was built from, and per-face outputs (`.seg` labels) follow that order.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <array>
#include <cstddef>
#include <vector>

namespace skelseg {

//! OpenMesh traits of TriMesh: points and normals in double precision.
struct MeshTraits : OpenMesh::DefaultTraits {
    using Point = OpenMesh::Vec3d;   //!< vertex positions
    using Normal = OpenMesh::Vec3d;  //!< normals
};
//! Half-edge triangle mesh, double precision.
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<MeshTraits>;

//! Triangles exactly as a file gave them, before any half-edge structure is imposed.
struct TriangleSoup {
    std::vector<Eigen::Vector3d> points;        //!< one entry per vertex, file order
    std::vector<std::array<int, 3>> triangles;  //!< one entry per triangle, file order
    //! For each triangle, the index of the file face it came from (polygons are fanned into
    //! consecutive triangles, so this is non-decreasing).
    std::vector<std::size_t> source_face;
    std::size_t faces_in_file = 0;          //!< faces (polygons) the file declares
    std::size_t polygons_triangulated = 0;  //!< file faces with more than 3 corners
};

//! What building the half-edge mesh had to change so that no face was lost.
struct MeshRepair {
    std::size_t faces_repaired = 0;  //!< faces that needed duplicated corner vertices
    std::size_t vertices_added = 0;  //!< duplicated vertices (copies of soup vertices)
};

//! A soup turned into a half-edge mesh that keeps every triangle.
struct Mesh {
    TriMesh tri;  //!< face i is soup triangle i
    //! For each mesh vertex, the soup vertex it stands for (identity on the first
    //! soup.points.size() vertices; repair copies come after).
    std::vector<int> source_vertex;
    MeshRepair repair;  //!< what building it changed

    //! Faces: the soup's triangles.
    std::size_t n_faces() const { return tri.n_faces(); }
    //! Vertices: the soup's and the repair's copies.
    std::size_t n_vertices() const { return tri.n_vertices(); }
};

//! Builds the half-edge mesh. OpenMesh cannot represent a face that would create a complex
//! edge or vertex; such a face gets copies of the smallest set of its corner vertices that
//! lets it in, so every soup triangle survives, in order. Precondition: the soup is valid
//! (indices in range), as every reader guarantees.
Mesh build_mesh(const TriangleSoup& soup);

//! The soup of a mesh (for meshes made in memory, e.g. procedural shapes).
TriangleSoup soup_of(const TriMesh& mesh);

//! Axis-aligned bounding box of the points.
struct BoundingBox {
    Eigen::Vector3d min = Eigen::Vector3d::Zero();  //!< the smallest coordinates
    Eigen::Vector3d max = Eigen::Vector3d::Zero();  //!< the largest coordinates
    //! The box's side lengths.
    Eigen::Vector3d extent() const { return max - min; }
    //! The length of its diagonal.
    double diagonal() const { return extent().norm(); }
};
//! The bounding box of points.
BoundingBox bounding_box(const std::vector<Eigen::Vector3d>& points);
//! The bounding box of a mesh's vertices.
BoundingBox bounding_box(const TriMesh& mesh);

//! Area of a triangle of the mesh.
double face_area(const TriMesh& mesh, OpenMesh::FaceHandle f);
//! The mesh's area: the sum of its faces'.
double mesh_area(const TriMesh& mesh);

//! Signed volume enclosed by the triangles (positive for a closed, outward-oriented mesh).
double signed_volume(const TriangleSoup& soup);

}  // namespace skelseg
