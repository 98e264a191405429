#include "core/config.hpp"
#include "graphcut/boundary.hpp"
#include "graphcut/salience.hpp"
#include "voxel/shapes.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

using namespace skelseg;

namespace {

ZoneRequest zone(const Eigen::Vector3d& centre, const Eigen::Vector3d& to_part, double radius) {
    return ZoneRequest{centre, to_part, 0.3, radius, true, {}};
}

// An open tube, the cylinder x² + y² = r² for 0 ≤ z ≤ length without caps, `around` × `along`
// quads each split in two.
TriMesh open_tube(double r, double length, int around, int along) {
    TriMesh m;
    std::vector<TriMesh::VertexHandle> v;
    for (int j = 0; j <= along; ++j)
        for (int i = 0; i < around; ++i) {
            const double a = 2 * std::numbers::pi * i / around;
            v.push_back(m.add_vertex({r * std::cos(a), r * std::sin(a), length * j / along}));
        }
    auto at = [&](int i, int j) { return v[static_cast<std::size_t>(j * around + (i % around))]; };
    for (int j = 0; j < along; ++j)
        for (int i = 0; i < around; ++i) {
            m.add_face(at(i, j), at(i + 1, j), at(i + 1, j + 1));
            m.add_face(at(i, j), at(i + 1, j + 1), at(i, j + 1));
        }
    return m;
}

double face_fraction(const Boundary& b, const ShapeResult& s, int label) {
    std::size_t in = 0;
    for (int f : b.part_faces) in += s.labels[static_cast<std::size_t>(f)] == label;
    return b.part_faces.empty() ? 0.0 : static_cast<double>(in) / static_cast<double>(b.part_faces.size());
}

// The dumbbell's end sphere (truth 0) cut off by one loop round the neck (the bar's radius 0.35):
// at least 90% of its faces, and 95% of the part's faces its own.
void expect_end_sphere_at_neck(const Boundary& b, const ShapeResult& s) {
    EXPECT_EQ(b.loops.size(), 1u);
    EXPECT_NEAR(b.cut_length, 2 * std::numbers::pi * 0.35, 0.5);
    EXPECT_GT(face_fraction(b, s, 0), 0.95) << "the part is the end sphere";
    std::size_t end_faces = 0;
    for (int l : s.labels) end_faces += l == 0;
    EXPECT_GT(static_cast<double>(b.part_faces.size()), 0.9 * static_cast<double>(end_faces));
}

}  // namespace

// A zone on the dumbbell's bar next to one end, facing that end: the boundary follows the concave
// circle where the bar (radius 0.35) meets the sphere, so the part is that end sphere, cut off by
// one closed loop about 2π · 0.35 long, concave enough for the salience tests.
TEST(Boundary, ADumbbellsZoneCutsOffItsEndAtTheNeck) {
    const ShapeResult s = make_shape("dumbbell");
    const BoundaryMesh bm = prepare_boundary_mesh(s.mesh, EdgeWeight::RM);
    const Labels labels(s.mesh.n_faces(), 0);
    const Boundary b = find_boundary(bm, labels, {zone({1.2, 0, 0}, {-1, 0, 0}, 0.35)}, BoundaryOptions{});
    ASSERT_TRUE(b.ok) << b.reason;
    expect_end_sphere_at_neck(b, s);
    EXPECT_LT(b.strength, SalienceOptions{}.max_strength);
    EXPECT_EQ(salience_failure(b, bm.total_area, false, SalienceOptions{}), "");
    EXPECT_TRUE(std::is_sorted(b.part_faces.begin(), b.part_faces.end()));
}

