#include "core/errors.hpp"
#include "core/mesh_info.hpp"
#include "core/mesh_io.hpp"
#include "test_support.hpp"

#include <cmath>
#include <cstring>
#include <regex>

using namespace skelseg;
using skelseg::test::TempDir;
using skelseg::test::write_file;

namespace {

// The number of faces a file declares, counted without our reader.
std::size_t declared_faces(const std::filesystem::path& path) {
    const std::string text = skelseg::test::read_file(path);
    const std::string ext = path.extension().string();
    std::smatch m;
    if (ext == ".off") {
        std::regex header(R"(OFF\s+(\d+)\s+(\d+))");
        if (std::regex_search(text, m, header)) return std::stoul(m[2]);
    } else if (ext == ".ply") {
        std::regex header(R"(element face (\d+))");
        if (std::regex_search(text, m, header)) return std::stoul(m[1]);
    } else if (ext == ".obj") {
        std::size_t n = 0;
        std::istringstream in(text);
        for (std::string line; std::getline(in, line);)
            if (line.rfind("f ", 0) == 0) ++n;
        return n;
    }
    ADD_FAILURE() << "no face count for " << path;
    return 0;
}

std::string error_of(const std::filesystem::path& path) {
    try {
        load_mesh(path);
    } catch (const MeshError& e) {
        return e.what();
    } catch (const FileError& e) {
        return e.what();
    }
    return "(no error)";
}

}  // namespace

TEST(MeshIO, EverySharedMeshLoadsWithTheFaceCountOfItsFile) {
    SKELSEG_REQUIRE_DATA(data);
    std::size_t n = 0;
    for (const auto& entry : std::filesystem::directory_iterator(data / "meshes")) {
        SCOPED_TRACE(entry.path().filename().string());
        const LoadedMesh m = load_mesh(entry.path());
        EXPECT_EQ(m.soup.faces_in_file, declared_faces(entry.path()));
        EXPECT_EQ(m.mesh.n_faces(), m.soup.triangles.size()) << "a face was lost building the mesh";
        EXPECT_EQ(m.soup.triangles.size(), m.soup.faces_in_file + m.soup.polygons_triangulated * 1)
            << "only quads are expected among the shared meshes";
        ++n;
    }
    EXPECT_GE(n, 19u);
}

TEST(MeshIO, NonManifoldDragonKeepsAllItsFaces) {
    SKELSEG_REQUIRE_DATA(data);
    const LoadedMesh m = load_mesh(data / "meshes/dragon_2.5k.off");
    EXPECT_EQ(m.mesh.n_faces(), 5000u);
    EXPECT_GT(m.mesh.repair.faces_repaired, 0u);
    EXPECT_EQ(m.mesh.n_vertices(), 2497u + m.mesh.repair.vertices_added);
    // Face order and geometry are unchanged: each mesh face has the soup triangle's points.
    for (auto f : m.mesh.tri.faces()) {
        const auto& t = m.soup.triangles[static_cast<std::size_t>(f.idx())];
        int k = 0;
        for (auto v : m.mesh.tri.fv_range(f)) {
            const auto& p = m.mesh.tri.point(v);
            const auto& q = m.soup.points[static_cast<std::size_t>(t[static_cast<std::size_t>(k++)])];
            ASSERT_EQ(p[0], q.x());
            ASSERT_EQ(p[1], q.y());
            ASSERT_EQ(p[2], q.z());
        }
    }
}

TEST(MeshIO, BuddhaQuadIsFannedIntoTwoTriangles) {
    SKELSEG_REQUIRE_DATA(data);
    const LoadedMesh m = load_mesh(data / "meshes/buddha_25k.off");
    EXPECT_EQ(m.soup.polygons_triangulated, 1u);
    EXPECT_EQ(m.soup.triangles.size(), m.soup.faces_in_file + 1);
    // The two triangles of the fanned face name the same source face.
    std::size_t shared = 0;
    for (std::size_t i = 1; i < m.soup.source_face.size(); ++i)
        shared += m.soup.source_face[i] == m.soup.source_face[i - 1];
    EXPECT_EQ(shared, 1u);
}

