#include "core/errors.hpp"
#include "graphcut/weights.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>

using namespace skelseg;

namespace {

TriMesh mesh_of(const std::vector<Eigen::Vector3d>& pts, const std::vector<std::array<int, 3>>& tris) {
    TriangleSoup s;
    s.points = pts;
    s.triangles = tris;
    s.faces_in_file = tris.size();
    s.source_face.resize(tris.size());
    return build_mesh(s).tri;
}

OpenMesh::HalfedgeHandle halfedge(const TriMesh& m, int a, int b) {
    return m.find_halfedge(OpenMesh::VertexHandle(a), OpenMesh::VertexHandle(b));
}

// Unit square folded along its diagonal 0–2 so the normals meet at angle theta.
TriMesh folded_square(double theta) {
    const double s = std::sin(theta), c = std::cos(theta);
    // Face (0,1,2) in the xy-plane; face (0,2,3) rotated about the diagonal by theta.
    const Eigen::Vector3d d = Eigen::Vector3d(1, 1, 0).normalized();
    const Eigen::Vector3d p3(0, 1, 0);
    const Eigen::Vector3d rotated = p3 * c + d.cross(p3) * s + d * d.dot(p3) * (1 - c);
    return mesh_of({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, rotated}, {{0, 1, 2}, {0, 2, 3}});
}

TriMesh regular_tetrahedron() {
    return mesh_of({{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}}, {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}});
}

TriMesh flat_grid(int n) {
    std::vector<Eigen::Vector3d> p;
    std::vector<std::array<int, 3>> t;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) p.emplace_back(i, j, 0);
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const int a = j * (n + 1) + i;
            t.push_back({a, a + 1, a + n + 2});
            t.push_back({a, a + n + 2, a + n + 1});
        }
    return mesh_of(p, t);
}

