#include "graphcut/curvature.hpp"
#include "graphcut/detail/curvature.hpp"
#include "subdivision.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/QR>
#include <Eigen/SVD>

using namespace skelseg;

namespace {

// A triangulated height field z = f(x, y) on [−h, h]² (n × n vertices), oriented +z.
template <class F>
TriMesh height_field(int n, double h, F f) {
    TriMesh m;
    std::vector<TriMesh::VertexHandle> v;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const double x = -h + 2 * h * i / (n - 1), y = -h + 2 * h * j / (n - 1);
            v.push_back(m.add_vertex({x, y, f(x, y)}));
        }
    auto at = [&](int i, int j) { return v[static_cast<std::size_t>(j * n + i)]; };
    for (int j = 0; j + 1 < n; ++j)
        for (int i = 0; i + 1 < n; ++i) {
            m.add_face(at(i, j), at(i + 1, j), at(i + 1, j + 1));
            m.add_face(at(i, j), at(i + 1, j + 1), at(i, j + 1));
        }
    return m;
}

// A UV sphere of radius r, outward.
TriMesh uv_sphere(double r, int rings, int segments) {
    TriMesh m;
    std::vector<TriMesh::VertexHandle> v;
    const auto top = m.add_vertex({0, 0, r}), bottom = m.add_vertex({0, 0, -r});
    for (int a = 1; a < rings; ++a)
        for (int b = 0; b < segments; ++b) {
            const double th = std::numbers::pi * a / rings, ph = 2 * std::numbers::pi * b / segments;
            v.push_back(
                m.add_vertex({r * std::sin(th) * std::cos(ph), r * std::sin(th) * std::sin(ph), r * std::cos(th)}));
        }
    auto at = [&](int a, int b) { return v[static_cast<std::size_t>((a - 1) * segments + (b % segments))]; };
    for (int b = 0; b < segments; ++b) {
        m.add_face(top, at(1, b), at(1, b + 1));
        m.add_face(bottom, at(rings - 1, b + 1), at(rings - 1, b));
        for (int a = 1; a + 1 < rings; ++a) {
            m.add_face(at(a, b), at(a + 1, b), at(a + 1, b + 1));
            m.add_face(at(a, b), at(a + 1, b + 1), at(a, b + 1));
        }
    }
    return m;
}

}  // namespace

TEST(Curvature, SphereIsOneOverRadiusEverywhere) {
    const double r = 2.5;
    const TriMesh m = uv_sphere(r, 40, 80);
    const auto k = principal_curvatures(m);
    for (std::size_t i = 0; i < m.n_vertices(); ++i) {
        EXPECT_NEAR(k.kmin[i], 1.0 / r, 0.02 / r) << i;
        EXPECT_NEAR(k.kmax[i], 1.0 / r, 0.02 / r) << i;
    }
}

TEST(Curvature, CylinderHasZeroAndOneOverRadius) {
    const double r = 1.5;
    // The top half of a cylinder along x as a height field seen from +z: z = sqrt(r² − y²).
    const TriMesh m = height_field(41, 1.0, [&](double, double y) { return std::sqrt(r * r - y * y); });
    const auto k = principal_curvatures(m);
    const auto centre = static_cast<std::size_t>(20 * 41 + 20);
    EXPECT_NEAR(k.kmin[centre], 0.0, 0.01);
    EXPECT_NEAR(k.kmax[centre], 1.0 / r, 0.02 / r);
}

TEST(Curvature, SaddleAndConcaveSigns) {
    // z = (x² − y²)/2 has principal curvatures ±1 at the origin.
    const TriMesh saddle = height_field(41, 0.4, [](double x, double y) { return 0.5 * (x * x - y * y); });
    const auto k = principal_curvatures(saddle);
    const auto centre = static_cast<std::size_t>(20 * 41 + 20);
    EXPECT_NEAR(k.kmin[centre], -1.0, 0.03);
    EXPECT_NEAR(k.kmax[centre], 1.0, 0.03);
}

