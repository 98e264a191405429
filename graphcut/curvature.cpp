#include "graphcut/curvature.hpp"
#include "graphcut/detail/curvature.hpp"

#include "core/point_index.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <optional>
#include <tuple>
#include <utility>
#include <vector>

namespace skelseg {
namespace {

Eigen::Vector3d vec(const OpenMesh::Vec3d& p) {
    return {p[0], p[1], p[2]};
}

bool lexicographic_less(const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
    return std::lexicographical_compare(p.data(), p.data() + 3, q.data(), q.data() + 3);
}

// Vertex a before vertex b in the order of their positions (x, then y, then z; the index only
// between coincident vertices). What follows from it does not depend on the file's order.
bool positioned_before(const TriMesh& mesh, int a, int b) {
    const auto& p = mesh.point(mesh.vertex_handle(static_cast<unsigned>(a)));
    const auto& q = mesh.point(mesh.vertex_handle(static_cast<unsigned>(b)));
    for (int c = 0; c < 3; ++c)
        if (p[c] != q[c]) return p[c] < q[c];
    return a < b;
}

// A face's corners turned so that the first lies lowest in position order (the orientation
// kept), so that the face's sums do not depend on which corner the file wrote first.
std::array<Eigen::Vector3d, 3> corners(const TriMesh& mesh, TriMesh::FaceHandle f) {
    auto it = mesh.cfv_iter(f);
    std::array<Eigen::Vector3d, 3> c = {vec(mesh.point(*it)), vec(mesh.point(*++it)), vec(mesh.point(*++it))};
    const auto first = std::min_element(c.begin(), c.end(), lexicographic_less);
    std::rotate(c.begin(), first, c.end());
    return c;
}

}  // namespace

double surface_orientation(const TriMesh& mesh) {
    Eigen::Vector3d o = Eigen::Vector3d::Zero();
    double area = 0.0;
    for (const auto f : mesh.faces()) {
        auto it = mesh.cfv_iter(f);
        const Eigen::Vector3d a = vec(mesh.point(*it)), b = vec(mesh.point(*++it)), c = vec(mesh.point(*++it));
        const double w = 0.5 * (b - a).cross(c - a).norm();
        o += w * (a + b + c) / 3.0;
        area += w;
    }
    if (area > 0.0) o /= area;
    double v = 0.0;
    for (const auto f : mesh.faces()) {
        auto it = mesh.cfv_iter(f);
        const Eigen::Vector3d a = vec(mesh.point(*it)) - o, b = vec(mesh.point(*++it)) - o,
                              c = vec(mesh.point(*++it)) - o;
        v += a.dot(b.cross(c));
    }
    return v < 0.0 ? -1.0 : 1.0;
}

namespace {

// The area-weighted normal at vh, oriented by sign; zero where its faces have no area. The
// faces' terms are summed in an order of their own, not the circulation's (which the file sets).
Eigen::Vector3d vertex_normal(const TriMesh& mesh, TriMesh::VertexHandle vh, double sign) {
    std::vector<Eigen::Vector3d> terms;
    for (const auto f : mesh.vf_range(vh)) {
        const auto [a, b, c] = corners(mesh, f);
        terms.push_back((b - a).cross(c - a));  // twice the area times the unit normal
    }
    std::sort(terms.begin(), terms.end(), lexicographic_less);
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    for (const auto& t : terms) normal += t;
    return normal.norm() == 0.0 ? normal : Eigen::Vector3d(sign * normal.normalized());
}

// The 2-ring of vh without vh, unique, in no particular order, each vertex marked in `seen`.
void marked_two_ring(const TriMesh& mesh, TriMesh::VertexHandle vh, std::vector<int>& ring,
                     std::vector<std::uint8_t>& seen) {
    ring.clear();
    seen[static_cast<std::size_t>(vh.idx())] = 1;
    auto add = [&](int q) {
        if (seen[static_cast<std::size_t>(q)]) return;
        seen[static_cast<std::size_t>(q)] = 1;
        ring.push_back(q);
    };
    for (const auto u : mesh.vv_range(vh)) {
        add(u.idx());
        for (const auto w : mesh.vv_range(u)) add(w.idx());
    }
}

// The 2-ring of vh and every vertex within `radius` of it reached through such vertices (none for
// radius ≤ 0), without vh, sorted and unique. `seen` is all zero on entry and on return (a
// thread's buffer, one flag per vertex).
void neighbourhood(const TriMesh& mesh, TriMesh::VertexHandle vh, double radius, std::vector<int>& ring,
                   std::vector<std::uint8_t>& seen) {
    marked_two_ring(mesh, vh, ring, seen);
    if (radius > 0.0) {
        const auto p = mesh.point(vh);
        const double r2 = radius * radius;
        std::vector<int> queue;
        for (int q : ring)
            if ((mesh.point(mesh.vertex_handle(static_cast<unsigned>(q))) - p).sqrnorm() <= r2) queue.push_back(q);
        for (std::size_t i = 0; i < queue.size(); ++i)
            for (const auto u : mesh.vv_range(mesh.vertex_handle(static_cast<unsigned>(queue[i])))) {
                const auto ui = static_cast<std::size_t>(u.idx());
                if (seen[ui] || (mesh.point(u) - p).sqrnorm() > r2) continue;
                seen[ui] = 1;
                ring.push_back(u.idx());
                queue.push_back(u.idx());
            }
    }
    seen[static_cast<std::size_t>(vh.idx())] = 0;
    for (int q : ring) seen[static_cast<std::size_t>(q)] = 0;
    std::sort(ring.begin(), ring.end(), [&](int a, int b) { return positioned_before(mesh, a, b); });
}

// A fit over a radius varies over distances of the radius, not of the edges: where the mesh is
// finer than kCentreSpacing radii, a vertex that near an earlier fit's centre (with its normal
// within 45 degrees) takes that fit instead of one of its own. The cost is then set by the
// surface's area in fits, not by its vertices. 3/16 of the radius (3/8 voxel at contour.radius 2)
// lies below the dev split's edges (10th to 90th percentile 0.92–1.69 voxels), so its meshes fit
// at nearly every vertex (1 − RI the same to the third digit; a quarter of the radius moved one
// vase by 0.22), while on armadillo_15k subdivided 64 times the whole segmentation takes 20 s
// instead of 82.
constexpr double kCentreSpacing = 0.1875;
constexpr double kCentreNormalCos = 0.7071;

// The fit centres chosen so far.
class CentreGrid {
public:
    CentreGrid(const TriMesh& mesh, const std::vector<Eigen::Vector3d>& normals, double spacing)
        : mesh_(mesh), normals_(normals), spacing_(spacing) {}