// An icosphere of radius r (regular away from the 12 degree-5 vertices).
TriMesh icosphere(double r, int subdivisions) {
    const double g = (1 + std::sqrt(5.0)) / 2;
    std::vector<Eigen::Vector3d> p = {{-1, g, 0},  {1, g, 0},  {-1, -g, 0}, {1, -g, 0}, {0, -1, g},  {0, 1, g},
                                      {0, -1, -g}, {0, 1, -g}, {g, 0, -1},  {g, 0, 1},  {-g, 0, -1}, {-g, 0, 1}};
    std::vector<std::array<int, 3>> t = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                         {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                         {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                         {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
    for (auto& q : p) q.normalize();
    for (int s = 0; s < subdivisions; ++s) {
        std::map<std::pair<int, int>, int> mid;
        auto midpoint = [&](int a, int b) {
            auto key = std::minmax(a, b);
            auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            p.push_back((p[static_cast<std::size_t>(a)] + p[static_cast<std::size_t>(b)]).normalized());
            return mid[key] = static_cast<int>(p.size()) - 1;
        };
        std::vector<std::array<int, 3>> next;
        for (const auto& f : t) {
            const int a = midpoint(f[0], f[1]), b = midpoint(f[1], f[2]), c = midpoint(f[2], f[0]);
            next.push_back({f[0], a, c});
            next.push_back({f[1], b, a});
            next.push_back({f[2], c, b});
            next.push_back({a, b, c});
        }
        t = next;
    }
    for (auto& q : p) q *= r;
    return mesh_of(p, t);
}

// An open tube of radius r along z.
TriMesh cylinder(double r, int around, int along, double length) {
    std::vector<Eigen::Vector3d> p;
    std::vector<std::array<int, 3>> t;
    for (int j = 0; j <= along; ++j)
        for (int i = 0; i < around; ++i) {
            const double a = 2 * std::numbers::pi * i / around;
            p.emplace_back(r * std::cos(a), r * std::sin(a), length * j / along);
        }
    for (int j = 0; j < along; ++j)
        for (int i = 0; i < around; ++i) {
            const int a = j * around + i, b = j * around + (i + 1) % around;
            t.push_back({a, b, b + around});
            t.push_back({a, b + around, a + around});
        }
    return mesh_of(p, t);
}

}  // namespace

TEST(Melax, FoldedSquareBoundaryEdgeSeesTheFold) {
    for (double theta : {0.3, 1.0, 2.0}) {
        const TriMesh m = folded_square(theta);
        // Edge 0→1 lies only on face (0,1,2); vertex 0 also touches the folded face.
        EXPECT_NEAR(melax_cost(m, halfedge(m, 0, 1)), 1.0 * (1 - std::cos(theta)) / 2, 1e-12);
        // The fold edge itself: every face at 0 is one of its own faces, so the cost is 0.
        EXPECT_NEAR(melax_cost(m, halfedge(m, 0, 2)), 0.0, 1e-12);
    }
}

TEST(Melax, RegularTetrahedronEdgeIsTwoThirdsOfItsLength) {
    const TriMesh m = regular_tetrahedron();
    const double a = std::sqrt(8.0);
    for (auto h : m.halfedges()) EXPECT_NEAR(melax_cost(m, h), a * 2.0 / 3.0, 1e-12);
}

TEST(KimLevin, RegularTetrahedronFromItsAnglesAndDihedrals) {
    const TriMesh m = regular_tetrahedron();
    const double a = std::sqrt(8.0);
    const double area = 3 * std::sqrt(3.0) / 4 * a * a;  // three faces at each vertex
    const double K = std::numbers::pi / (area / 3);
    const double beta = std::acos(-1.0 / 3.0);  // angle between outward normals
    const double H = 0.25 * 3 * a * beta / (area / 3);
    ASSERT_GT(K, 0);
    for (double c : kim_levin_curvature(m)) EXPECT_NEAR(c, 2 * H, 1e-12);
}

TEST(KimLevin, SphereCurvatureIsTwoOverRadius) {
    const double r = 2.5;
    const TriMesh m = icosphere(r, 5);
    const auto c = kim_levin_curvature(m);
    std::size_t checked = 0;
    for (auto v : m.vertices()) {
        if (m.valence(v) != 6) continue;  // away from the 12 irregular vertices
        EXPECT_NEAR(c[static_cast<std::size_t>(v.idx())] * r / 2, 1.0, 0.02);
        ++checked;
    }
    EXPECT_GT(checked, 10000u);
}

TEST(KimLevin, CylinderCurvatureIsOneOverRadius) {
    const double r = 0.7;
    const TriMesh m = cylinder(r, 200, 100, 3.0);
    const auto c = kim_levin_curvature(m);
    for (auto v : m.vertices()) {
        if (m.is_boundary(v)) continue;
        EXPECT_NEAR(c[static_cast<std::size_t>(v.idx())] * r, 1.0, 0.02);
    }
}

TEST(Weights, FlatGridHasZeroMelaxAndCappedReciprocal) {
    const TriMesh m = flat_grid(6);
    for (double w : edge_weights(m, EdgeWeight::M)) EXPECT_EQ(w, 0.0);
    WeightOptions o;
    o.epsilon = 1e-9;
    for (double w : edge_weights(m, EdgeWeight::RM, o)) EXPECT_DOUBLE_EQ(w, 1e9);  // 1/(0 + ε·1)
    for (double w : edge_weights(m, EdgeWeight::KL)) EXPECT_NEAR(w, 0.0, 1e-9);
    for (double w : edge_weights(m, EdgeWeight::LT)) EXPECT_NEAR(w, 0.0, 1e-18);
}

TEST(Weights, LindstromTurkOnTheRegularTetrahedron) {
    // Collapsing any edge: the star is all four faces, the optimal placement is the centroid,
    // and each face's tetrahedron has height = the inradius a/(2√6) over base area (√3/4)a².
    const TriMesh m = regular_tetrahedron();
    const double a = std::sqrt(8.0);
    const double n = 2 * std::sqrt(3.0) / 4 * a * a, r = a / (2 * std::sqrt(6.0));
    const double fV = 4 * (n * r) * (n * r) / 36;
    for (auto e : m.edges()) EXPECT_NEAR(lindstrom_turk_cost(m, e, 0.5), 0.5 * fV, 1e-12);
    // edge_weights first scales to a unit bounding-box diagonal (here √12): f_V goes as length⁶.
    for (double w : edge_weights(m, EdgeWeight::LT)) EXPECT_NEAR(w, 0.5 * fV / std::pow(12.0, 3), 1e-15);
}

TEST(Weights, AreScaleInvariant) {
    const TriMesh a = folded_square(0.5);
    TriMesh big = a;
    for (auto v : big.vertices()) big.set_point(v, big.point(v) * 37.0);
    for (EdgeWeight which : all_edge_weights()) {
        const auto wa = edge_weights(a, which), wb = edge_weights(big, which);
        for (std::size_t i = 0; i < wa.size(); ++i) EXPECT_NEAR(wa[i], wb[i], 1e-12 + 1e-9 * wa[i]) << to_string(which);
    }
}

TEST(Weights, MelaxOfEveryEdgeIsMelaxCostOfItsTwoDirections) {
    // edge_weights keeps the faces' normals once per mesh; melax_cost computes them per edge.
    // A bumpy sphere (every dihedral different) and an open tube (boundary edges).
    TriMesh bumpy = icosphere(1.0, 2);
    for (auto v : bumpy.vertices()) {
        const auto p = bumpy.point(v);
        bumpy.set_point(v, p * (1.0 + 0.1 * std::sin(7.0 * p[0]) * std::cos(5.0 * p[1] + p[2])));
    }
    for (const TriMesh& mesh : {bumpy, cylinder(1.0, 9, 4, 3.0)}) {
        TriMesh unit = mesh;  // as edge_weights scales it: to a unit bounding-box diagonal
        std::vector<Eigen::Vector3d> pts;
        for (auto v : unit.vertices()) pts.emplace_back(unit.point(v)[0], unit.point(v)[1], unit.point(v)[2]);
        const double d = bounding_box(pts).diagonal();
        for (auto v : unit.vertices()) unit.set_point(v, unit.point(v) / d);
        for (const char* symmetry : {"min", "max", "mean"}) {
            WeightOptions o;
            o.melax_symmetry = symmetry;
            const auto w = edge_weights(mesh, EdgeWeight::M, o);
            std::size_t bent = 0;
            for (auto e : unit.edges()) {
                const double uv = melax_cost(unit, unit.halfedge_handle(e, 0)),
                             vu = melax_cost(unit, unit.halfedge_handle(e, 1));
                const double want = o.melax_symmetry == "min"   ? std::min(uv, vu)
                                    : o.melax_symmetry == "max" ? std::max(uv, vu)
                                                                : (uv + vu) / 2;
                EXPECT_EQ(w[static_cast<std::size_t>(e.idx())], want) << symmetry << " edge " << e.idx();
                bent += want > 0.0;
            }
            EXPECT_GT(bent, unit.n_edges() / 2) << symmetry;
        }
    }
}

TEST(Weights, DegenerateFacesAndBoundaryEdgesStayFinite) {
    // A fan with a zero-area face (collinear 0, 1, 2) and boundary all around.
    const TriMesh m = mesh_of({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {1, 1, 0}, {1, -1, 0.5}, {1, 1, 1}},
                              {{0, 1, 3}, {1, 2, 3}, {0, 2, 1}, {0, 4, 2}, {3, 2, 5}});
    for (EdgeWeight w : all_edge_weights()) {
        for (double x : edge_weights(m, w)) {
            EXPECT_TRUE(std::isfinite(x)) << to_string(w);
            EXPECT_GE(x, 0.0) << to_string(w);
        }
    }
    for (double c : kim_levin_curvature(m)) EXPECT_TRUE(std::isfinite(c));
}

TEST(Weights, NamesRoundTripAndUnknownIsAnError) {
    for (EdgeWeight w : all_edge_weights()) EXPECT_EQ(edge_weight_from_string(to_string(w)), w);
    EXPECT_THROW(edge_weight_from_string("XY"), InputError);
}

TEST(Weights, OptionsOutOfRangeAreConfigErrors) {
    EXPECT_NO_THROW(skelseg::WeightOptions{}.validate());
    for (const auto& bad : {skelseg::WeightOptions{.epsilon = -1.0}, skelseg::WeightOptions{.lambda = 2.0},
                            skelseg::WeightOptions{.melax_symmetry = "median"}})
        EXPECT_THROW(bad.validate(), skelseg::ConfigError);
}
