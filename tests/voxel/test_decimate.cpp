#include "core/decimate.hpp"
#include "core/mesh_info.hpp"
#include "voxel/shapes.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <map>
#include <set>
#include <stdexcept>
#include <vector>

using namespace skelseg;

TEST(Decimate, ReachesTheTargetAndKeepsTheSurfaceClosed) {
    const ShapeResult star = make_shape("star");
    const TriMesh coarse = decimate(star.mesh, 2000);
    EXPECT_LE(coarse.n_faces(), 2000u);
    EXPECT_GE(coarse.n_faces(), 1900u);
    const MeshInfo info = analyze_mesh(soup_of(coarse));
    EXPECT_TRUE(info.closed);
    ASSERT_EQ(info.components.size(), 1u);
    EXPECT_EQ(info.components[0].genus, 0);
    // Already coarse enough: unchanged.
    EXPECT_EQ(decimate(coarse, 5000).n_faces(), coarse.n_faces());
}

namespace {

// The positions of the vertices where faces of two labels meet, sorted.
std::vector<std::array<double, 3>> label_boundary(const TriMesh& mesh, const Labels& labels) {
    std::vector<std::array<double, 3>> out;
    for (const auto v : mesh.vertices()) {
        std::set<int> around;
        for (const auto f : mesh.vf_range(v)) around.insert(labels[static_cast<std::size_t>(f.idx())]);
        if (around.size() > 1) out.push_back({mesh.point(v)[0], mesh.point(v)[1], mesh.point(v)[2]});
    }
    std::sort(out.begin(), out.end());
    return out;
}

std::map<int, double> label_area(const TriMesh& mesh, const Labels& labels) {
    std::map<int, double> area;
    for (const auto f : mesh.faces()) area[labels[static_cast<std::size_t>(f.idx())]] += mesh.calc_face_area(f);
    return area;
}

}  // namespace

// Three labels by the centroid's height: the decimated mesh reaches the target, the vertices
// between labels are exactly those of the input (none moved or removed), and each label covers
// about the area it covered.
TEST(Decimate, LabelledKeepsEachPartsBoundaryAndArea) {
    const ShapeResult star = make_shape("star");
    const TriMesh& mesh = star.mesh;
    Labels labels(mesh.n_faces());
    for (const auto f : mesh.faces()) {
        const double z = mesh.calc_face_centroid(f)[2];
        labels[static_cast<std::size_t>(f.idx())] = z < -0.2 ? 0 : (z < 0.3 ? 1 : 2);
    }
    ASSERT_GT(mesh.n_faces(), 6000u);
    const LabelledMesh coarse = decimate_labelled(mesh, labels, 3000);
    ASSERT_EQ(coarse.labels.size(), coarse.mesh.n_faces());
    EXPECT_LE(coarse.mesh.n_faces(), 3000u);
    EXPECT_GE(coarse.mesh.n_faces(), 2800u);
    EXPECT_EQ(label_boundary(coarse.mesh, coarse.labels), label_boundary(mesh, labels));
    const auto before = label_area(mesh, labels), after = label_area(coarse.mesh, coarse.labels);
    ASSERT_EQ(after.size(), before.size());
    for (const auto& [l, a] : before) EXPECT_NEAR(after.at(l), a, 0.02 * a) << "label " << l;
    EXPECT_THROW(decimate_labelled(mesh, Labels(3, 0), 100), std::invalid_argument);
    // Already small enough: the input as it was.
    EXPECT_EQ(decimate_labelled(mesh, labels, mesh.n_faces()).labels, labels);
}
