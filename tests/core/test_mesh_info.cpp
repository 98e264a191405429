#include "core/mesh_info.hpp"
#include "core/mesh_io.hpp"
#include "test_support.hpp"

#include <nlohmann/json.hpp>

using namespace skelseg;
using skelseg::test::TempDir;

namespace {
MeshInfo info_of(const std::filesystem::path& path) {
    const LoadedMesh m = load_mesh(path);
    return analyze_mesh(m.soup, m.mesh.repair);
}
}  // namespace

TEST(MeshInfo, CubeIsClosedGenusZero) {
    TempDir dir;
    skelseg::test::write_file(dir / "cube.off", skelseg::test::cube_off());
    const MeshInfo info = info_of(dir / "cube.off");
    EXPECT_EQ(info.vertices, 8u);
    EXPECT_EQ(info.faces, 12u);
    EXPECT_EQ(info.edges, 18u);
    EXPECT_TRUE(info.closed);
    EXPECT_EQ(info.boundary_edges, 0u);
    EXPECT_EQ(info.misoriented_edges, 0u);
    ASSERT_EQ(info.components.size(), 1u);
    EXPECT_EQ(info.components[0].euler, 2);
    EXPECT_EQ(info.components[0].genus, 0);
    // 12 unit edges and 6 face diagonals of length sqrt 2.
    EXPECT_NEAR(info.mean_edge_length, (12 + 6 * std::sqrt(2.0)) / 18, 1e-12);
    EXPECT_EQ(info.bbox.extent(), Eigen::Vector3d(1, 1, 1));
}

TEST(MeshInfo, OpenSquareHasFourBoundaryEdgesAndNoGenus) {
    TempDir dir;
    skelseg::test::write_file(dir / "sq.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n");
    const MeshInfo info = info_of(dir / "sq.off");
    EXPECT_FALSE(info.closed);
    EXPECT_EQ(info.boundary_edges, 4u);
    ASSERT_EQ(info.components.size(), 1u);
    EXPECT_FALSE(info.components[0].genus.has_value());
}

TEST(MeshInfo, FlippedFaceIsMisoriented) {
    TempDir dir;
    std::string cube = skelseg::test::cube_off();
    cube.replace(cube.find("3 0 2 1"), 7, "3 0 1 2");
    skelseg::test::write_file(dir / "flip.off", cube);
    const MeshInfo info = info_of(dir / "flip.off");
    EXPECT_EQ(info.misoriented_edges, 3u);
    EXPECT_FALSE(info.components[0].genus.has_value());
}

TEST(MeshInfo, SharedMeshesHaveTheirKnownTopology) {
    SKELSEG_REQUIRE_DATA(data);
    const MeshInfo kitten = info_of(data / "meshes/kitten_5k.off");
    ASSERT_EQ(kitten.components.size(), 1u);
    EXPECT_EQ(kitten.components[0].genus, 1);

    const MeshInfo fertility = info_of(data / "meshes/fertility_4.5k.off");
    ASSERT_EQ(fertility.components.size(), 1u);
    EXPECT_EQ(fertility.components[0].genus, 4);

    const MeshInfo dinopet = info_of(data / "meshes/dinopet_8k_open.off");
    EXPECT_EQ(dinopet.boundary_edges, 215u);
    EXPECT_EQ(dinopet.components.size(), 13u);
    EXPECT_FALSE(dinopet.closed);

    const MeshInfo hand = info_of(data / "meshes/hand_810_open.obj");
    EXPECT_EQ(hand.boundary_edges, 16u);
    EXPECT_EQ(hand.vertices, 810u);

    const MeshInfo dragon = info_of(data / "meshes/dragon_2.5k.off");
    EXPECT_EQ(dragon.non_manifold_edges, 7u);
    EXPECT_EQ(dragon.faces_kept, 5000u);

    const MeshInfo octopus = info_of(data / "meshes/octopus_4k_4parts.off");
    EXPECT_EQ(octopus.components.size(), 4u);
    EXPECT_TRUE(octopus.closed);
}