    void insert(std::size_t i) { centres_.add(point(i), static_cast<int>(i)); }

    // The nearest centre within spacing whose normal agrees with vertex i's (the lower in position
    // order on a tie), or −1.
    int nearest(std::size_t i) const {
        const Eigen::Vector3d p = point(i);
        int best = -1;
        double bd = spacing_;
        centres_.for_each_within(p, spacing_, [&](int q, const Eigen::Vector3d& at) {
            if (normals_[static_cast<std::size_t>(q)].dot(normals_[i]) < kCentreNormalCos) return;
            const double d = (at - p).norm();
            if (d < bd || (d == bd && best >= 0 && positioned_before(mesh_, q, best))) {
                best = q;
                bd = d;
            }
        });
        return best;
    }

    // Whether some centre lies within spacing with its normal agreeing with vertex i's: where
    // nearest(i) would not be −1.
    bool any_near(std::size_t i) const {
        const Eigen::Vector3d p = point(i);
        return centres_.any_within(p, spacing_, [&](int q, const Eigen::Vector3d& at) {
            return normals_[static_cast<std::size_t>(q)].dot(normals_[i]) >= kCentreNormalCos &&
                   (at - p).norm() < spacing_;
        });
    }

private:
    Eigen::Vector3d point(std::size_t i) const {
        return vec(mesh_.point(mesh_.vertex_handle(static_cast<unsigned>(i))));
    }
    const TriMesh& mesh_;
    const std::vector<Eigen::Vector3d>& normals_;
    double spacing_;
    PointIndex<int> centres_;
};

// Per vertex, the vertex whose fit it takes: itself (a centre), or the nearest centre within
// `spacing` whose normal agrees with its own, centres chosen greedily in position order (the
// first vertex of a patch is its centre). 0 spacing: every vertex is a centre.
std::vector<int> fit_centres(const TriMesh& mesh, const std::vector<Eigen::Vector3d>& normals, double spacing,
                             std::vector<std::uint8_t>& is_centre) {
    const std::size_t n = mesh.n_vertices();
    std::vector<int> centre(n);
    for (std::size_t i = 0; i < n; ++i) centre[i] = static_cast<int>(i);
    is_centre.assign(n, 0);
    for (std::size_t i = 0; i < n; ++i) is_centre[i] = normals[i].norm() > 0.0;
    if (!(spacing > 0.0)) return centre;
    CentreGrid grid(mesh, normals, spacing);
    is_centre.assign(n, 0);
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return positioned_before(mesh, a, b); });
    for (const int v : order) {
        const auto i = static_cast<std::size_t>(v);
        if (normals[i].norm() == 0.0 || grid.any_near(i)) continue;
        is_centre[i] = 1;
        grid.insert(i);
    }
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
        if (!is_centre[i] && normals[i].norm() > 0.0) centre[i] = grid.nearest(i);
    });
    return centre;
}