// One cut of a ring separates nothing: the boundary reports a leak. Two cuts across the torus'
// tube at opposite sides, both facing +y, cut off the half y > 0: on a smooth tube the cut may
// run anywhere within the zones' slabs (|y| < d = 0.3, each about a tenth of the tube), so the
// part is half the area within a tenth, and each loop goes round the tube (2π · 0.35 at least).
TEST(Boundary, OneCutOfARingLeaksAndTwoCutItInHalves) {
    const ShapeResult s = make_shape("torus");
    const BoundaryMesh bm = prepare_boundary_mesh(s.mesh, EdgeWeight::RM);
    const Labels labels(s.mesh.n_faces(), 0);
    const Eigen::Vector3d up(0, 1, 0);
    BoundaryOptions on_a_cycle;
    on_a_cycle.close_loops = false;  // as a level asks on a branch of a cycle
    const Boundary one = find_boundary(bm, labels, {zone({1, 0, 0}, up, 0.35)}, on_a_cycle);
    EXPECT_FALSE(one.ok);
    EXPECT_TRUE(one.leaks) << one.reason;
    const Boundary two =
        find_boundary(bm, labels, {zone({1, 0, 0}, up, 0.35), zone({-1, 0, 0}, up, 0.35)}, BoundaryOptions{});
    ASSERT_TRUE(two.ok) << two.reason;
    EXPECT_EQ(two.loops.size(), 2u);
    EXPECT_NEAR(two.part_area / bm.total_area, 0.5, 0.1);
    for (int f : two.part_faces) ASSERT_GT(bm.centroid[static_cast<std::size_t>(f)].y(), -0.3);
    EXPECT_GT(two.cut_length, 0.95 * 2 * 2 * std::numbers::pi * 0.35);
}

// A zone limited to a section's surface that holds no face gives no boundary of its own: the
// ball is tried and gives the ball's answer.
TEST(Boundary, AFootprintZoneThatFailsFallsBackToTheBall) {
    const ShapeResult s = make_shape("dumbbell");
    const BoundaryMesh bm = prepare_boundary_mesh(s.mesh, EdgeWeight::RM);
    const Labels labels(s.mesh.n_faces(), 0);
    const ZoneRequest ball = zone({1.2, 0, 0}, {-1, 0, 0}, 0.35);
    ZoneRequest nowhere = ball;
    nowhere.around_section = [](const Eigen::Vector3d&) { return false; };
    const Boundary a = find_boundary(bm, labels, {ball}, BoundaryOptions{});
    const Boundary b = find_boundary(bm, labels, {nowhere}, BoundaryOptions{});
    ASSERT_TRUE(a.ok);
    ASSERT_TRUE(b.ok) << b.reason;
    EXPECT_EQ(b.part_faces, a.part_faces);
}

// Only the faces of the labelled part holding the zone are cut: with the end sphere already its
// own part, a zone at the other end cuts that end off, never a face of the first part.
TEST(Boundary, OnlyThePartHoldingTheZoneIsCut) {
    const ShapeResult s = make_shape("dumbbell");
    const BoundaryMesh bm = prepare_boundary_mesh(s.mesh, EdgeWeight::RM);
    Labels labels(s.mesh.n_faces(), 0);
    const Boundary first = find_boundary(bm, labels, {zone({1.2, 0, 0}, {-1, 0, 0}, 0.35)}, BoundaryOptions{});
    ASSERT_TRUE(first.ok);
    for (int f : first.part_faces) labels[static_cast<std::size_t>(f)] = 1;
    const Boundary second = find_boundary(bm, labels, {zone({2.8, 0, 0}, {1, 0, 0}, 0.35)}, BoundaryOptions{});
    ASSERT_TRUE(second.ok) << second.reason;
    for (int f : second.part_faces) ASSERT_EQ(labels[static_cast<std::size_t>(f)], 0);
    EXPECT_GT(face_fraction(second, s, 2), 0.95);
}