TEST(MeshInfo, JsonCarriesEveryReportedNumber) {
    TempDir dir;
    skelseg::test::write_file(dir / "cube.off", skelseg::test::cube_off());
    const auto j = to_json(info_of(dir / "cube.off"));
    for (const char* key :
         {"vertices", "faces", "bounding_box", "mean_edge_length", "boundary_edges", "non_manifold_edges",
          "non_manifold_vertices", "degenerate_faces", "connected_components", "components", "closed"})
        EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j["components"][0]["genus"], 0);
}

namespace {
// A torus grid of n × m quads (two triangles each); `drop` quads removed from the start, and with
// `tube` the seam's ring of quads kept open (a cylinder: no wrap in the second direction).
TriangleSoup torus_soup(int n, int m, int drop, bool tube) {
    TriangleSoup s;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < m; ++j) {
            const double u = 2 * 3.141592653589793 * i / n, v = 2 * 3.141592653589793 * j / m;
            s.points.emplace_back((2 + std::cos(v)) * std::cos(u), (2 + std::cos(v)) * std::sin(u), std::sin(v));
        }
    auto id = [&](int i, int j) { return (i % n) * m + (j % m); };
    int q = 0;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < m; ++j, ++q) {
            if (q < drop || (tube && j == m - 1)) continue;
            s.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
            s.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        }
    for (std::size_t f = 0; f < s.triangles.size(); ++f) s.source_face.push_back(f);
    s.faces_in_file = s.triangles.size();
    return s;
}
}  // namespace

TEST(MeshInfo, SurfaceGenusOfClosedAndBoundedPieces) {
    EXPECT_EQ(surface_genus(build_mesh(torus_soup(12, 8, 0, false)).tri), 1);
    EXPECT_EQ(surface_genus(build_mesh(torus_soup(12, 8, 1, false)).tri),
              1);  // a torus with a hole: one loop, still genus 1
    EXPECT_EQ(surface_genus(build_mesh(torus_soup(12, 8, 0, true)).tri), 0);  // an open tube: two loops
    TempDir dir;
    skelseg::test::write_file(dir / "cube.off", skelseg::test::cube_off());
    EXPECT_EQ(surface_genus(load_mesh(dir / "cube.off").mesh.tri), 0);
    skelseg::test::write_file(dir / "sq.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n");
    EXPECT_EQ(surface_genus(load_mesh(dir / "sq.off").mesh.tri), 0);  // a disc
    skelseg::test::write_file(dir / "two.off",
                              "OFF\n6 2 0\n0 0 0\n1 0 0\n0 1 0\n5 0 0\n6 0 0\n5 1 0\n3 0 1 2\n3 3 4 5\n");
    EXPECT_FALSE(surface_genus(load_mesh(dir / "two.off").mesh.tri).has_value());
}

// The genus per component from the half-edge mesh is analyze_mesh's of its soup: several pieces
// of different sizes (a torus, a cube, an open tube, a disc), in its order (most faces first).
TEST(MeshInfo, ComponentGenusIsTheSoupAnalysisOfTheMesh) {
    TriangleSoup soup;
    auto append = [&](const TriangleSoup& s, double dx) {
        const auto base = static_cast<int>(soup.points.size());
        for (const auto& p : s.points) soup.points.push_back(p + Eigen::Vector3d(dx, 0, 0));
        for (const auto& t : s.triangles) soup.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    };
    append(torus_soup(6, 5, 0, true), 0);     // an open tube: 60 faces
    append(torus_soup(12, 8, 0, false), 10);  // a torus: 192 faces, the first in the order
    append(torus_soup(6, 5, 2, false), 20);   // a torus with a hole
    TempDir dir;
    skelseg::test::write_file(dir / "cube.off", skelseg::test::cube_off());
    append(load_mesh(dir / "cube.off").soup, 30);
    for (std::size_t f = 0; f < soup.triangles.size(); ++f) soup.source_face.push_back(f);
    soup.faces_in_file = soup.triangles.size();
    const TriMesh mesh = build_mesh(soup).tri;
    const MeshInfo info = analyze_mesh(soup_of(mesh));
    ASSERT_EQ(info.components.size(), 4u);
    std::vector<std::optional<long>> expected;
    for (const auto& c : info.components) expected.push_back(c.genus);
    EXPECT_EQ(component_genus(mesh), expected);
    EXPECT_EQ(expected.front(), 1);  // the closed torus
    EXPECT_EQ(expected.back(), 0);   // the cube
}
