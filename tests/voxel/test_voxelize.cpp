#include "core/errors.hpp"
#include "core/mesh_io.hpp"
#include "test_support.hpp"
#include "voxel/shapes.hpp"
#include "voxel/voxelize.hpp"

#include <cmath>
#include <numbers>
#include <random>
#include <string>

using namespace skelseg;

namespace {

// A latitude-longitude sphere of radius r: closed, manifold, outward.
TriangleSoup uv_sphere(double r, int stacks, int slices) {
    TriangleSoup s;
    s.points.emplace_back(0, 0, r);
    for (int i = 1; i < stacks; ++i) {
        const double th = std::numbers::pi * i / stacks;
        for (int j = 0; j < slices; ++j) {
            const double ph = 2 * std::numbers::pi * j / slices;
            s.points.emplace_back(r * std::sin(th) * std::cos(ph), r * std::sin(th) * std::sin(ph), r * std::cos(th));
        }
    }
    s.points.emplace_back(0, 0, -r);
    const int south = static_cast<int>(s.points.size()) - 1;
    auto ring = [&](int i, int j) { return 1 + (i - 1) * slices + (j % slices); };
    for (int j = 0; j < slices; ++j) s.triangles.push_back({0, ring(1, j), ring(1, j + 1)});
    for (int i = 1; i + 1 < stacks; ++i)
        for (int j = 0; j < slices; ++j) {
            s.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
            s.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
        }
    for (int j = 0; j < slices; ++j) s.triangles.push_back({south, ring(stacks - 1, j + 1), ring(stacks - 1, j)});
    s.faces_in_file = s.triangles.size();
    s.source_face.resize(s.triangles.size());
    return s;
}

}  // namespace

TEST(Voxelize, SphereVolumeWithinTwoPercentAtRadiusTwentyVoxels) {
    const TriangleSoup sphere = uv_sphere(1.0, 200, 400);
    const double exact = 4.0 / 3.0 * std::numbers::pi;
    for (int resolution : {40, 64}) {  // r = 20 and 32 voxels
        for (VoxelizeMethod method : {VoxelizeMethod::LevelSet, VoxelizeMethod::Shell}) {
            VoxelizeOptions o;
            o.resolution = resolution;
            o.method = method;
            const VoxelizeResult v = voxelize(sphere, o);
            EXPECT_EQ(v.method, method);
            EXPECT_NEAR(v.mask.volume() / exact, 1.0, 0.02) << to_string(method) << " at " << resolution;
            EXPECT_EQ(interior_components(v.mask).size(), 1u);
        }
    }
}

TEST(Voxelize, GridFitsTheLongestSideAndPadsForCharges) {
    const ShapeResult s = make_shape("dumbbell");
    VoxelizeOptions o;
    o.resolution = 50;
    o.padding = 4;
    const VoxelizeResult v = voxelize(soup_of(s.mesh), o);
    EXPECT_NEAR(v.mask.geom.voxel_size, 6.0 / 50, 1e-3);  // longest side: 4 + 2 radii
    EXPECT_GE(v.mask.geom.dims[0], 50 + 8);
    const auto& g = v.mask.geom;
    for (int k = 0; k < g.dims[2]; ++k)
        for (int j = 0; j < g.dims[1]; ++j)
            for (int i = 0; i < g.dims[0]; ++i)
                if (v.mask.at(i, j, k)) {
                    ASSERT_GE(std::min({i, j, k}), 4);
                    ASSERT_LT(std::max({i - g.dims[0], j - g.dims[1], k - g.dims[2]}), -4);
                }
}

// voxel.size in place of the resolution: that edge, whatever the mesh's extent, on the lattice of
// the origin, so that a mesh and a moved copy of it (by whole voxels) have the same voxels.
TEST(Voxelize, AGivenVoxelSizeIsKeptOnTheOriginsLattice) {
    const TriangleSoup sphere = uv_sphere(1.0, 40, 80);
    VoxelizeOptions o;
    o.size = 0.05;
    const VoxelizeResult v = voxelize(sphere, o);
    EXPECT_DOUBLE_EQ(v.mask.geom.voxel_size, 0.05);
    EXPECT_GE(v.mask.geom.dims[0], 40);  // 2 / 0.05 across, and the padding
    TriangleSoup moved = sphere;
    for (auto& p : moved.points) p += Eigen::Vector3d(0.35, -0.2, 0.05);  // 7, −4 and 1 voxels
    const VoxelizeResult w = voxelize(moved, o);
    ASSERT_EQ(w.mask.geom.dims, v.mask.geom.dims);
    EXPECT_EQ(w.mask.geom.offset[0] - v.mask.geom.offset[0], 7);
    EXPECT_EQ(w.mask.geom.offset[1] - v.mask.geom.offset[1], -4);
    EXPECT_EQ(w.mask.geom.offset[2] - v.mask.geom.offset[2], 1);
    EXPECT_EQ(w.mask.inside, v.mask.inside);
}

