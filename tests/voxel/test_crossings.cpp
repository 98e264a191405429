#include "core/errors.hpp"
#include "voxel/crossings.hpp"
#include "voxel/shapes.hpp"
#include "voxel/topology.hpp"
#include "voxel/voxelize.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <string>

using namespace skelseg;

namespace {

// An axis-aligned box, outward triangles, appended to s.
void add_box(TriangleSoup& s, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    const int base = static_cast<int>(s.points.size());
    for (int c = 0; c < 8; ++c)
        s.points.emplace_back(c & 1 ? hi.x() : lo.x(), c & 2 ? hi.y() : lo.y(), c & 4 ? hi.z() : lo.z());
    const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& q : quads) {
        s.triangles.push_back({base + q[0], base + q[1], base + q[2]});
        s.triangles.push_back({base + q[0], base + q[2], base + q[3]});
    }
    s.faces_in_file = s.triangles.size();
    s.source_face.resize(s.triangles.size());
}

int total_genus(const VoxelTopology& t) {
    int g = 0;
    for (const auto& c : t.components) g += c.genus;
    return g;
}

// The winding number of the soup about p, by casting one ray in a direction no grid line has.
int winding(const TriangleSoup& s, const Eigen::Vector3d& p) {
    const Eigen::Vector3d d = Eigen::Vector3d(0.5731, 0.3187, 0.7549).normalized();
    int w = 0;
    for (const auto& t : s.triangles) {
        const Eigen::Vector3d a = s.points[static_cast<std::size_t>(t[0])],
                              e1 = s.points[static_cast<std::size_t>(t[1])] - a,
                              e2 = s.points[static_cast<std::size_t>(t[2])] - a;
        const Eigen::Vector3d h = d.cross(e2);
        const double det = e1.dot(h);
        if (det == 0.0) continue;
        const Eigen::Vector3d sv = p - a, q = sv.cross(e1);
        const double u = sv.dot(h) / det, v = d.dot(q) / det, along = e2.dot(q) / det;
        if (u < 0 || v < 0 || u + v > 1 || along <= 0) continue;
        w += det < 0 ? 1 : -1;  // leaving through an outward face counts +1
    }
    return w;
}

}  // namespace

// Two boxes 0.2 voxels apart, the gap between two rows of voxel centres: the sign test joins them
// into one piece of the voxels; opening the gap keeps them two.
TEST(Crossings, AGapThinnerThanAVoxelStaysOpen) {
    TriangleSoup s;
    add_box(s, {0.01, 0.5, 0.5}, {10.4, 8.5, 8.5});
    add_box(s, {10.6, 0.5, 0.5}, {19.99, 8.5, 8.5});
    VoxelizeOptions o;
    o.resolution = 20;
    o.method = VoxelizeMethod::LevelSet;
    const VoxelizeResult joined = voxelize(s, o);
    EXPECT_EQ(interior_components(joined.mask).size(), 1u);
    o.carve_gaps = true;
    const VoxelizeResult apart = voxelize(s, o);
    EXPECT_EQ(interior_components(apart.mask).size(), 2u);
    // One centre per line through the contact (8 × 8 lines), the rest of each box kept.
    EXPECT_EQ(apart.gaps.edges, 64u);
    EXPECT_EQ(apart.gaps.voxels, 64u);
    EXPECT_EQ(apart.mask.count + 64, joined.mask.count);
}

// Six voxels of a 2×2×2 block round two missing opposite corners: a tunnel of the voxel complex
// that one voxel closes, where the surface has none; where the surface has one, it stays.
TEST(Crossings, APerforationIsFilledOnlyBeyondTheSurfaceGenus) {
    GridGeometry g;
    g.dims = {6, 6, 6};
    std::vector<std::uint8_t> inside(g.size(), 0);
    for (int k = 2; k < 4; ++k)
        for (int j = 2; j < 4; ++j)
            for (int i = 2; i < 4; ++i) inside[g.index(i, j, k)] = 1;
    inside[g.index(2, 2, 2)] = inside[g.index(3, 3, 3)] = 0;
    ASSERT_EQ(total_genus(voxel_topology(g, inside)), 1);
    auto keep = inside;
    const PerforationFill none = fill_perforations(g, keep, 1, [](std::size_t) { return 0.0; });
    EXPECT_EQ(none.voxels, 0u);
    EXPECT_EQ(keep, inside);
    // The corner nearer the surface goes in.
    const auto near = g.index(3, 3, 3);
    const PerforationFill one = fill_perforations(g, inside, 0, [&](std::size_t v) { return v == near ? 0.1 : 0.4; });
    EXPECT_EQ(one.voxels, 1u);
    EXPECT_EQ(one.genus_before, 1);
    EXPECT_EQ(one.genus_after, 0);
    EXPECT_EQ(inside[near], 1);
    EXPECT_EQ(inside[g.index(2, 2, 2)], 0);
    EXPECT_EQ(total_genus(voxel_topology(g, inside)), 0);
}