// The zone's outline: mesh edges with exactly one side in the zone (the mesh is closed).
TEST(Boundary, TheZoneOutlineIsTheZonesBorder) {
    const ShapeResult s = make_shape("dumbbell");
    const BoundaryMesh bm = prepare_boundary_mesh(s.mesh, EdgeWeight::RM);
    const Boundary b =
        find_boundary(bm, Labels(s.mesh.n_faces(), 0), {zone({1.2, 0, 0}, {-1, 0, 0}, 0.35)}, BoundaryOptions{});
    ASSERT_EQ(b.zones.size(), 1u);
    const auto& faces = b.zones[0].faces;
    ASSERT_FALSE(faces.empty());
    const auto outline = zone_outline(bm, b.zones);
    std::size_t border = 0;
    for (std::size_t e = 0; e < bm.edge_vertices.size(); ++e) {
        const auto h = s.mesh.halfedge_handle(s.mesh.edge_handle(static_cast<int>(e)), 0);
        const bool a = std::binary_search(faces.begin(), faces.end(), s.mesh.face_handle(h).idx());
        const bool c = std::binary_search(faces.begin(), faces.end(), s.mesh.opposite_face_handle(h).idx());
        border += a != c;
    }
    EXPECT_EQ(outline.size(), border);
    EXPECT_GT(border, 10u);
}

// Salience: each test in turn gives its reason; ring cuts take only the area tests.
TEST(Salience, EachTestRejectsWithItsReason) {
    Boundary b;
    b.ok = true;
    b.part_area = 0.2;
    b.cut_length = 0.5;
    b.strength = -1.0;
    const SalienceOptions o;
    EXPECT_EQ(salience_failure(b, 1.0, false, o), "");
    EXPECT_DOUBLE_EQ(protrusion(b), 0.8);
    Boundary small = b;
    small.part_area = 0.005;
    EXPECT_NE(salience_failure(small, 1.0, false, o).find("salience.min_area"), std::string::npos);
    Boundary rest = b;
    rest.part_area = 0.995;
    EXPECT_EQ(salience_failure(rest, 1.0, false, o), "rest too small");
    Boundary flat = b;
    flat.cut_length = 2.0;
    EXPECT_NE(salience_failure(flat, 1.0, false, o).find("salience.min_protrusion"), std::string::npos);
    EXPECT_EQ(salience_failure(flat, 1.0, true, o), "");
    Boundary weak = b;
    weak.strength = 0.0;
    EXPECT_NE(salience_failure(weak, 1.0, false, o).find("salience.max_boundary_strength"), std::string::npos);
    EXPECT_EQ(salience_failure(weak, 1.0, true, o), "");
}

// A zone whose band does not go all round the part (a ball of 0.34 about a point on the bar's
// surface covers a third of its circumference): its own cut leaves the end joined to the rest.
// boundary.close cuts again over the whole surface, the edges off the zone dearer, and the loop
// closes across the gap: the part is the end sphere, cut off by one loop round the neck.
TEST(Boundary, AZoneWithAGapIsClosedAcrossIt) {
    const ShapeResult s = make_shape("dumbbell");
    const BoundaryMesh bm = prepare_boundary_mesh(s.mesh, EdgeWeight::RM);
    const Labels labels(s.mesh.n_faces(), 0);
    const ZoneRequest partial = ZoneRequest{{1.2, 0.35, 0}, {-1, 0, 0}, 0.3, 0.02, true, {}};
    BoundaryOptions open;
    open.close_loops = false;
    const Boundary leaking = find_boundary(bm, labels, {partial}, open);
    EXPECT_FALSE(leaking.ok);
    EXPECT_TRUE(leaking.leaks) << leaking.reason;
    const Boundary closed = find_boundary(bm, labels, {partial}, BoundaryOptions{});
    ASSERT_TRUE(closed.ok) << closed.reason;
    EXPECT_EQ(closed.loops.size(), 1u);
    EXPECT_GT(face_fraction(closed, s, 0), 0.95) << "the part is the end sphere";
    // Round the neck, along mesh edges (a zigzag is up to half as long again as the circle).
    EXPECT_GT(closed.cut_length, 2 * std::numbers::pi * 0.35);
    EXPECT_LT(closed.cut_length, 1.5 * 2 * std::numbers::pi * 0.35);
    for (int v : closed.loops[0]) {
        const auto p = s.mesh.point(s.mesh.vertex_handle(static_cast<unsigned>(v)));
        ASSERT_NEAR(p[0], 1.2, 0.35) << "every vertex of the loop lies at the neck";
    }
}

