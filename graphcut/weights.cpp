#include "graphcut/weights.hpp"

#include "core/errors.hpp"

#include <fmt/format.h>
#include <tbb/parallel_for.h>
#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <numbers>
#include <numeric>
#include <set>

namespace skelseg {
namespace {

using Vec = Eigen::Vector3d;

Vec point_of(const TriMesh& m, OpenMesh::VertexHandle v) {
    const auto& p = m.point(v);
    return {p[0], p[1], p[2]};
}

// Unit normal of a face; zero for a degenerate face.
Vec face_normal(const TriMesh& m, OpenMesh::FaceHandle f) {
    auto h = m.halfedge_handle(f);
    const Vec a = point_of(m, m.from_vertex_handle(h)), b = point_of(m, m.to_vertex_handle(h));
    const Vec c = point_of(m, m.to_vertex_handle(m.next_halfedge_handle(h)));
    const Vec n = (b - a).cross(c - a);
    const double len = n.norm();
    return len > 0 ? Vec(n / len) : Vec::Zero();
}

// Interior angle of face f at vertex v (0 for a degenerate corner).
double corner_angle(const TriMesh& m, OpenMesh::HalfedgeHandle into_v) {
    const auto v = m.to_vertex_handle(into_v);
    const auto a = m.from_vertex_handle(into_v);
    const auto b = m.to_vertex_handle(m.next_halfedge_handle(into_v));
    const Vec x = point_of(m, a) - point_of(m, v), y = point_of(m, b) - point_of(m, v);
    const double nx = x.norm(), ny = y.norm();
    if (nx == 0 || ny == 0) return 0.0;
    return std::atan2(x.cross(y).norm(), x.dot(y));
}

// A copy of the mesh scaled to a unit bounding-box diagonal.
TriMesh normalized(const TriMesh& mesh) {
    TriMesh m = mesh;
    std::vector<Vec> pts;
    pts.reserve(m.n_vertices());
    for (auto v : m.vertices()) pts.push_back(point_of(m, v));
    const double d = bounding_box(pts).diagonal();
    if (d > 0)
        for (auto v : m.vertices()) m.set_point(v, m.point(v) / d);
    return m;
}

}  // namespace

const char* to_string(EdgeWeight w) {
    switch (w) {
        case EdgeWeight::M:
            return "M";
        case EdgeWeight::RM:
            return "RM";
        case EdgeWeight::KL:
            return "KL";
        case EdgeWeight::RKL:
            return "RKL";
        case EdgeWeight::LT:
            return "LT";
        case EdgeWeight::RLT:
            return "RLT";
    }
    return "?";
}

const std::vector<EdgeWeight>& all_edge_weights() {
    static const std::vector<EdgeWeight> all = {EdgeWeight::M,   EdgeWeight::RM, EdgeWeight::KL,
                                                EdgeWeight::RKL, EdgeWeight::LT, EdgeWeight::RLT};
    return all;
}

EdgeWeight edge_weight_from_string(const std::string& name) {
    for (EdgeWeight w : all_edge_weights())
        if (name == to_string(w)) return w;
    throw InputError(fmt::format("unknown edge weight '{}' (known: M, RM, KL, RKL, LT, RLT)", name));
}

std::vector<std::pair<std::string, EdgeWeight>> edge_weight_names() {
    std::vector<std::pair<std::string, EdgeWeight>> names;
    for (EdgeWeight w : all_edge_weights()) names.emplace_back(to_string(w), w);
    return names;
}

const OptionKeys<WeightOptions>& weight_keys() {
    using O = WeightOptions;
    static const auto keys =
        OptionKeys<O>()
            .text("weights.melax_symmetry", &O::melax_symmetry, {"min", "max", "mean"},
                  "Melax's directed cost to an edge weight: min (the paper's), max or mean of both directions")
            .number("weights.epsilon", &O::epsilon, 0.0, 1.0, "reciprocals are 1/(w + epsilon * mean(w))")
            .number("weights.lambda", &O::lambda, 0.0, 1.0, "Lindstrom-Turk: lambda * f_V + (1 - lambda) * L^2 * f_B");
    return keys;
}

ConfigSchema weight_schema() {
    return weight_keys().schema();
}
void WeightOptions::validate() const {
    weight_keys().validate(*this);
}
WeightOptions weight_options(const Config& c) {
    return weight_keys().read(c);
}

namespace {

// Melax's cost of collapsing u into v, the faces' unit normals from `normal(face)`.
template <class Normal>
double melax_cost_by(const TriMesh& m, OpenMesh::HalfedgeHandle uv, const Normal& normal) {
    const auto u = m.from_vertex_handle(uv);
    const double length = (point_of(m, m.to_vertex_handle(uv)) - point_of(m, u)).norm();
    // Faces on the edge (one on a boundary edge).
    std::array<Vec, 2> edge_normals;
    std::size_t sides = 0;
    for (auto h : {uv, m.opposite_halfedge_handle(uv)})
        if (!m.is_boundary(h)) edge_normals[sides++] = normal(m.face_handle(h));
    double curvature = 0.0;
    for (auto f : m.vf_range(u)) {
        const auto& nf = normal(f);
        double best = 1.0;
        for (std::size_t s = 0; s < sides; ++s) best = std::min(best, (1.0 - nf.dot(edge_normals[s])) / 2.0);
        curvature = std::max(curvature, best);
    }
    return length * curvature;
}

}  // namespace

double melax_cost(const TriMesh& m, OpenMesh::HalfedgeHandle uv) {
    return melax_cost_by(m, uv, [&](OpenMesh::FaceHandle f) { return face_normal(m, f); });
}

// Σ over the interior edges at v of length × signed dihedral angle (convex positive): four times
// the integral of the mean curvature over v's third of its faces.
double edge_bending(const TriMesh& m, OpenMesh::VertexHandle v) {
    double h = 0.0;
    for (auto out : m.voh_range(v)) {
        if (m.is_boundary(m.edge_handle(out))) continue;
        const auto f1 = m.face_handle(out), f2 = m.face_handle(m.opposite_halfedge_handle(out));
        const Vec n1 = face_normal(m, f1), n2 = face_normal(m, f2);
        if (n1.isZero() || n2.isZero()) continue;
        double beta = std::atan2(n1.cross(n2).norm(), n1.dot(n2));
        // Convex (positive) when the far corner of f2 lies below f1's plane.
        const auto far2 = m.to_vertex_handle(m.next_halfedge_handle(m.opposite_halfedge_handle(out)));
        if ((point_of(m, far2) - point_of(m, v)).dot(n1) > 0) beta = -beta;
        h += (point_of(m, m.to_vertex_handle(out)) - point_of(m, v)).norm() * beta;
    }
    return h;
}

std::vector<double> kim_levin_curvature(const TriMesh& m) {
    std::vector<double> c(m.n_vertices(), 0.0);
    tbb::parallel_for(std::size_t{0}, m.n_vertices(), [&](std::size_t i) {
        const OpenMesh::VertexHandle v(static_cast<int>(i));
        double area = 0.0, angles = 0.0;
        for (auto f : m.vf_range(v)) area += face_area(m, f);
        for (auto into : m.vih_range(v))
            if (!m.is_boundary(into)) angles += corner_angle(m, into);
        const double h = edge_bending(m, v);
        const double a3 = area / 3.0;
        if (!(a3 > 0)) return;
        const double full = m.is_boundary(v) ? std::numbers::pi : 2 * std::numbers::pi;
        const double K = (full - angles) / a3;
        const double H = 0.25 * h / a3;
        const double value = K >= 0 ? 2 * std::fabs(H) : 2 * std::sqrt(H * H - K);
        c[i] = std::isfinite(value) ? value : 0.0;
    });
    return c;
}

double lindstrom_turk_cost(const TriMesh& m, OpenMesh::EdgeHandle e, double lambda) {
    const auto h = m.halfedge_handle(e, 0);
    const auto a = m.from_vertex_handle(h), b = m.to_vertex_handle(h);
    // Triangles around either end (each once), and the boundary edges among them.
    std::set<int> faces;
    for (auto v : {a, b})
        for (auto f : m.vf_range(v)) faces.insert(f.idx());
    // Volume: f_V(v) = (1/36) Σ_t (n_t·v − n_t·p_t)², n_t = (p1 − p0) × (p2 − p0).
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    Vec g = Vec::Zero();
    double k = 0.0;
    for (int fi : faces) {
        const OpenMesh::FaceHandle f(fi);
        auto fh = m.halfedge_handle(f);
        const Vec p0 = point_of(m, m.from_vertex_handle(fh)), p1 = point_of(m, m.to_vertex_handle(fh));
        const Vec p2 = point_of(m, m.to_vertex_handle(m.next_halfedge_handle(fh)));
        const Vec n = (p1 - p0).cross(p2 - p0);
        const double d = n.dot(p0);
        H += n * n.transpose() / 36.0;
        g += n * d / 36.0;
        k += d * d / 36.0;
    }
    // Boundary: f_B(v) = Σ_boundary edges (p, q) |(q − p) × (v − p)|² / 4 (squared swept area).
    Eigen::Matrix3d HB = Eigen::Matrix3d::Zero();
    Vec gB = Vec::Zero();
    double kB = 0.0;
    for (auto v : {a, b})
        for (auto out : m.voh_range(v)) {
            if (!m.is_boundary(m.edge_handle(out))) continue;
            const Vec p = point_of(m, m.from_vertex_handle(out)), q = point_of(m, m.to_vertex_handle(out));
            Eigen::Matrix3d X;  // X·w = (q − p) × w
            const Vec s = q - p;
            X << 0, -s.z(), s.y(), s.z(), 0, -s.x(), -s.y(), s.x(), 0;
            // |X(v − p)|² / 4 = (vᵀXᵀXv − 2 pᵀXᵀXv + pᵀXᵀXp) / 4
            const Eigen::Matrix3d XtX = X.transpose() * X / 4.0;
            HB += XtX;
            gB += XtX * p;
            kB += p.dot(XtX * p);
        }
    const double L2 = (point_of(m, b) - point_of(m, a)).squaredNorm();
    const Eigen::Matrix3d A = lambda * H + (1 - lambda) * L2 * HB;
    const Vec rhs = lambda * g + (1 - lambda) * L2 * gB;
    // The minimiser closest to the midpoint: v = m + A⁺(rhs − A·m), singular values below 1e-9 of
    // the largest dropped (flat or collinear stars have no unique placement).
    const Vec mid = (point_of(m, a) + point_of(m, b)) / 2.0;
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Vec& sv = svd.singularValues();
    Vec step = Vec::Zero();
    if (sv[0] > 0) {
        const Vec r = svd.matrixU().transpose() * (rhs - A * mid);
        Vec y = Vec::Zero();
        for (int i = 0; i < 3; ++i)
            if (sv[i] > 1e-9 * sv[0]) y[i] = r[i] / sv[i];
        step = svd.matrixV() * y;
    }
    const Vec v = mid + step;
    const double fV = v.dot(H * v) - 2 * g.dot(v) + k;
    const double fB = v.dot(HB * v) - 2 * gB.dot(v) + kB;
    const double cost = lambda * std::max(fV, 0.0) + (1 - lambda) * L2 * std::max(fB, 0.0);
    return std::isfinite(cost) ? cost : 0.0;
}

std::vector<double> edge_weights(const TriMesh& mesh, EdgeWeight which, const WeightOptions& o) {
    o.validate();
    const TriMesh m = normalized(mesh);
    std::vector<double> w(m.n_edges(), 0.0);
    switch (which) {
        case EdgeWeight::M:
        case EdgeWeight::RM: {
            // Each face's normal once (melax_cost would recompute it for every edge around it).
            std::vector<Vec> normals(m.n_faces());
            tbb::parallel_for(std::size_t{0}, m.n_faces(), [&](std::size_t f) {
                normals[f] = face_normal(m, OpenMesh::FaceHandle(static_cast<int>(f)));
            });
            const auto normal = [&](OpenMesh::FaceHandle f) -> const Vec& {
                return normals[static_cast<std::size_t>(f.idx())];
            };
            tbb::parallel_for(std::size_t{0}, m.n_edges(), [&](std::size_t i) {
                const OpenMesh::EdgeHandle e(static_cast<int>(i));
                const double uv = melax_cost_by(m, m.halfedge_handle(e, 0), normal);
                const double vu = melax_cost_by(m, m.halfedge_handle(e, 1), normal);
                w[i] = o.melax_symmetry == "max"    ? std::max(uv, vu)
                       : o.melax_symmetry == "mean" ? (uv + vu) / 2
                                                    : std::min(uv, vu);
            });
            break;
        }
        case EdgeWeight::KL:
        case EdgeWeight::RKL: {
            const auto c = kim_levin_curvature(m);
            for (auto e : m.edges()) {
                const auto h = m.halfedge_handle(e, 0);
                const auto a = m.from_vertex_handle(h), b = m.to_vertex_handle(h);
                w[static_cast<std::size_t>(e.idx())] =
                    (point_of(m, a) - point_of(m, b)).norm() *
                    (c[static_cast<std::size_t>(a.idx())] + c[static_cast<std::size_t>(b.idx())]) / 2.0;
            }
            break;
        }
        case EdgeWeight::LT:
        case EdgeWeight::RLT:
            tbb::parallel_for(std::size_t{0}, m.n_edges(), [&](std::size_t i) {
                w[i] = lindstrom_turk_cost(m, OpenMesh::EdgeHandle(static_cast<int>(i)), o.lambda);
            });
            break;
    }
    for (double& x : w)
        if (!std::isfinite(x) || x < 0) x = 0.0;
    if (which == EdgeWeight::RM || which == EdgeWeight::RKL || which == EdgeWeight::RLT) {
        const double mean = w.empty() ? 0.0 : std::accumulate(w.begin(), w.end(), 0.0) / static_cast<double>(w.size());
        double eps = o.epsilon * (mean > 0 ? mean : 1.0);
        eps = std::max(eps, 1e-300);  // 1/eps stays finite
        for (double& x : w) x = 1.0 / (x + eps);
    }
    return w;
}

}  // namespace skelseg
