#pragma once
//! A coarser level of detail of a mesh, by OpenMesh's quadric-error decimater (for the
//! resolution-independence experiments and figures that need a second level of detail).

#include "core/mesh.hpp"

namespace skelseg {

//! Collapses edges by increasing quadric error until at most `target_faces` faces remain (or
//! no legal collapse is left). The input is not changed; the result is garbage-collected.
TriMesh decimate(const TriMesh& input, std::size_t target_faces);

}  // namespace skelseg
