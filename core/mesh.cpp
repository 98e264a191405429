#include "core/mesh.hpp"

#include "core/errors.hpp"

#include <OpenMesh/Core/System/omstream.hh>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <limits>
#include <mutex>

namespace skelseg {
namespace {

// Corner subsets to duplicate, smallest first: single corners, pairs, all three.
constexpr std::array<std::uint8_t, 7> kMasks = {1, 2, 4, 3, 5, 6, 7};

void silence_openmesh() {
    // OpenMesh reports every refused face on its error stream; we handle those faces ourselves.
    static std::once_flag once;
    std::call_once(once, [] { omerr().disable(); });
}

// A mask is usable when the corners it keeps shared are distinct vertices.
bool keeps_distinct(const std::array<int, 3>& t, std::uint8_t mask) {
    for (int i = 0; i < 3; ++i)
        for (int j = i + 1; j < 3; ++j)
            if (!(mask >> i & 1) && !(mask >> j & 1) && t[i] == t[j]) return false;
    return true;
}

struct Builder {
    Mesh mesh;

    explicit Builder(const TriangleSoup& soup) {
        mesh.tri.reserve(soup.points.size(), soup.triangles.size() * 3 / 2, soup.triangles.size());
        mesh.source_vertex.reserve(soup.points.size());
        for (std::size_t i = 0; i < soup.points.size(); ++i) {
            const auto& p = soup.points[i];
            mesh.tri.add_vertex(TriMesh::Point(p.x(), p.y(), p.z()));
            mesh.source_vertex.push_back(static_cast<int>(i));
        }
    }

    OpenMesh::VertexHandle copy_of(int v) {
        const auto h = mesh.tri.add_vertex(mesh.tri.point(OpenMesh::VertexHandle(v)));
        mesh.source_vertex.push_back(v);
        return h;
    }

    bool add(const std::array<int, 3>& t, std::uint8_t mask) {
        std::array<OpenMesh::VertexHandle, 3> vh;
        for (int i = 0; i < 3; ++i)
            vh[i] = (mask >> i & 1) ? copy_of(t[i]) : OpenMesh::VertexHandle(t[i]);
        return mesh.tri.add_face(vh[0], vh[1], vh[2]).is_valid();
    }
};

}  // namespace

Mesh build_mesh(const TriangleSoup& soup) {
    silence_openmesh();
    const int n_points = static_cast<int>(soup.points.size());
    for (const auto& t : soup.triangles)
        for (int v : t) SKELSEG_ASSERT(v >= 0 && v < n_points, "soup index out of range");

    // Pass 1: add faces; for a refused face, find the smallest corner subset whose copies let it
    // in. Failed tries leave isolated copies behind, which change no later add_face decision.
    std::vector<std::uint8_t> plan(soup.triangles.size(), 0);
    bool any_repair = false;
    Builder probe(soup);
    for (std::size_t f = 0; f < soup.triangles.size(); ++f) {
        const auto& t = soup.triangles[f];
        if (keeps_distinct(t, 0) && probe.add(t, 0)) continue;
        for (std::uint8_t mask : kMasks) {
            if (!keeps_distinct(t, mask)) continue;
            if (probe.add(t, mask)) {
                plan[f] = mask;
                any_repair = true;
                break;
            }
        }
        SKELSEG_ASSERT(plan[f] != 0, "a face with three fresh vertices was refused");
    }
    if (!any_repair) return std::move(probe.mesh);

    // Pass 2: replay the plan without the failed tries, so no isolated copies remain.
    Builder final_build(soup);
    for (std::size_t f = 0; f < soup.triangles.size(); ++f) {
        bool ok = final_build.add(soup.triangles[f], plan[f]);
        if (!ok) ok = final_build.add(soup.triangles[f], 7);
        SKELSEG_ASSERT(ok, "repair replay refused a face");
        if (plan[f] != 0) {
            ++final_build.mesh.repair.faces_repaired;
            final_build.mesh.repair.vertices_added += static_cast<std::size_t>(std::popcount(plan[f]));
        }
    }
    SKELSEG_ASSERT(final_build.mesh.tri.n_faces() == soup.triangles.size(), "face lost in repair");
    return std::move(final_build.mesh);
}

TriangleSoup soup_of(const TriMesh& mesh) {
    TriangleSoup soup;
    soup.points.reserve(mesh.n_vertices());
    for (auto v : mesh.vertices()) {
        const auto& p = mesh.point(v);
        soup.points.emplace_back(p[0], p[1], p[2]);
    }
    soup.triangles.reserve(mesh.n_faces());
    for (auto f : mesh.faces()) {
        std::array<int, 3> t{};
        int i = 0;
        for (auto v : mesh.fv_range(f)) t[static_cast<std::size_t>(i++)] = v.idx();
        soup.triangles.push_back(t);
        soup.source_face.push_back(soup.source_face.size());
    }
    soup.faces_in_file = soup.triangles.size();
    return soup;
}

BoundingBox bounding_box(const std::vector<Eigen::Vector3d>& points) {
    BoundingBox box;
    if (points.empty()) return box;
    box.min = box.max = points.front();
    for (const auto& p : points) {
        box.min = box.min.cwiseMin(p);
        box.max = box.max.cwiseMax(p);
    }
    return box;
}

double signed_volume(const TriangleSoup& soup) {
    double v = 0.0;
    for (const auto& t : soup.triangles)
        v += soup.points[static_cast<std::size_t>(t[0])].dot(
            soup.points[static_cast<std::size_t>(t[1])].cross(soup.points[static_cast<std::size_t>(t[2])]));
    return v / 6.0;
}

}  // namespace skelseg