TEST(Curvature, TorusIsConcaveOnItsInnerEquator) {
    // R = 3, r = 1: on the inner equator κ = 1/r = 1 across the tube and cos θ/(R + r cos θ) =
    // −1/2 along it; on the outer equator 1 and 1/4. Orientation comes from the enclosed volume,
    // so the inward-wound copy gives the same signs.
    const double R = 3.0, r = 1.0;
    const int nu = 120, nv = 60;
    for (bool inward : {false, true}) {
        TriMesh m;
        std::vector<TriMesh::VertexHandle> v;
        for (int a = 0; a < nu; ++a)
            for (int b = 0; b < nv; ++b) {
                const double u = 2 * std::numbers::pi * a / nu, t = 2 * std::numbers::pi * b / nv;
                v.push_back(m.add_vertex(
                    {(R + r * std::cos(t)) * std::cos(u), (R + r * std::cos(t)) * std::sin(u), r * std::sin(t)}));
            }
        auto at = [&](int a, int b) { return v[static_cast<std::size_t>((a % nu) * nv + (b % nv))]; };
        for (int a = 0; a < nu; ++a)
            for (int b = 0; b < nv; ++b) {
                if (inward) {
                    m.add_face(at(a, b), at(a, b + 1), at(a + 1, b + 1));
                    m.add_face(at(a, b), at(a + 1, b + 1), at(a + 1, b));
                } else {
                    m.add_face(at(a, b), at(a + 1, b), at(a + 1, b + 1));
                    m.add_face(at(a, b), at(a + 1, b + 1), at(a, b + 1));
                }
            }
        const auto k = principal_curvatures(m);
        const auto outer = static_cast<std::size_t>(0), inner = static_cast<std::size_t>(nv / 2);
        EXPECT_NEAR(k.kmin[inner], -0.5, 0.02) << "inward " << inward;
        EXPECT_NEAR(k.kmax[inner], 1.0, 0.02);
        EXPECT_NEAR(k.kmin[outer], 0.25, 0.02);
        EXPECT_NEAR(k.kmax[outer], 1.0, 0.02);
        EXPECT_LT(normalized_min_curvature(k)[inner], 0.0);
    }
}

TEST(Curvature, AnOpenPieceFarFromTheOriginKeepsItsSigns) {
    // The convex half-cylinder of CylinderHasZeroAndOneOverRadius, 100 units below the origin:
    // its cone volumes about the origin are negative, about its own centroid positive.
    const double r = 1.5;
    TriMesh m = height_field(41, 1.0, [&](double, double y) { return std::sqrt(r * r - y * y); });
    for (const auto v : m.vertices()) m.set_point(v, m.point(v) + OpenMesh::Vec3d(0, 0, -100));
    EXPECT_EQ(surface_orientation(m), 1.0);
    const auto k = principal_curvatures(m);
    const auto centre = static_cast<std::size_t>(20 * 41 + 20);
    EXPECT_NEAR(k.kmin[centre], 0.0, 0.01);
    EXPECT_NEAR(k.kmax[centre], 1.0 / r, 0.02 / r);
    // A part passes its mesh's orientation: told the faces face inwards, the signs flip.
    const auto inward = principal_curvatures(m, -1.0);
    EXPECT_NEAR(inward.kmin[centre], -1.0 / r, 0.02 / r);
}

TEST(Curvature, RankCertificateNeverContradictsTheSvd) {
    // Triangular factors of U diag(σ) Vᵀ with condition numbers from 1 to 1e13, clustered about
    // the test's limit of 1e9: where the certificate says full rank the SVD passes the test, and
    // it says so for every well-conditioned one (the fits it saves the SVD on).
    std::mt19937 rng(3);
    std::normal_distribution<double> normal;
    std::uniform_real_distribution<double> exponent(0.0, 13.0), near(8.0, 10.0);
    int certified = 0, well_conditioned = 0;
    for (int trial = 0; trial < 4000; ++trial) {
        Eigen::Matrix<double, 5, 5> M;
        for (int i = 0; i < 25; ++i) M(i / 5, i % 5) = normal(rng);
        const Eigen::HouseholderQR<Eigen::Matrix<double, 5, 5>> qu(M);
        for (int i = 0; i < 25; ++i) M(i / 5, i % 5) = normal(rng);
        const Eigen::HouseholderQR<Eigen::Matrix<double, 5, 5>> qv(M);
        const double kappa = std::pow(10.0, trial % 2 ? exponent(rng) : near(rng));
        Eigen::Matrix<double, 5, 1> sigma;
        for (int i = 0; i < 5; ++i) sigma(i) = std::pow(kappa, -i / 4.0);
        const Eigen::Matrix<double, 5, 5> A = Eigen::Matrix<double, 5, 5>(qu.householderQ()) * sigma.asDiagonal() *
                                              Eigen::Matrix<double, 5, 5>(qv.householderQ()).transpose();
        const Eigen::HouseholderQR<Eigen::Matrix<double, 5, 5>> qr(A);
        const Eigen::Matrix<double, 5, 5> R = qr.matrixQR().triangularView<Eigen::Upper>();
        const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd{R});  // dynamic: GCC 12 misreads the fixed one
        const bool passes = svd.singularValues()(4) >= detail::kRankTolerance * svd.singularValues()(0);
        if (detail::clearly_full_rank(R)) {
            ++certified;
            EXPECT_TRUE(passes) << "condition " << kappa;
        }
        if (kappa < 1e7) {
            ++well_conditioned;
            EXPECT_TRUE(detail::clearly_full_rank(R)) << "condition " << kappa;
        }
    }
    EXPECT_GT(certified, 1000);
    EXPECT_GT(well_conditioned, 1000);
}