// Anchored at the bounding box, the lattice moves with the mesh: a move by any fraction of a voxel,
// on every method, gives the same voxels, the origin moved by the same vector.
TEST(Voxelize, ABoxAnchoredLatticeMovesWithTheMesh) {
    const TriangleSoup star = soup_of(make_shape("star").mesh);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    for (const VoxelizeMethod method : {VoxelizeMethod::LevelSet, VoxelizeMethod::Crossings, VoxelizeMethod::Shell}) {
        VoxelizeOptions o;
        o.anchor = LatticeAnchor::Box;
        o.method = method;
        const VoxelizeResult v = voxelize(star, o);
        const double h = v.mask.geom.voxel_size;
        for (int trial = 0; trial < 5; ++trial) {
            const Eigen::Vector3d shift = Eigen::Vector3d(unit(rng), unit(rng), unit(rng)) * 7.3 * h;
            TriangleSoup moved = star;
            for (auto& p : moved.points) p += shift;
            const VoxelizeResult w = voxelize(moved, o);
            ASSERT_EQ(w.mask.geom.dims, v.mask.geom.dims);
            EXPECT_EQ(w.mask.geom.offset, v.mask.geom.offset);
            for (int a = 0; a < 3; ++a)
                EXPECT_NEAR(
                    w.mask.geom.origin[static_cast<std::size_t>(a)] - v.mask.geom.origin[static_cast<std::size_t>(a)],
                    shift[a], 1e-12);
            EXPECT_EQ(w.mask.inside, v.mask.inside) << "method " << static_cast<int>(method) << ", trial " << trial;
        }
        // The box's lowest corner lies half a voxel past the first centre inside the padding.
        const BoundingBox box = bounding_box(star.points);
        const Eigen::Vector3d first = v.mask.geom.world(o.padding, o.padding, o.padding);
        EXPECT_NEAR((box.min - first).maxCoeff() / h, 0.5, 1e-9);
        EXPECT_NEAR((box.min - first).minCoeff() / h, 0.5, 1e-9);
    }
}

TEST(Voxelize, AutoPicksLevelSetForCleanMeshesAndShellForBrokenOnes) {
    const ShapeResult s = make_shape("torus");
    EXPECT_EQ(voxelize(soup_of(s.mesh)).method, VoxelizeMethod::LevelSet);
    SKELSEG_REQUIRE_DATA(data);
    EXPECT_EQ(voxelize(read_soup(data / "meshes/dragon_2.5k.off")).method, VoxelizeMethod::Shell);
    EXPECT_EQ(voxelize(read_soup(data / "meshes/octopus_4k_4parts.off")).method, VoxelizeMethod::Shell);
}

TEST(Voxelize, ShellMatchesLevelSetOnClosedMeshes) {
    SKELSEG_REQUIRE_DATA(data);
    for (const char* name : {"hand_8k.obj", "cow_2903.obj"}) {
        const TriangleSoup soup = read_soup(data / "meshes" / name);
        VoxelizeOptions o;
        o.method = VoxelizeMethod::LevelSet;
        const double ls = voxelize(soup, o).mask.volume();
        o.method = VoxelizeMethod::Shell;
        EXPECT_NEAR(voxelize(soup, o).mask.volume() / ls, 1.0, 0.01) << name;
    }
}