// On an open surface (a part of the hierarchy is open where it was cut) a zone across the rim
// gives a boundary that runs from the border to the border: with boundary.open_ends it is one
// open path and the part the corner beyond the zone; without, it is refused as no closed loop.
TEST(Boundary, ABoundaryMayEndOnTheMeshsBorder) {
    const TriMesh tube = open_tube(0.5, 2.0, 48, 64);
    const BoundaryMesh bm = prepare_boundary_mesh(tube, EdgeWeight::RM);
    const Labels labels(tube.n_faces(), 0);
    const Eigen::Vector3d n = Eigen::Vector3d(1, 0, 1).normalized();
    const ZoneRequest across_rim{{0.5, 0, 1.8}, n, 0.1, 0.5, true, {}};
    BoundaryOptions closed_only;
    closed_only.open_ends = false;
    const Boundary refused = find_boundary(bm, labels, {across_rim}, closed_only);
    EXPECT_FALSE(refused.ok);
    EXPECT_EQ(refused.reason, "the boundary is not a closed loop");
    const Boundary b = find_boundary(bm, labels, {across_rim}, BoundaryOptions{});
    ASSERT_TRUE(b.ok) << b.reason;
    ASSERT_EQ(b.loops.size(), 1u);
    EXPECT_TRUE(tube.is_boundary(tube.vertex_handle(static_cast<unsigned>(b.loops[0].front()))));
    EXPECT_TRUE(tube.is_boundary(tube.vertex_handle(static_cast<unsigned>(b.loops[0].back()))));
    for (int f : b.part_faces) {
        const Eigen::Vector3d c = bm.centroid[static_cast<std::size_t>(f)];
        ASSERT_GT((c - across_rim.center).dot(n), -across_rim.half_width) << "the part lies beyond the zone";
    }
    EXPECT_GT(b.part_area, 0.0);
    EXPECT_LT(b.part_area, 0.2 * bm.total_area);
}

// Between hard terminals, without zones: the end sphere's far half (x < 0) tied to the part,
// the bar's middle (1.5 < x < 2.5) to the rest, the rest free. The min cut with the curvature
// capacity runs round the concave neck where bar (radius 0.35) meets sphere: one loop about
// 2π · 0.35 long, the part the end sphere.
TEST(Boundary, BetweenTerminalsTheCutFollowsTheNeck) {
    const ShapeResult s = make_shape("dumbbell");
    const BoundaryMesh bm = prepare_boundary_mesh(s.mesh, std::nullopt);
    const Labels labels(s.mesh.n_faces(), 0);
    std::vector<int> faces, tie;
    for (std::size_t f = 0; f < bm.centroid.size(); ++f) {
        const double x = bm.centroid[f].x();
        if (x > 2.5) continue;  // the other end: off the graph
        faces.push_back(static_cast<int>(f));
        tie.push_back(x < 0.0 ? 1 : (x > 1.5 ? -1 : 0));
    }
    const Boundary b = find_boundary_between(bm, labels, 0, faces, tie, BoundaryOptions{});
    ASSERT_TRUE(b.ok) << b.reason;
    expect_end_sphere_at_neck(b, s);
    EXPECT_LT(b.strength, -0.4) << "a concave loop";
    // No face tied to one side: no cut, with the reason. A tie per face, or an error.
    std::vector<int> only_part(tie.size(), 1);
    const Boundary none = find_boundary_between(bm, labels, 0, faces, only_part, BoundaryOptions{});
    EXPECT_FALSE(none.ok);
    EXPECT_FALSE(none.reason.empty());
    EXPECT_THROW(find_boundary_between(bm, labels, 0, faces, {}, BoundaryOptions{}), std::invalid_argument);
}