TEST(MeshIO, RepairKeepsEveryFaceOfAnEdgeWithThreeFaces) {
    TempDir dir;
    // Three triangles on edge 0-1.
    write_file(dir / "fin.off", "OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n");
    const LoadedMesh m = load_mesh(dir / "fin.off");
    EXPECT_EQ(m.mesh.n_faces(), 3u);
    EXPECT_EQ(m.mesh.repair.faces_repaired, 1u);
    const MeshInfo info = analyze_mesh(m.soup, m.mesh.repair);
    EXPECT_EQ(info.non_manifold_edges, 1u);
}

TEST(MeshIO, RepairGivesABowtieOneCopyOfItsVertex) {
    TempDir dir;
    // Two closed tetrahedra sharing vertex 0.
    write_file(dir / "bowtie.off",
               "OFF\n7 8 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n-1 0 0\n0 -1 0\n0 0 -1\n"
               "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"
               "3 0 5 4\n3 0 4 6\n3 0 6 5\n3 4 5 6\n");
    const LoadedMesh m = load_mesh(dir / "bowtie.off");
    EXPECT_EQ(m.mesh.n_faces(), 8u);
    EXPECT_EQ(m.mesh.repair.vertices_added, 1u);
    const MeshInfo info = analyze_mesh(m.soup, m.mesh.repair);
    EXPECT_EQ(info.non_manifold_vertices, 1u);
    EXPECT_EQ(info.components.size(), 1u);
}

TEST(MeshIO, FaceWithARepeatedCornerIsKeptAsDegenerate) {
    TempDir dir;
    write_file(dir / "deg.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 1\n");
    const LoadedMesh m = load_mesh(dir / "deg.off");
    EXPECT_EQ(m.mesh.n_faces(), 2u);
    EXPECT_EQ(analyze_mesh(m.soup).degenerate_faces, 1u);
}

TEST(MeshIO, RoundTripThroughEveryFormat) {
    TempDir dir;
    write_file(dir / "cube.off", skelseg::test::cube_off());
    const LoadedMesh cube = load_mesh(dir / "cube.off");
    for (const char* ext : {".off", ".obj", ".ply", ".stl"}) {
        SCOPED_TRACE(ext);
        const auto path = dir / (std::string("copy") + ext);
        write_mesh(path, cube.mesh.tri);
        const LoadedMesh back = load_mesh(path);
        ASSERT_EQ(back.soup.points.size(), 8u);  // STL's separate points are welded back
        ASSERT_EQ(back.soup.triangles.size(), 12u);
        const MeshInfo info = analyze_mesh(back.soup);
        EXPECT_TRUE(info.closed);
        ASSERT_EQ(info.components.size(), 1u);
        EXPECT_EQ(info.components[0].genus, 0);
        EXPECT_NEAR(signed_volume(back.soup), 1.0, 1e-12);
    }
}

TEST(MeshIO, ReadsAsciiAndBigEndianPly) {
    TempDir dir;
    write_file(dir / "a.ply",
               "ply\nformat ascii 1.0\ncomment x\nelement vertex 3\nproperty float x\nproperty float y\n"
               "property float z\nproperty uchar red\nelement face 1\nproperty list uchar int vertex_indices\n"
               "end_header\n0 0 0 1\n1 0 0 2\n0 1 0 3\n3 0 1 2\n");
    EXPECT_EQ(read_soup(dir / "a.ply").triangles.size(), 1u);

    std::string be =
        "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
        "property double z\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n";
    auto put = [&](const void* p, std::size_t n) {
        const auto* b = static_cast<const char*>(p);
        for (std::size_t i = n; i-- > 0;) be.push_back(b[i]);
    };
    const double coords[9] = {0, 0, 0, 2.5, 0, 0, 0, 1, 0};
    for (double c : coords) put(&c, 8);
    be.push_back(3);
    for (std::uint32_t v : {0u, 1u, 2u}) put(&v, 4);
    write_file(dir / "be.ply", be);
    const TriangleSoup s = read_soup(dir / "be.ply");
    ASSERT_EQ(s.points.size(), 3u);
    EXPECT_EQ(s.points[1].x(), 2.5);
    EXPECT_EQ(s.triangles[0][2], 2);
}

