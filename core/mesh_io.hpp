#pragma once
//! Reading and writing meshes.
//!
//! The readers are strict: OpenMesh's own readers silently turn a malformed coordinate into
//! garbage and skip faces they cannot parse, which would corrupt research results without a
//! word. Ours count every face the file declares, keep file order, and reject with one clear
//! message: a missing file, an unknown format, an empty mesh, a non-finite coordinate, a face
//! index out of range, a truncated file. Polygons are fanned into triangles.

#include "core/mesh.hpp"

#include <filesystem>
#include <string>

namespace skelseg {

//! The formats we read and write, chosen by file extension (case-insensitive).
enum class MeshFormat { Off, Obj, Ply, Stl };

//! The format of a path by its extension; throws MeshError for an unknown one.
MeshFormat mesh_format_of(const std::filesystem::path& path);

//! Reads the triangles of a mesh file. Throws FileError / MeshError on bad input.
TriangleSoup read_soup(const std::filesystem::path& path);

//! A mesh as loaded: the soup as read and the half-edge mesh built from it.
struct LoadedMesh {
    TriangleSoup soup;  //!< the file's triangles, in order
    Mesh mesh;          //!< the half-edge mesh that keeps every one
};

//! Reads and builds a mesh (every file face kept, see build_mesh).
LoadedMesh load_mesh(const std::filesystem::path& path);

//! Writes a mesh in the format of the path's extension, atomically.
void write_mesh(const std::filesystem::path& path, const TriMesh& mesh);

//! Writes a PLY with one colour per face (`colours`: one RGB per face, mesh face order),
//! atomically.
void write_coloured_ply(const std::filesystem::path& path, const TriMesh& mesh,
                        const std::vector<std::array<unsigned char, 3>>& colours);

}  // namespace skelseg