// Where the mesh is far finer than the radius, a fit over every vertex within it gains nothing
// over one across the fit centres within it (spread 3/16 of the radius apart, the surface sampled
// evenly whatever its tessellation) but costs the vertices of the whole disc: a centre whose patch
// holds this many vertices or more (its disc about (16/3)² ≈ 28 patches, some 230 vertices) fits
// over the centres reached through the patches' adjacency within the radius. On the dev split's
// meshes no patch is that large (their edges are 0.9–1.7 voxels, the radius 2 voxels, the spacing
// 3/8 voxel: nearly every vertex is its own centre), so they fit as before.
constexpr int kDensePatch = 8;

// The fit centres' adjacency where some patch holds kDensePatch vertices or more (none is built
// otherwise): per centre, the other centres whose patches share an edge with its patch, sorted.
struct PatchGraph {
    std::vector<std::size_t> first;  // per vertex, into `next`; first[i] == first[i + 1] where none
    std::vector<int> next;
    std::vector<std::uint8_t> dense;  // per vertex: a centre that fits over the centres
};

// Per vertex, whether it is a centre whose patch holds kDensePatch vertices or more.
std::vector<std::uint8_t> dense_centres(const std::vector<int>& centre, const std::vector<std::uint8_t>& is_centre) {
    const std::size_t n = centre.size();
    std::vector<int> members(n, 0);
    for (std::size_t i = 0; i < n; ++i)
        if (is_centre[static_cast<std::size_t>(centre[i])]) ++members[static_cast<std::size_t>(centre[i])];
    std::vector<std::uint8_t> dense(n, 0);
    for (std::size_t i = 0; i < n; ++i) dense[i] = is_centre[i] && members[i] >= kDensePatch;
    return dense;
}

// Centre c's neighbouring centres, sorted and unique: those of the vertices around its patch
// (patch[from, to)).
std::vector<int> patch_links(const TriMesh& mesh, const std::vector<int>& centre,
                             const std::vector<std::uint8_t>& is_centre, const std::vector<int>& patch,
                             std::size_t from, std::size_t to, int c) {
    std::vector<int> out;
    for (std::size_t k = from; k < to; ++k)
        for (const auto u : mesh.vv_range(mesh.vertex_handle(static_cast<unsigned>(patch[k])))) {
            const int cu = centre[static_cast<std::size_t>(u.idx())];
            if (cu != c && is_centre[static_cast<std::size_t>(cu)]) out.push_back(cu);
        }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

PatchGraph patch_graph(const TriMesh& mesh, const std::vector<int>& centre,
                       const std::vector<std::uint8_t>& is_centre) {
    const std::size_t n = centre.size();
    PatchGraph g;
    g.dense = dense_centres(centre, is_centre);
    g.first.assign(n + 1, 0);
    if (std::find(g.dense.begin(), g.dense.end(), 1) == g.dense.end()) return g;
    // Every patch's vertices in one array (a counting sort by centre), then each centre's links
    // on the threads.
    std::vector<std::size_t> start(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i) ++start[static_cast<std::size_t>(centre[i]) + 1];
    for (std::size_t i = 0; i < n; ++i) start[i + 1] += start[i];
    std::vector<int> patch(n);
    std::vector<std::size_t> at(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) patch[at[static_cast<std::size_t>(centre[i])]++] = static_cast<int>(i);
    std::vector<std::vector<int>> links(n);
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t c) {
        if (is_centre[c])
            links[c] = patch_links(mesh, centre, is_centre, patch, start[c], start[c + 1], static_cast<int>(c));
    });
    for (std::size_t c = 0; c < n; ++c) g.first[c + 1] = g.first[c] + links[c].size();
    g.next.reserve(g.first[n]);
    for (auto& l : links) g.next.insert(g.next.end(), l.begin(), l.end());
    return g;
}

