#pragma once
//! A coarser level of detail of a mesh, by OpenMesh's quadric-error decimater (for the
//! resolution-independence experiments, figures that need a second level of detail, and the
//! viewer's page of a large mesh).

#include "core/labels.hpp"
#include "core/mesh.hpp"

namespace skelseg {

//! Collapses edges by increasing quadric error until at most `target_faces` faces remain (or
//! no legal collapse is left). The input is not changed; the result is garbage-collected.
TriMesh decimate(const TriMesh& input, std::size_t target_faces);

//! A decimated mesh and the label of each face left.
struct LabelledMesh {
    TriMesh mesh;   //!< garbage-collected
    Labels labels;  //!< one per face of `mesh`
};

//! decimate() with the parts kept: every vertex where faces of two labels meet is locked, so no
//! collapse moves or removes it, each part's boundary stays as it was, and every face left keeps
//! its label. Fewer faces than the target may be left where the locked vertices allow no more
//! collapses. Throws std::invalid_argument unless there is one label per face.
LabelledMesh decimate_labelled(const TriMesh& input, const Labels& labels, std::size_t target_faces);

}  // namespace skelseg
