#include "core/errors.hpp"
#include "core/labels.hpp"
#include "core/mesh_info.hpp"
#include "voxel/shapes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace skelseg;

namespace {

Eigen::Vector3d centroid(const TriMesh& m, OpenMesh::FaceHandle f) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (auto v : m.fv_range(f)) c += Eigen::Vector3d(m.point(v)[0], m.point(v)[1], m.point(v)[2]);
    return c / 3.0;
}

Config params(const std::string& shape, const std::vector<std::string>& sets) {
    return resolve_config(shape_schema(shape), std::nullopt, sets);
}

}  // namespace

class EveryShape : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryShape, IsClosedManifoldOneComponentWithItsGenusAndEveryPartLabelled) {
    const ShapeResult s = make_shape(GetParam());
    const TriangleSoup soup = soup_of(s.mesh);
    const MeshInfo info = analyze_mesh(soup);
    EXPECT_TRUE(info.closed);
    EXPECT_EQ(info.non_manifold_edges, 0u);
    EXPECT_EQ(info.non_manifold_vertices, 0u);
    EXPECT_EQ(info.misoriented_edges, 0u);
    EXPECT_EQ(info.degenerate_faces, 0u);
    ASSERT_EQ(info.components.size(), 1u);
    EXPECT_EQ(info.components[0].genus, s.expected_genus);
    EXPECT_GT(signed_volume(soup), 0.0) << "faces must point outward";

    ASSERT_EQ(s.labels.size(), s.mesh.n_faces()) << "every face labelled";
    for (int l : s.labels) ASSERT_TRUE(l >= 0 && l < static_cast<int>(s.part_names.size())) << l;
    EXPECT_EQ(count_labels(s.labels), s.part_names.size());
}

TEST_P(EveryShape, SameSeedSameMeshOtherSeedOtherMesh) {
    const std::string name = GetParam();
    // Coarse for speed; a thin shape that 40 cannot mesh (the glasses' frame) at its own default.
    const std::int64_t own = Config(shape_schema(name)).get_int("resolution");
    const std::string res = "resolution=" + std::to_string(own > 96 ? own : 40);
    const ShapeResult a = make_shape(name, params(name, {"perturb=0.05", "seed=11", res}));
    const ShapeResult b = make_shape(name, params(name, {"perturb=0.05", "seed=11", res}));
    const ShapeResult c = make_shape(name, params(name, {"perturb=0.05", "seed=12", res}));
    ASSERT_EQ(a.mesh.n_faces(), b.mesh.n_faces());
    EXPECT_EQ(a.labels, b.labels);
    for (auto v : a.mesh.vertices()) ASSERT_EQ(a.mesh.point(v), b.mesh.point(v));
    EXPECT_NE(signed_volume(soup_of(a.mesh)), signed_volume(soup_of(c.mesh)));
}

INSTANTIATE_TEST_SUITE_P(Shapes, EveryShape, ::testing::ValuesIn(shape_names()), [](const auto& param_info) {
    std::string n = param_info.param;
    for (char& ch : n)
        if (ch == '-') ch = '_';
    return n;
});

TEST(Shapes, AllRequiredShapesExist) {
    for (const char* name : {"duo-spheres", "dumbbell", "L", "T", "torus", "double-torus", "star", "quadruped"})
        EXPECT_NO_THROW(shape_schema(name)) << name;
}

TEST(Shapes, DuoSpheresVolumeAndSeamMatchTheGeometry) {
    // Two unit spheres at distance d: volume 2·(4/3)π − lens π(4r + d)(2r − d)²/12; the seam is
    // the plane x = d/2, so a face belongs to sphere 1 exactly when its centroid lies left of it.
    const ShapeResult s = make_shape("duo-spheres", params("duo-spheres", {"resolution=96"}));
    const double r = 1.0, d = 1.5;
    const double expected =
        2 * 4.0 / 3.0 * std::numbers::pi - std::numbers::pi * (4 * r + d) * (2 * r - d) * (2 * r - d) / 12;
    EXPECT_NEAR(signed_volume(soup_of(s.mesh)) / expected, 1.0, 0.01);
    std::size_t wrong = 0;
    for (auto f : s.mesh.faces()) {
        const int want = centroid(s.mesh, f).x() < d / 2 ? 0 : 1;
        wrong += s.labels[static_cast<std::size_t>(f.idx())] != want;
    }
    EXPECT_LE(static_cast<double>(wrong), 0.002 * static_cast<double>(s.mesh.n_faces()))
        << wrong << " faces off the seam";
}

