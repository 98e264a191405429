#include "core/decimate.hpp"

#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

namespace skelseg {

TriMesh decimate(const TriMesh& input, std::size_t target_faces) {
    TriMesh mesh = input;
    if (mesh.n_faces() <= target_faces) return mesh;
    OpenMesh::Decimater::DecimaterT<TriMesh> decimater(mesh);
    OpenMesh::Decimater::ModQuadricT<TriMesh>::Handle quadric;
    OpenMesh::Decimater::ModNormalFlippingT<TriMesh>::Handle flipping;
    decimater.add(quadric);
    decimater.add(flipping);  // no collapse may flip a face normal by more than 90°
    decimater.initialize();
    decimater.decimate_to_faces(0, target_faces);
    mesh.garbage_collection();
    return mesh;
}

}  // namespace skelseg