TEST(Voxelize, OpenMeshesBecomeOneSolid) {
    SKELSEG_REQUIRE_DATA(data);
    const double closed = voxelize(read_soup(data / "meshes/hand_8k.obj")).mask.volume();
    for (VoxelizeMethod method : {VoxelizeMethod::Auto, VoxelizeMethod::Shell}) {
        VoxelizeOptions o;
        o.method = method;
        const VoxelizeResult open = voxelize(read_soup(data / "meshes/hand_810_open.obj"), o);
        EXPECT_EQ(open.holes_filled, 1u);
        EXPECT_EQ(interior_components(open.mask).size(), 1u);
        EXPECT_NEAR(open.mask.volume() / closed, 1.0, 0.05) << to_string(method);
    }
    const VoxelizeResult dinopet = voxelize(read_soup(data / "meshes/dinopet_8k_open.off"));
    EXPECT_EQ(dinopet.method, VoxelizeMethod::Shell);
    EXPECT_EQ(interior_components(dinopet.mask).size(), 1u);
}

TEST(Voxelize, LeakingHolesFailNamingTheShellOption) {
    // A cube with its top face missing: without hole filling the flood runs inside.
    TriangleSoup cube;
    cube.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    for (auto& p : cube.points) p += Eigen::Vector3d::Constant(0.01);  // faces off the voxel centres
    cube.triangles = {{0, 2, 1}, {0, 3, 2}, {0, 1, 5}, {0, 5, 4}, {1, 2, 6},
                      {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
    VoxelizeOptions o;
    o.resolution = 32;
    o.fill_holes = false;
    try {
        voxelize(cube, o);
        const auto r = voxelize(cube, o);
        FAIL() << "expected a leak; got " << r.mask.count << " interior voxels, " << r.shell_voxels
               << " shell voxels, method " << to_string(r.method);
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("voxel.shell"), std::string::npos) << e.what();
    }
    o.fill_holes = true;
    const VoxelizeResult filled = voxelize(cube, o);
    EXPECT_EQ(filled.holes_filled, 1u);
    EXPECT_NEAR(filled.mask.volume(), 1.0, 0.05);
}

// Options reached from the library (not the config) are checked against the config's ranges.
TEST(Voxelize, OptionsOutOfRangeAreConfigErrors) {
    const ShapeResult s = make_shape("dumbbell");
    for (const auto& bad : {VoxelizeOptions{.resolution = 0}, VoxelizeOptions{.resolution = 100000},
                            VoxelizeOptions{.shell = std::nan("")}, VoxelizeOptions{.padding = -1}}) {
        EXPECT_THROW(voxelize(soup_of(s.mesh), bad), ConfigError);
    }
    EXPECT_NO_THROW(VoxelizeOptions{}.validate());
}

TEST(Grid, NearestIndexRoundsAsLround) {
    // Halves (away from zero), their neighbours one ulp either side, and random coordinates.
    std::vector<double> xs;
    for (int i = -40; i <= 40; ++i) {
        const double h = i + 0.5;
        xs.insert(xs.end(), {h, std::nextafter(h, -1e9), std::nextafter(h, 1e9), static_cast<double>(i),
                             std::nextafter(static_cast<double>(i), -1e9), 0.49999999999999994});
    }
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> any(-3e5, 3e5);
    for (int i = 0; i < 10000; ++i) xs.push_back(any(rng));
    for (const double x : xs) ASSERT_EQ(nearest_index(x), std::lround(x)) << x;
    EXPECT_LT(nearest_index(std::nan("")), -1000000);
    EXPECT_GT(nearest_index(1e300), 1000000);
}

TEST(Voxelize, MeshTooSmallForOpenVdbsVoxelsIsAnInputError) {
    // A torus 1e-4 across at 96 voxels: voxels of 1e-6, below OpenVDB's smallest transform; at
    // 1e-2 across it voxelizes.
    for (const double size : {1e-4, 1e-2}) {
        SCOPED_TRACE(size);
        TriangleSoup soup = soup_of(make_shape("torus").mesh);
        const BoundingBox box = bounding_box(soup.points);
        for (auto& p : soup.points) p = (p - box.min) * (size / box.extent().maxCoeff());
        VoxelizeOptions o;
        o.resolution = 96;
        if (size < 1e-3) {
            try {
                voxelize(soup, o);
                FAIL() << "expected an InputError";
            } catch (const InputError& e) {
                EXPECT_NE(std::string(e.what()).find("too small to voxelize"), std::string::npos) << e.what();
            }
        } else {
            EXPECT_GT(voxelize(soup, o).mask.count, 1000u);
        }
    }
}