TEST(Shapes, UnequalDuoSpheresHaveBothRadii) {
    const ShapeResult s = make_shape("duo-spheres", params("duo-spheres", {"radius2=0.5"}));
    double max_x = -1e9, min_x = 1e9;
    for (auto v : s.mesh.vertices()) {
        max_x = std::max(max_x, s.mesh.point(v)[0]);
        min_x = std::min(min_x, s.mesh.point(v)[0]);
    }
    const double d = 1.0 + 0.5 - 0.25 * 2 * 0.5;
    EXPECT_NEAR(min_x, -1.0, 2 * s.voxel_size);
    EXPECT_NEAR(max_x, d + 0.5, 2 * s.voxel_size);
}

TEST(Shapes, DumbbellBarIsTheMiddlePart) {
    const ShapeResult s = make_shape("dumbbell");
    for (auto f : s.mesh.faces()) {
        const double x = centroid(s.mesh, f).x();
        const int l = s.labels[static_cast<std::size_t>(f.idx())];
        if (x > 1.2 && x < 2.8) {
            EXPECT_EQ(l, 1) << "x = " << x;  // only the bar lies between the spheres
        }
        if (x < 0.0) {
            EXPECT_EQ(l, 0) << "x = " << x;
        }
        if (x > 4.0) {
            EXPECT_EQ(l, 2) << "x = " << x;
        }
    }
}

TEST(Shapes, StarHasOneArmPerCount) {
    for (int k : {1, 3, 7}) {
        const ShapeResult s = make_shape("star", params("star", {"arms=" + std::to_string(k)}));
        EXPECT_EQ(count_labels(s.labels), static_cast<std::size_t>(k + 1));
    }
}

// The typed parameters and a config of the same values make the same shape; a value a config
// would refuse is refused in code too, naming the key.
TEST(Shapes, TypedParametersAreTheConfigsValues) {
    StarShape star;
    star.arms = 3;
    star.resolution = 40;
    const ShapeResult typed = make_shape(star);
    const ShapeResult configured = make_shape("star", params("star", {"arms=3", "resolution=40"}));
    EXPECT_EQ(count_labels(typed.labels), 4u);
    EXPECT_EQ(typed.labels, configured.labels);
    EXPECT_EQ(shape_name(star), "star");
    EXPECT_EQ(shape_config(star).get_text("arms"), "3");
    EXPECT_EQ(std::get<StarShape>(shape_params("star", shape_config(star))).arms, 3);
    star.arms = 17;
    try {
        make_shape(star);
        FAIL();
    } catch (const ConfigError& e) {
        EXPECT_EQ(std::string(e.what()), "arms = 17: must be integer in [1, 16]");
    }
}

TEST(Shapes, ResolutionSetsTheVoxelSize) {
    const ShapeResult coarse = make_shape("torus", params("torus", {"resolution=32"}));
    const ShapeResult fine = make_shape("torus", params("torus", {"resolution=64"}));
    EXPECT_NEAR(coarse.voxel_size, 2 * 1.35 / 32, 1e-12);
    EXPECT_NEAR(coarse.voxel_size / fine.voxel_size, 2.0, 1e-12);
    EXPECT_GT(fine.mesh.n_faces(), 3 * coarse.mesh.n_faces());
}

TEST(Shapes, BadNamesAndImpossibleParametersAreInputErrors) {
    try {
        shape_schema("cube");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("unknown shape 'cube' (known shapes: duo-spheres"), std::string::npos);
    }
    EXPECT_THROW(make_shape("double-torus", params("double-torus", {"separation=3.5"})), InputError);
    EXPECT_THROW(make_shape("dumbbell", params("dumbbell", {"bar_radius=1.5"})), InputError);
    EXPECT_THROW(make_shape("quadruped", params("quadruped", {"tail_radius=0.05", "resolution=16"})), InputError);
}