// The centres within `radius` of centre vh reached through such centres' patches, without vh,
// sorted: the dense counterpart of `neighbourhood` (the same `seen` contract).
void patch_neighbourhood(const TriMesh& mesh, const PatchGraph& g, TriMesh::VertexHandle vh, double radius,
                         std::vector<int>& ring, std::vector<std::uint8_t>& seen) {
    ring.clear();
    const auto p = mesh.point(vh);
    const double r2 = radius * radius;
    const auto start = static_cast<std::size_t>(vh.idx());
    seen[start] = 1;
    std::vector<std::size_t> queue{start};
    for (std::size_t i = 0; i < queue.size(); ++i)
        for (std::size_t k = g.first[queue[i]]; k < g.first[queue[i] + 1]; ++k) {
            const auto c = static_cast<std::size_t>(g.next[k]);
            if (seen[c] || (mesh.point(mesh.vertex_handle(static_cast<unsigned>(c))) - p).sqrnorm() > r2) continue;
            seen[c] = 1;
            ring.push_back(static_cast<int>(c));
            queue.push_back(c);
        }
    seen[start] = 0;
    for (int q : ring) seen[static_cast<std::size_t>(q)] = 0;
    std::sort(ring.begin(), ring.end(), [&](int a, int b) { return positioned_before(mesh, a, b); });
}

// Every vertex that is no centre takes its centre's curvatures (and whether it had a fit); counts
// the fits made.
void share_fits(const std::vector<int>& centre, const PatchGraph& patches, PrincipalCurvatures& k,
                std::vector<std::uint8_t>& fitted) {
    for (std::size_t i = 0; i < centre.size(); ++i) {
        const auto c = static_cast<std::size_t>(centre[i]);
        if (c == i) {
            k.fits += fitted[i];
            k.patch_fits += fitted[i] && patches.dense[i];
            continue;
        }
        k.kmin[i] = k.kmin[c];
        k.kmax[i] = k.kmax[c];
        fitted[i] = fitted[c];
    }
}

// GCC 12 flags the fixed-size SVD's last singular value as maybe uninitialized: Eigen fills all
// five in compute() through a loop it cannot follow.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

// A thread's buffers for the fits: the ring's rows and their QR, reused from vertex to vertex.
struct FitScratch {
    Eigen::Matrix<double, Eigen::Dynamic, 5> A;
    Eigen::VectorXd h;
    Eigen::HouseholderQR<Eigen::Matrix<double, Eigen::Dynamic, 5>> qr;
};

// Least-squares quadric h(x, y) over the ring in the tangent frame at p, scaled by the ring's
// mean distance; the principal curvatures (min, max) from its fundamental forms, or nullopt
// where the fit is degenerate. The ring's n × 5 system is reduced by QR to R (5 × 5), whose
// singular values are the system's: the rank test and the solve run on R.
std::optional<std::pair<double, double>> fit_curvatures(const TriMesh& mesh, const Eigen::Vector3d& p,
                                                        const Eigen::Vector3d& normal, const std::vector<int>& ring,
                                                        FitScratch& s) {
    auto point = [&](int q) { return vec(mesh.point(mesh.vertex_handle(static_cast<unsigned>(q)))); };
    const Eigen::Vector3d helper = std::abs(normal.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d t1 = normal.cross(helper).normalized(), t2 = normal.cross(t1);
    double scale = 0.0;
    for (int q : ring) scale += (point(q) - p).norm();
    scale /= static_cast<double>(ring.size());
    if (scale == 0.0) return std::nullopt;
    const auto n = static_cast<Eigen::Index>(ring.size());
    s.A.resize(n, 5);
    s.h.resize(n);
    for (Eigen::Index j = 0; j < n; ++j) {
        const Eigen::Vector3d d = (point(ring[static_cast<std::size_t>(j)]) - p) / scale;
        const double x = d.dot(t1), y = d.dot(t2);
        s.A.row(j) << x * x, x * y, y * y, x, y;
        s.h(j) = d.dot(normal);
    }
    s.qr.compute(s.A);
    const Eigen::Matrix<double, 5, 5> R = s.qr.matrixQR().topRows<5>().triangularView<Eigen::Upper>();
    s.h.applyOnTheLeft(s.qr.householderQ().adjoint());
    if (!detail::clearly_full_rank(R)) {
        const Eigen::JacobiSVD<Eigen::Matrix<double, 5, 5>, Eigen::NoQRPreconditioner> svd(R);
        if (svd.singularValues()(4) < detail::kRankTolerance * svd.singularValues()(0)) return std::nullopt;
    }
    // Full rank, so the least-squares solution is R⁻¹ Qᵀh.
    const Eigen::Matrix<double, 5, 1> c = R.triangularView<Eigen::Upper>().solve(s.h.head<5>());
    // Graph surface h(x, y): first and second fundamental forms at the origin.
    const double hx = c(3), hy = c(4);
    const double w = std::sqrt(1.0 + hx * hx + hy * hy);
    Eigen::Matrix2d I, II;
    I << 1.0 + hx * hx, hx * hy, hx * hy, 1.0 + hy * hy;
    II << 2.0 * c(0), c(1), c(1), 2.0 * c(2);
    II /= w;
    // Outward normal: a convex surface bends away from it (h < 0), so κ = −eig(I⁻¹ II).
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix2d> eig(-II, I);
    if (eig.info() != Eigen::Success) return std::nullopt;
    return std::pair{eig.eigenvalues()(0) / scale, eig.eigenvalues()(1) / scale};
}

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

}  // namespace