// The same surface more finely tessellated: a bump's mesh and its midpoint subdivision (the same
// piecewise flat surface). Fitted over the 2-ring, the fine mesh's curvature at the original
// vertices is that of a patch a quarter the size and far from the coarse one's; fitted over a
// radius as large as the coarse 2-ring, it is close to it.
TEST(Curvature, AFinerTessellationFitsTheSamePatchOverARadius) {
    const double h = 1.0;
    const int n = 13;
    const TriMesh coarse = height_field(n, h, [](double x, double y) { return 0.4 * std::exp(-2 * (x * x + y * y)); });
    const TriMesh fine = test::midpoint_subdivision(test::midpoint_subdivision(coarse));
    const double ring = 2 * (2 * h / (n - 1));  // the coarse 2-ring's reach
    const auto a = principal_curvatures(coarse, 1.0);
    const auto ring_fit = principal_curvatures(fine, 1.0);
    const auto radius_fit = principal_curvatures(fine, 1.0, ring * 1.01);
    double off_ring = 0, off_radius = 0, scale = 0;
    std::size_t count = 0;
    for (int j = 2; j < n - 2; ++j)
        for (int i = 2; i < n - 2; ++i) {  // away from the border
            const auto v = static_cast<std::size_t>(j * n + i);
            off_ring += std::abs(ring_fit.kmin[v] - a.kmin[v]);
            off_radius += std::abs(radius_fit.kmin[v] - a.kmin[v]);
            scale += std::abs(a.kmin[v]);
            ++count;
        }
    ASSERT_GT(scale / static_cast<double>(count), 0.1);
    EXPECT_LT(off_radius, 0.25 * scale) << "over the radius, the fine mesh's curvature is the coarse one's";
    EXPECT_GT(off_ring, 2 * off_radius) << "over the 2-ring, it is not";
    // The fine mesh's edges are a quarter of the coarse ones, an eighth of the radius: the fits are
    // shared among the vertices within 3/16 of the radius (a quarter of them fit), not one per vertex.
    EXPECT_EQ(ring_fit.fits, fine.n_vertices());
    EXPECT_LT(radius_fit.fits, fine.n_vertices() / 3);
    EXPECT_GT(radius_fit.fits, coarse.n_vertices());
}

// Far finer than the radius (the bump subdivided three times: edges an eighth of the coarse ones,
// a sixteenth of the radius), the shared patches hold about nine vertices and their fits run over
// the patches' centres: the curvature is still the coarse mesh's, from far fewer rows than the
// disc's vertices.
TEST(Curvature, AFarFinerTessellationFitsOverThePatchCentres) {
    const double h = 1.0;
    const int n = 13;
    const TriMesh coarse = height_field(n, h, [](double x, double y) { return 0.4 * std::exp(-2 * (x * x + y * y)); });
    const TriMesh fine = test::midpoint_subdivision(test::midpoint_subdivision(test::midpoint_subdivision(coarse)));
    const double ring = 2 * (2 * h / (n - 1));
    const auto a = principal_curvatures(coarse, 1.0);
    const auto b = principal_curvatures(fine, 1.0, ring * 1.01);
    double off = 0, scale = 0;
    for (int j = 2; j < n - 2; ++j)
        for (int i = 2; i < n - 2; ++i) {
            const auto v = static_cast<std::size_t>(j * n + i);
            off += std::abs(b.kmin[v] - a.kmin[v]) + std::abs(b.kmax[v] - a.kmax[v]);
            scale += std::abs(a.kmin[v]) + std::abs(a.kmax[v]);
        }
    EXPECT_LT(off, 0.2 * scale);
    EXPECT_GT(b.patch_fits, b.fits / 2) << "most fits run over the patch centres";
    EXPECT_LT(b.fits, fine.n_vertices() / 6);
}

// A sphere tessellated far finer than the radius: every fit over the patch centres gives 1/r.
TEST(Curvature, ASphereFitsOneOverRadiusOverThePatchCentres) {
    const double r = 1.0;
    const TriMesh m = uv_sphere(r, 200, 400);
    const auto k = principal_curvatures(m, 1.0, 0.25);
    ASSERT_GT(k.patch_fits, 0u);
    std::size_t checked = 0;
    for (const auto v : m.vertices()) {
        const auto p = m.point(v);
        if (std::abs(p[2]) > 0.9 * r) continue;  // the poles' fans
        EXPECT_NEAR(k.kmin[static_cast<std::size_t>(v.idx())], 1.0 / r, 0.03 / r);
        EXPECT_NEAR(k.kmax[static_cast<std::size_t>(v.idx())], 1.0 / r, 0.03 / r);
        ++checked;
    }
    EXPECT_GT(checked, 50000u);
}