TEST(MeshIO, ObjNegativeIndicesAndSlashes) {
    TempDir dir;
    write_file(dir / "a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf -3/1/1 -1 -2\n");
    const TriangleSoup s = read_soup(dir / "a.obj");
    ASSERT_EQ(s.triangles.size(), 2u);
    EXPECT_EQ(s.triangles[1], (std::array<int, 3>{1, 3, 2}));
}

// --- rejections: one test per kind of bad input ---------------------------------------------

TEST(MeshIORejects, MissingFile) {
    EXPECT_NE(error_of("/nonexistent/mesh.off").find("does not exist"), std::string::npos);
}

TEST(MeshIORejects, UnknownFormat) {
    TempDir dir;
    write_file(dir / "mesh.xyz", "1 2 3\n");
    EXPECT_NE(error_of(dir / "mesh.xyz").find("unknown mesh format '.xyz'"), std::string::npos);
}

TEST(MeshIORejects, EmptyMesh) {
    TempDir dir;
    write_file(dir / "empty.off", "OFF\n0 0 0\n");
    write_file(dir / "empty.obj", "# nothing\n");
    write_file(dir / "points.obj", "v 0 0 0\nv 1 0 0\n");
    EXPECT_NE(error_of(dir / "empty.off").find("empty mesh"), std::string::npos);
    EXPECT_NE(error_of(dir / "empty.obj").find("empty mesh"), std::string::npos);
    EXPECT_NE(error_of(dir / "points.obj").find("empty mesh: 2 vertices"), std::string::npos);
}

TEST(MeshIORejects, NonFiniteCoordinates) {
    TempDir dir;
    write_file(dir / "nan.off", "OFF\n3 1 0\n0 0 0\n1 0 nan\n0 1 0\n3 0 1 2\n");
    write_file(dir / "inf.obj", "v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n");
    EXPECT_NE(error_of(dir / "nan.off").find("vertex 1 has a non-finite coordinate"), std::string::npos);
    EXPECT_NE(error_of(dir / "inf.obj").find("non-finite coordinate"), std::string::npos);
}

TEST(MeshIORejects, FaceIndexOutOfRange) {
    TempDir dir;
    write_file(dir / "bad.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n");
    write_file(dir / "bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
    write_file(dir / "neg.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n");
    EXPECT_NE(error_of(dir / "bad.off").find("face 0 refers to vertex 3, but there are 3 vertices"), std::string::npos);
    EXPECT_NE(error_of(dir / "bad.obj").find("refers to vertex 4, but there are 3 vertices"), std::string::npos);
    EXPECT_NE(error_of(dir / "neg.off").find("refers to vertex -1"), std::string::npos);
}

TEST(MeshIORejects, TruncatedAndMalformedFiles) {
    TempDir dir;
    write_file(dir / "short.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
    write_file(dir / "twocorner.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n");
    write_file(dir / "word.off", "OFF\n3 1 0\n0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n");
    write_file(dir / "short.stl", std::string(90, '\0'));
    EXPECT_NE(error_of(dir / "short.off").find("file ends after 1 of 2 faces"), std::string::npos);
    EXPECT_NE(error_of(dir / "twocorner.obj").find("has 2 corners"), std::string::npos);
    EXPECT_NE(error_of(dir / "word.off").find("'zero' is not a number"), std::string::npos);
    EXPECT_NE(error_of(dir / "short.stl").find("binary STL declares"), std::string::npos);
}