PrincipalCurvatures principal_curvatures(const TriMesh& mesh, double orientation, double radius) {
    const std::size_t n = mesh.n_vertices();
    PrincipalCurvatures k;
    k.kmin.assign(n, 0.0);
    k.kmax.assign(n, 0.0);
    std::vector<std::uint8_t> fitted(n, 0);
    const double sign = orientation != 0.0 ? (orientation < 0.0 ? -1.0 : 1.0) : surface_orientation(mesh);
    std::vector<Eigen::Vector3d> normals(n);
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
        normals[i] = vertex_normal(mesh, mesh.vertex_handle(static_cast<unsigned>(i)), sign);
    });
    std::vector<std::uint8_t> is_centre;
    const std::vector<int> centre = fit_centres(mesh, normals, kCentreSpacing * radius, is_centre);
    const PatchGraph patches = patch_graph(mesh, centre, is_centre);
    // Each thread's vertex flags for the neighbourhoods, all zero between vertices: one array per
    // thread, not one per chunk of the loop.
    tbb::enumerable_thread_specific<std::vector<std::uint8_t>> seen_of(n, std::uint8_t{0});
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n), [&](const tbb::blocked_range<std::size_t>& r) {
        std::vector<int> ring;
        std::vector<std::uint8_t>& seen = seen_of.local();
        FitScratch scratch;
        for (std::size_t i = r.begin(); i < r.end(); ++i) {
            if (centre[i] != static_cast<int>(i) || normals[i].norm() == 0.0) continue;
            const auto vh = mesh.vertex_handle(static_cast<unsigned>(i));
            if (patches.dense[i])
                patch_neighbourhood(mesh, patches, vh, radius, ring, seen);
            else
                neighbourhood(mesh, vh, radius, ring, seen);
            const auto kappa =
                ring.size() < 5 ? std::nullopt : fit_curvatures(mesh, vec(mesh.point(vh)), normals[i], ring, scratch);
            if (!kappa) continue;
            std::tie(k.kmin[i], k.kmax[i]) = *kappa;
            fitted[i] = 1;
        }
    });
    share_fits(centre, patches, k, fitted);
    // Summed in increasing order, so that the mean (which scales every normalized κ) does not
    // depend on the vertices' order.
    std::vector<double> magnitude;
    magnitude.reserve(n);
    for (std::size_t i = 0; i < n; ++i)
        if (fitted[i]) magnitude.push_back(0.5 * (std::abs(k.kmin[i]) + std::abs(k.kmax[i])));
    std::sort(magnitude.begin(), magnitude.end());
    const double sum = std::accumulate(magnitude.begin(), magnitude.end(), 0.0);
    k.mean_abs = magnitude.empty() ? 0.0 : sum / static_cast<double>(magnitude.size());
    return k;
}

std::vector<double> normalized_min_curvature(const PrincipalCurvatures& k) {
    std::vector<double> out(k.kmin.size(), 0.0);
    if (k.mean_abs <= 0.0) return out;
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = k.kmin[i] / k.mean_abs;
    return out;
}

namespace detail {

// R⁻¹ by back substitution; where the bound stays below half the test's limit, the SVD's singular
// values (accurate to about ε σ_max, so σ_min to a relative 1e-7 at the limit) pass the test too.
bool clearly_full_rank(const Eigen::Matrix<double, 5, 5>& R) {
    for (int i = 0; i < 5; ++i)
        if (R(i, i) == 0.0) return false;
    const Eigen::Matrix<double, 5, 5> inverse =
        R.triangularView<Eigen::Upper>().solve(Eigen::Matrix<double, 5, 5>::Identity());
    const double bound = R.norm() * inverse.norm();
    return std::isfinite(bound) && bound < 0.5 / kRankTolerance;
}

}  // namespace detail

}  // namespace skelseg
