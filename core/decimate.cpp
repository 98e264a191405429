#include "core/decimate.hpp"

#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#include <stdexcept>

namespace skelseg {
namespace {

// Quadric collapses with no face normal flipped by more than 90°, down to target_faces, and the
// mesh garbage-collected. The decimater releases the status flags it requested when it goes: the
// mesh holds its own request until the deleted elements are collected.
void collapse_to(TriMesh& mesh, std::size_t target_faces) {
    mesh.request_vertex_status();
    mesh.request_edge_status();
    mesh.request_face_status();
    {
        OpenMesh::Decimater::DecimaterT<TriMesh> decimater(mesh);
        OpenMesh::Decimater::ModQuadricT<TriMesh>::Handle quadric;
        OpenMesh::Decimater::ModNormalFlippingT<TriMesh>::Handle flipping;
        decimater.add(quadric);
        decimater.add(flipping);
        decimater.initialize();
        decimater.decimate_to_faces(0, target_faces);
    }
    mesh.garbage_collection();
    mesh.release_face_status();
    mesh.release_edge_status();
    mesh.release_vertex_status();
}

}  // namespace

TriMesh decimate(const TriMesh& input, std::size_t target_faces) {
    TriMesh mesh = input;
    if (mesh.n_faces() <= target_faces) return mesh;
    collapse_to(mesh, target_faces);
    return mesh;
}

LabelledMesh decimate_labelled(const TriMesh& input, const Labels& labels, std::size_t target_faces) {
    if (labels.size() != input.n_faces()) throw std::invalid_argument("decimate_labelled: one label per face");
    LabelledMesh out{input, labels};
    if (input.n_faces() <= target_faces) return out;
    TriMesh& mesh = out.mesh;
    OpenMesh::FPropHandleT<int> label;
    mesh.add_property(label);
    for (const auto f : mesh.faces()) mesh.property(label, f) = labels[static_cast<std::size_t>(f.idx())];
    mesh.request_vertex_status();  // the locks, kept through collapse_to's own request
    for (const auto v : mesh.vertices()) {
        auto around = mesh.cvf_iter(v);
        if (!around.is_valid()) continue;
        const int first = mesh.property(label, *around);
        for (++around; around.is_valid(); ++around)
            if (mesh.property(label, *around) != first) {
                mesh.status(v).set_locked(true);
                break;
            }
    }
    collapse_to(mesh, target_faces);  // the label property moves with its faces
    mesh.release_vertex_status();
    out.labels.resize(mesh.n_faces());
    for (const auto f : mesh.faces()) out.labels[static_cast<std::size_t>(f.idx())] = mesh.property(label, f);
    mesh.remove_property(label);
    return out;
}

}  // namespace skelseg