// Every centre the crossings move across the surface is where a ray cast in another direction
// puts it; on the thin-walled cup the level set errs on some.
TEST(Crossings, CorrectedCentresAgreeWithRayCasting) {
    const ShapeResult cup = make_shape("cup");
    const TriangleSoup s = soup_of(cup.mesh);
    VoxelizeOptions o;
    o.method = VoxelizeMethod::LevelSet;
    o.fill_perforations = false;
    const VoxelizeResult plain = voxelize(s, o);
    o.correct_sign = true;
    const VoxelizeResult corrected = voxelize(s, o);
    const auto& g = plain.mask.geom;
    std::size_t changed = 0, agree = 0;
    for (std::size_t v = 0; v < g.size(); ++v) {
        if (plain.mask.inside[v] == corrected.mask.inside[v]) continue;
        ++changed;
        const auto [i, j, k] = g.coords(v);
        agree += (winding(s, g.world(i, j, k)) > 0) == (corrected.mask.inside[v] != 0);
    }
    EXPECT_EQ(changed, corrected.gaps.added + corrected.gaps.removed);
    EXPECT_GT(changed, 0u);
    EXPECT_EQ(agree, changed);
}

// A plate one voxel thick with a hole two voxels long: no one voxel closes it (the first changes
// χ by 0), the two together do.
TEST(Crossings, AHoleTwoVoxelsWideIsFilledByAPair) {
    GridGeometry g;
    g.dims = {8, 7, 5};
    std::vector<std::uint8_t> inside(g.size(), 0);
    for (int j = 1; j < 6; ++j)
        for (int i = 1; i < 7; ++i) inside[g.index(i, j, 2)] = 1;
    inside[g.index(3, 3, 2)] = inside[g.index(4, 3, 2)] = 0;
    ASSERT_EQ(total_genus(voxel_topology(g, inside)), 1);
    const PerforationFill fill = fill_perforations(g, inside, 0, [](std::size_t) { return 0.0; });
    EXPECT_EQ(fill.voxels, 2u);
    EXPECT_EQ(fill.genus_after, 0);
    EXPECT_EQ(inside[g.index(3, 3, 2)], 1);
    EXPECT_EQ(inside[g.index(4, 3, 2)], 1);
}

// The crossings' interior is the winding number at every centre: wherever it differs from the
// level set's (on these shapes it does: centres within a hundredth of a voxel of the surface,
// where the level set's sign test errs), and at every centre of the interior's boundary.
TEST(Crossings, TheInteriorIsTheWindingNumberAtTheCentres) {
    for (const char* name : {"cup", "star", "bowl"}) {
        SCOPED_TRACE(name);
        const TriangleSoup s = soup_of(make_shape(name).mesh);
        VoxelizeOptions o;
        o.fill_perforations = false;
        o.min_component = 1;
        o.method = VoxelizeMethod::LevelSet;
        const VoxelizeResult level_set = voxelize(s, o);
        o.method = VoxelizeMethod::Crossings;
        const VoxelizeResult crossings = voxelize(s, o);
        EXPECT_EQ(crossings.method, VoxelizeMethod::Crossings);
        const auto& g = crossings.mask.geom;
        const auto& in = crossings.mask.inside;
        std::size_t differing = 0, boundary = 0, wrong = 0;
        for (std::size_t v = 0; v < g.size(); ++v) {
            const auto [i, j, k] = g.coords(v);
            bool edge = false;
            for (const auto& d : kFaceNeighbours)
                edge = edge ||
                       (g.contains(i + d[0], j + d[1], k + d[2]) && in[g.index(i + d[0], j + d[1], k + d[2])] != in[v]);
            const bool differs = level_set.mask.inside[v] != in[v];
            // Every differing centre; of the boundary's, one in 53 (the ray cast is slow).
            if (!differs && !(edge && v % 53 == 0)) continue;
            differing += differs;
            boundary += edge;
            wrong += (winding(s, g.world(i, j, k)) > 0) != (in[v] != 0);
        }
        EXPECT_GT(differing, 0u);
        EXPECT_GT(boundary, 300u);
        EXPECT_EQ(wrong, 0u);
    }
}

// A surface with boundary edges has no winding number: the crossings refuse it by name.
TEST(Crossings, TheCrossingsMethodRefusesAnOpenSurface) {
    TriangleSoup s;
    add_box(s, {0.5, 0.5, 0.5}, {8.5, 8.5, 8.5});
    s.triangles.pop_back();
    s.faces_in_file = s.triangles.size();
    s.source_face.resize(s.triangles.size());
    VoxelizeOptions o;
    o.resolution = 16;
    o.fill_holes = false;
    o.method = VoxelizeMethod::Crossings;
    try {
        voxelize(s, o);
        FAIL() << "expected an InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("voxel.method=crossings"), std::string::npos) << e.what();
    }
}
