#include "core/mesh.hpp"

#include "core/errors.hpp"

#include <OpenMesh/Core/System/omstream.hh>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <mutex>
#include <unordered_map>

namespace skelseg {
namespace {

// Corner subsets to duplicate, smallest first: single corners, pairs, all three.
constexpr std::array<std::uint8_t, 7> kMasks = {1, 2, 4, 3, 5, 6, 7};

void silence_openmesh() {
    // OpenMesh reports every refused face on its error stream; we handle those faces ourselves.
    static std::once_flag once;
    std::call_once(once, [] { omerr().disable(); });
}

// One way to add a face: which corners get a copy, and which of those reuse the copy made
// for that vertex by an earlier repaired face (so a bowtie's second fan shares one copy).
struct Choice {
    std::uint8_t copy = 0;
    std::uint8_t reuse = 0;
};

struct Builder {
    Mesh mesh;
    std::unordered_map<int, int> latest_copy;  // soup vertex -> its newest copy in a kept face

    explicit Builder(const TriangleSoup& soup) {
        mesh.tri.reserve(soup.points.size(), soup.triangles.size() * 3 / 2, soup.triangles.size());
        mesh.source_vertex.reserve(soup.points.size());
        for (std::size_t i = 0; i < soup.points.size(); ++i) {
            const auto& p = soup.points[i];
            mesh.tri.add_vertex(TriMesh::Point(p.x(), p.y(), p.z()));
            mesh.source_vertex.push_back(static_cast<int>(i));
        }
    }

    bool can_reuse(const std::array<int, 3>& t, std::uint8_t reuse) const {
        for (int i = 0; i < 3; ++i)
            if ((reuse >> i & 1) && !latest_copy.contains(t[static_cast<std::size_t>(i)])) return false;
        return true;
    }

    bool add(const std::array<int, 3>& t, Choice c) {
        std::array<OpenMesh::VertexHandle, 3> vh;
        std::array<bool, 3> fresh{};
        for (std::size_t i = 0; i < 3; ++i) {
            if (!(c.copy >> i & 1)) {
                vh[i] = OpenMesh::VertexHandle(t[i]);
            } else if (c.reuse >> i & 1) {
                vh[i] = OpenMesh::VertexHandle(latest_copy.at(t[i]));
            } else {
                // A copy of the point: add_vertex may reallocate the storage point() refers to.
                const TriMesh::Point p = mesh.tri.point(OpenMesh::VertexHandle(t[i]));
                vh[i] = mesh.tri.add_vertex(p);
                mesh.source_vertex.push_back(t[i]);
                fresh[i] = true;
            }
        }
        if (vh[0] == vh[1] || vh[1] == vh[2] || vh[0] == vh[2]) return false;
        if (!mesh.tri.add_face(vh[0], vh[1], vh[2]).is_valid()) return false;
        for (std::size_t i = 0; i < 3; ++i)
            if (fresh[i]) latest_copy[t[i]] = vh[i].idx();
        return true;
    }
};

// The smallest corner subset whose copies let a refused face in, reusing earlier copies where
// they fit; the probe keeps the face.
Choice repair_face(Builder& probe, const std::array<int, 3>& t) {
    for (std::uint8_t mask : kMasks)
        for (std::uint8_t reuse : {mask, std::uint8_t{0}}) {
            if (reuse != 0 && !probe.can_reuse(t, reuse)) continue;
            if (probe.add(t, {mask, reuse})) return {mask, reuse};
        }
    SKELSEG_ASSERT(false, "a face with three fresh vertices was refused");
    return {};
}

}  // namespace

Mesh build_mesh(const TriangleSoup& soup) {
    silence_openmesh();
    const int n_points = static_cast<int>(soup.points.size());
    for (const auto& t : soup.triangles)
        for (int v : t) SKELSEG_ASSERT(v >= 0 && v < n_points, "soup index out of range");

    // Pass 1: add faces, repairing refused ones. Failed tries leave isolated copies behind,
    // which change no later add_face decision and are never reused.
    std::vector<Choice> plan(soup.triangles.size());
    bool any_repair = false;
    Builder probe(soup);
    for (std::size_t f = 0; f < soup.triangles.size(); ++f) {
        if (probe.add(soup.triangles[f], {})) continue;
        plan[f] = repair_face(probe, soup.triangles[f]);
        any_repair = true;
    }
    if (!any_repair) return std::move(probe.mesh);

    // Pass 2: replay the plan without the failed tries, so no isolated copies remain.
    Builder final_build(soup);
    for (std::size_t f = 0; f < soup.triangles.size(); ++f) {
        bool ok = final_build.add(soup.triangles[f], plan[f]);
        if (!ok) ok = final_build.add(soup.triangles[f], {7, 0});
        SKELSEG_ASSERT(ok, "repair replay refused a face");
        if (plan[f].copy != 0) ++final_build.mesh.repair.faces_repaired;
    }
    final_build.mesh.repair.vertices_added = final_build.mesh.tri.n_vertices() - soup.points.size();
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

BoundingBox bounding_box(const TriMesh& mesh) {
    std::vector<Eigen::Vector3d> points;
    points.reserve(mesh.n_vertices());
    for (const auto v : mesh.vertices()) {
        const auto& p = mesh.point(v);
        points.emplace_back(p[0], p[1], p[2]);
    }
    return bounding_box(points);
}

double face_area(const TriMesh& mesh, OpenMesh::FaceHandle f) {
    std::array<TriMesh::Point, 3> p;
    int i = 0;
    for (auto v : mesh.fv_range(f)) p[static_cast<std::size_t>(i++)] = mesh.point(v);
    return 0.5 * OpenMesh::cross(p[1] - p[0], p[2] - p[0]).norm();
}

double mesh_area(const TriMesh& mesh) {
    double a = 0.0;
    for (auto f : mesh.faces()) a += face_area(mesh, f);
    return a;
}

double signed_volume(const TriangleSoup& soup) {
    double v = 0.0;
    for (const auto& t : soup.triangles)
        v += soup.points[static_cast<std::size_t>(t[0])].dot(
            soup.points[static_cast<std::size_t>(t[1])].cross(soup.points[static_cast<std::size_t>(t[2])]));
    return v / 6.0;
}

}  // namespace skelseg
