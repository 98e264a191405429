#include "graphcut/boundary.hpp"

#include "core/errors.hpp"
#include "graphcut/curvature.hpp"
#include "graphcut/min_cut.hpp"

#include <spdlog/spdlog.h>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <deque>
#include <numeric>
#include <stdexcept>

namespace skelseg {
namespace {

Eigen::Vector3d vec(const OpenMesh::Vec3d& p) {
    return {p[0], p[1], p[2]};
}

// The one-ring of vertex v in the mesh's order (OpenMesh's, around the vertex), into `ring`.
void one_ring(const BoundaryMesh& bm, int v, std::vector<int>& ring) {
    ring.clear();
    for (const auto u : bm.mesh->vv_range(bm.mesh->vertex_handle(static_cast<unsigned>(v)))) ring.push_back(u.idx());
}

// Thins a vertex set to curves: border vertices whose in-set neighbours form one contiguous
// run of at least two are removed (topology kept, end points kept), least concave first, until
// none is left to remove.
std::vector<int> thin(const BoundaryMesh& bm, std::vector<int> set) {
    std::vector<std::uint8_t> in(bm.kappa.size(), 0);
    for (int v : set) in[static_cast<std::size_t>(v)] = 1;
    // Equal concavity is broken by position, not by index: the file's order must not choose.
    const auto at = [&](int v) { return bm.mesh->point(bm.mesh->vertex_handle(static_cast<unsigned>(v))); };
    std::sort(set.begin(), set.end(), [&](int a, int b) {
        const double ka = bm.kappa[static_cast<std::size_t>(a)], kb = bm.kappa[static_cast<std::size_t>(b)];
        if (ka != kb) return ka > kb;
        const auto pa = at(a), pb = at(b);
        return std::lexicographical_compare(pa.data(), pa.data() + 3, pb.data(), pb.data() + 3);
    });
    bool changed = true;
    std::vector<int> ring;
    while (changed) {
        changed = false;
        for (int v : set) {
            if (!in[static_cast<std::size_t>(v)]) continue;
            one_ring(bm, v, ring);
            const std::size_t m = ring.size();
            std::size_t members = 0, runs = 0;
            for (std::size_t i = 0; i < m; ++i) {
                const bool a = in[static_cast<std::size_t>(ring[i])] != 0;
                const bool prev = in[static_cast<std::size_t>(ring[(i + m - 1) % m])] != 0;
                members += a;
                runs += a && !prev;
            }
            if (members == m && m > 0) runs = 1;
            const bool border = members < m;
            if (border && runs == 1 && members >= 2) {
                in[static_cast<std::size_t>(v)] = 0;
                changed = true;
            }
        }
    }
    std::vector<int> out;
    for (int v : set)
        if (in[static_cast<std::size_t>(v)]) out.push_back(v);
    std::sort(out.begin(), out.end());
    return out;
}

// |cos| of the angle between a contour's main direction and n. The main direction is the normal
// of the best-fit plane (smallest principal axis); a nearly straight contour (an open crease,
// like the L-shape's inner edge) fits every plane through its line, so it takes the one of those
// closest to n: its |cos| is sin of the angle between the line and n.
double contour_alignment(const BoundaryMesh& bm, const std::vector<int>& vs, const Eigen::Vector3d& n) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int v : vs) mean += vec(bm.mesh->point(bm.mesh->vertex_handle(static_cast<unsigned>(v))));
    mean /= static_cast<double>(vs.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int v : vs) {
        const Eigen::Vector3d d = vec(bm.mesh->point(bm.mesh->vertex_handle(static_cast<unsigned>(v)))) - mean;
        cov += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    const Eigen::Vector3d& lambda = eig.eigenvalues();
    if (lambda(1) < 0.01 * lambda(2)) {
        const double c = std::abs(eig.eigenvectors().col(2).dot(n));
        return std::sqrt(std::max(0.0, 1.0 - c * c));
    }
    return std::abs(eig.eigenvectors().col(0).dot(n));
}

}  // namespace

const char* to_string(BoundaryMethod m) {
    switch (m) {
        case BoundaryMethod::Contour:
            return "contour";
        case BoundaryMethod::GraphCut:
            return "graphcut";
        case BoundaryMethod::ContourGraphCut:
            return "contour+graphcut";
    }
    return "?";
}

const OptionKeys<BoundaryOptions>& boundary_keys() {
    using O = BoundaryOptions;
    static const auto keys =
        OptionKeys<O>()
            .number("zone.scale", &O::zone_scale, 0.1, 100.0,
                    "zone half width d = scale * max(sigma * voxel size, mean edge length)")
            .number("zone.sigma", &O::zone_sigma, 0.0, 100.0, "sigma of the zone width formula, voxels")
            .number("zone.radius_scale", &O::zone_radius_scale, 0.5, 100.0,
                    "zone faces lie within this many inscribed radii of the cutting point (plus d)")
            .number("contour.threshold", &O::contour_threshold, -100.0, 0.0,
                    "concave feature vertices: kappa_min / mean |kappa_min| below this")
            .number("contour.angle", &O::contour_angle, 0.0, 90.0,
                    "degrees: a contour's plane normal must be within this of the sweep direction")
            .choice("boundary.method", &O::method,
                    {{"contour", BoundaryMethod::Contour},
                     {"graphcut", BoundaryMethod::GraphCut},
                     {"contour+graphcut", BoundaryMethod::ContourGraphCut}},
                    "how a zone's boundary is closed (see README)")
            .number("boundary.contour_bias", &O::contour_bias, 0.0, 1.0,
                    "capacity factor of the feature contour's edges")
            .flag("contour.required", &O::contour_required,
                  "with a contour method, drop a cutting point whose zone has no surviving contour (false: cut without "
                  "one)")
            .choice("boundary.capacity", &O::capacity,
                    {{"curvature", BoundaryCapacity::Curvature}, {"weight", BoundaryCapacity::Weight}},
                    "edge capacity of the graphcut methods: length / (epsilon + kappa^2), kappa the fitted "
                    "curvature's normalized kappa_min (as contour.threshold), or boundary.weight")
            .number("boundary.curvature_epsilon", &O::curvature_epsilon, 1e-6, 100.0,
                    "epsilon of the curvature capacity, in units of kappa^2")
            .choice("boundary.weight", &O::weight, edge_weight_names(),
                    "edge weight of the graph cut with boundary.capacity = \"weight\"")
            .flag("zone.footprint", &O::zone_footprint,
                  "limit a zone to faces that project onto the cross-section's connected piece (false: a ball of "
                  "zone.radius_scale radii)")
            .number("zone.footprint_margin", &O::footprint_margin, 0.0, 100.0,
                    "voxels beyond d (zone.scale times max(zone.sigma voxels, mean edge)) that a face may project off "
                    "that piece")
            .flag("boundary.close", &O::close_loops,
                  "where a zone's cut leaves the part joined to the rest, cut again over the part's whole surface, "
                  "edges off the zone dearer, so the loop closes (not on skeleton cycles)")
            .number("boundary.close_penalty", &O::close_penalty, 1.0, 1e6,
                    "boundary.close: capacity factor of the edges off the zone")
            .number("contour.radius", &O::curvature_radius, 0.0, 16.0,
                    "voxels: each vertex's curvature is fitted over every vertex this close (at least its 2-ring), "
                    "so a finer tessellation of the same surface gives the same contours and creases (0: the 2-ring)")
            .flag("boundary.open_ends", &O::open_ends,
                  "the boundary may end on the mesh's border (a part of the hierarchy is open where it was cut); "
                  "false: it must be closed loops");
    return keys;
}

ConfigSchema boundary_schema() {
    return boundary_keys().schema();
}

double zone_half_width(const BoundaryOptions& o, double voxel_size, double mean_edge) {
    return o.zone_scale * std::max(o.zone_sigma * voxel_size, mean_edge);
}
void BoundaryOptions::validate() const {
    boundary_keys().validate(*this);
}
BoundaryOptions boundary_options(const Config& c) {
    return boundary_keys().read(c);
}

std::optional<EdgeWeight> boundary_edge_weight(const BoundaryOptions& o) {
    if (o.method == BoundaryMethod::Contour || o.capacity != BoundaryCapacity::Weight) return std::nullopt;
    return o.weight;
}

BoundaryMesh prepare_boundary_mesh(const TriMesh& mesh, std::optional<EdgeWeight> weight, double orientation,
                                   const WeightOptions& weights, double curvature_radius) {
    BoundaryMesh bm;
    bm.mesh = &mesh;
    const std::size_t nf = mesh.n_faces();
    bm.centroid.resize(nf);
    bm.face_area.resize(nf);
    bm.face_vertices.resize(nf);
    bm.face_edges.resize(nf);
    bm.face_across.resize(nf);
    for (const auto f : mesh.faces()) {
        const auto fi = static_cast<std::size_t>(f.idx());
        int k = 0;
        Eigen::Vector3d p[3];
        for (const auto h : mesh.fh_range(f)) {
            const auto v = mesh.to_vertex_handle(mesh.prev_halfedge_handle(h));
            bm.face_vertices[fi][static_cast<std::size_t>(k)] = v.idx();
            p[k] = vec(mesh.point(v));
            bm.face_edges[fi][static_cast<std::size_t>(k)] = mesh.edge_handle(h).idx();
            const auto g = mesh.opposite_face_handle(h);
            bm.face_across[fi][static_cast<std::size_t>(k)] = g.is_valid() ? g.idx() : -1;
            ++k;
        }
        bm.centroid[fi] = (p[0] + p[1] + p[2]) / 3.0;
        bm.face_area[fi] = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm();
        bm.total_area += bm.face_area[fi];
    }
    bm.edge_vertices.resize(mesh.n_edges());
    bm.edge_length.resize(mesh.n_edges());
    for (const auto e : mesh.edges()) {
        const auto h = mesh.halfedge_handle(e, 0);
        const auto a = mesh.from_vertex_handle(h), b = mesh.to_vertex_handle(h);
        bm.edge_vertices[static_cast<std::size_t>(e.idx())] = {a.idx(), b.idx()};
        bm.edge_length[static_cast<std::size_t>(e.idx())] = (vec(mesh.point(a)) - vec(mesh.point(b))).norm();
    }
    if (!bm.edge_length.empty())
        bm.mean_edge = std::accumulate(bm.edge_length.begin(), bm.edge_length.end(), 0.0) /
                       static_cast<double>(bm.edge_length.size());
    bm.kappa = normalized_min_curvature(principal_curvatures(mesh, orientation, curvature_radius));
    if (weight) bm.weight = edge_weights(mesh, *weight, weights);
    return bm;
}

namespace {

using Flags = std::vector<std::uint8_t>;

// The graph of one cut: the zones' faces (free) and their neighbours beyond the zones' planes
// (tied to the part or the rest).
struct ZoneGraph {
    std::vector<int> node;   // per mesh face: −1 not in the graph; otherwise its index
    std::vector<int> faces;  // graph faces in node order
    std::vector<int> tie;    // per node: +1 source (the part), −1 sink (the rest), 0 free
    Flags contour_vertex;    // per vertex: on a feature contour the boundary should follow
    Flags outside;           // per node: a face of the region off every zone (boundary.close only)
};

// The face across the zone's plane nearest its centre, or −1.
int seed_face(const BoundaryMesh& bm, const ZoneRequest& z, const Eigen::Vector3d& n) {
    const TriMesh& mesh = *bm.mesh;
    int seed = -1;
    double best = 0.0;
    for (std::size_t f = 0; f < bm.centroid.size(); ++f) {
        // The distance first: only a face nearer than the best so far needs the plane test.
        const double dist = (bm.centroid[f] - z.center).squaredNorm();
        if (seed >= 0 && !(dist < best)) continue;
        double lo = 1e300, hi = -1e300;
        for (int v : bm.face_vertices[f]) {
            const double sv = (vec(mesh.point(mesh.vertex_handle(static_cast<unsigned>(v)))) - z.center).dot(n);
            lo = std::min(lo, sv);
            hi = std::max(hi, sv);
        }
        if (lo > 0.0 || hi < 0.0) continue;
        seed = static_cast<int>(f);
        best = dist;
    }
    return seed;
}

// The zone: faces flooded from the seed within the slab (|s| ≤ d), the ball (or the section's
// surface) and the region; sorted. `in_zone` marks them.
std::vector<int> flood_zone(const BoundaryMesh& bm, const Labels& labels, const ZoneRequest& z,
                            const Eigen::Vector3d& n, int seed, const BoundaryOptions& o, Flags& in_zone) {
    const int region = labels[static_cast<std::size_t>(seed)];
    const double reach = o.zone_radius_scale * z.radius + z.half_width;
    auto inside = [&](std::size_t f) {
        if (std::abs((bm.centroid[f] - z.center).dot(n)) > z.half_width) return false;
        return z.around_section ? z.around_section(bm.centroid[f]) : (bm.centroid[f] - z.center).norm() <= reach;
    };
    in_zone.assign(bm.centroid.size(), 0);
    std::vector<int> zone{seed};
    in_zone[static_cast<std::size_t>(seed)] = 1;
    for (std::size_t q = 0; q < zone.size(); ++q)
        for (int g : bm.face_across[static_cast<std::size_t>(zone[q])]) {
            if (g < 0 || in_zone[static_cast<std::size_t>(g)] || labels[static_cast<std::size_t>(g)] != region)
                continue;
            if (!inside(static_cast<std::size_t>(g))) continue;
            in_zone[static_cast<std::size_t>(g)] = 1;
            zone.push_back(g);
        }
    std::sort(zone.begin(), zone.end());
    return zone;
}

// Adds a zone's faces (free) and their neighbours in the region (tied: beyond the part-side
// plane, the part; beyond the other plane, or in the slab but beyond the ball — the surface the
// section spreads into, away from the part —, the rest). Returns why not, or empty.
std::string add_zone(const BoundaryMesh& bm, const Labels& labels, int region, const ZoneRequest& z,
                     const Eigen::Vector3d& n, const std::vector<int>& zone, const Flags& in_zone, ZoneGraph& graph) {
    for (int f : zone) {
        const auto fi = static_cast<std::size_t>(f);
        if (graph.node[fi] >= 0) return "two zones of one cut overlap";
        graph.node[fi] = static_cast<int>(graph.faces.size());
        graph.faces.push_back(f);
        graph.tie.push_back(0);
    }
    bool any_source = false, any_sink = false;
    for (int f : zone)
        for (int g : bm.face_across[static_cast<std::size_t>(f)]) {
            if (g < 0 || in_zone[static_cast<std::size_t>(g)] || labels[static_cast<std::size_t>(g)] != region)
                continue;
            const auto gi = static_cast<std::size_t>(g);
            const int t = (bm.centroid[gi] - z.center).dot(n) > z.half_width ? 1 : -1;
            if (graph.node[gi] >= 0) {
                if (graph.tie[static_cast<std::size_t>(graph.node[gi])] != t) return "two zones of one cut overlap";
                continue;
            }
            graph.node[gi] = static_cast<int>(graph.faces.size());
            graph.faces.push_back(g);
            graph.tie.push_back(t);
            any_source |= t > 0;
            any_sink |= t < 0;
        }
    if (!any_source || !any_sink) return "the zone does not span the part (no faces beyond one of its planes)";
    return {};
}

// The zone's concave vertices (normalized κ_min below the threshold) in edge-connected pieces.
std::vector<std::vector<int>> concave_pieces(const BoundaryMesh& bm, const std::vector<int>& zone, double threshold) {
    std::vector<int> concave;
    Flags is_concave(bm.kappa.size(), 0);
    for (int f : zone)
        for (int v : bm.face_vertices[static_cast<std::size_t>(f)])
            if (bm.kappa[static_cast<std::size_t>(v)] < threshold && !is_concave[static_cast<std::size_t>(v)]) {
                is_concave[static_cast<std::size_t>(v)] = 1;
                concave.push_back(v);
            }
    std::sort(concave.begin(), concave.end());
    std::vector<std::vector<int>> pieces;
    Flags seen(bm.kappa.size(), 0);
    for (int v0 : concave) {
        if (seen[static_cast<std::size_t>(v0)]) continue;
        std::vector<int> piece{v0};
        seen[static_cast<std::size_t>(v0)] = 1;
        for (std::size_t q = 0; q < piece.size(); ++q)
            for (const auto uh : bm.mesh->vv_range(bm.mesh->vertex_handle(static_cast<unsigned>(piece[q])))) {
                const int u = uh.idx();
                if (is_concave[static_cast<std::size_t>(u)] && !seen[static_cast<std::size_t>(u)]) {
                    seen[static_cast<std::size_t>(u)] = 1;
                    piece.push_back(u);
                }
            }
        pieces.push_back(std::move(piece));
    }
    return pieces;
}

// Feature contours of a zone: its concave pieces thinned to curves, kept where the curve's plane
// is within contour_angle of the zone's normal; the longest kept one is used.
void feature_contours(const BoundaryMesh& bm, const std::vector<int>& zone, const ZoneRequest& z,
                      const Eigen::Vector3d& n, const BoundaryOptions& o, ZoneResult& zr) {
    for (const std::vector<int>& piece : concave_pieces(bm, zone, o.contour_threshold)) {
        std::vector<int> curve = thin(bm, piece);
        bool keep = false;
        double c = 0.0;
        if (curve.size() >= 3) {
            c = contour_alignment(bm, curve, n);
            keep = c >= std::cos(o.contour_angle * M_PI / 180.0);
        }
        spdlog::debug("zone at ({:.3g} {:.3g} {:.3g}): concave piece of {} vertices, thinned to {}, |cos| {:.3f}",
                      z.center.x(), z.center.y(), z.center.z(), piece.size(), curve.size(), c);
        zr.contours.push_back(std::move(curve));
        zr.contour_kept.push_back(keep ? 1 : 0);
    }
    for (std::size_t c = 0; c < zr.contours.size(); ++c)
        if (zr.contour_kept[c] &&
            (zr.used_contour < 0 ||
             zr.contours[c].size() > zr.contours[static_cast<std::size_t>(zr.used_contour)].size()))
            zr.used_contour = static_cast<int>(c);
}

// The min-cut graph over the graph faces: an edge per shared mesh edge, its capacity the
// options' (the contour method: length / (1 + concavity)), cheaper on the contours used.
CutGraph cut_graph(const BoundaryMesh& bm, const ZoneGraph& zg, const BoundaryOptions& o) {
    CutGraph g;
    g.nodes = zg.faces.size();
    for (std::size_t a = 0; a < zg.faces.size(); ++a) {
        const auto f = static_cast<std::size_t>(zg.faces[a]);
        if (zg.tie[a] > 0) g.sources.push_back(static_cast<int>(a));
        if (zg.tie[a] < 0) g.sinks.push_back(static_cast<int>(a));
        for (std::size_t k = 0; k < 3; ++k) {
            const int h = bm.face_across[f][k];
            if (h < 0 || zg.node[static_cast<std::size_t>(h)] < 0 || h < zg.faces[a]) continue;
            const auto ei = static_cast<std::size_t>(bm.face_edges[f][k]);
            const auto [va, vb] = bm.edge_vertices[ei];
            const double kap = 0.5 * (bm.kappa[static_cast<std::size_t>(va)] + bm.kappa[static_cast<std::size_t>(vb)]);
            double cap = 0.0;
            if (o.method == BoundaryMethod::Contour)
                cap = bm.edge_length[ei] / (1.0 + std::max(0.0, -kap));
            else if (o.capacity == BoundaryCapacity::Curvature)
                cap = bm.edge_length[ei] / (o.curvature_epsilon + kap * kap);
            else
                cap = bm.weight[ei];
            if (zg.contour_vertex[static_cast<std::size_t>(va)] && zg.contour_vertex[static_cast<std::size_t>(vb)])
                cap *= o.contour_bias;
            if (!zg.outside.empty() &&
                (zg.outside[a] || zg.outside[static_cast<std::size_t>(zg.node[static_cast<std::size_t>(h)])]))
                cap *= o.close_penalty;
            g.edges.emplace_back(static_cast<int>(a), zg.node[static_cast<std::size_t>(h)]);
            g.capacity.push_back(cap);
        }
    }
    return g;
}

// The faces of the region reached from the graph faces on side `want` (+1 / −1 of `side`),
// never entering a face on the other side.
Flags flood_side(const BoundaryMesh& bm, const Labels& labels, int region, const std::vector<int>& faces,
                 const std::vector<int>& side, int want) {
    Flags reached(bm.centroid.size(), 0);
    std::vector<int> queue;
    for (int f : faces)
        if (side[static_cast<std::size_t>(f)] == want) {
            reached[static_cast<std::size_t>(f)] = 1;
            queue.push_back(f);
        }
    for (std::size_t q = 0; q < queue.size(); ++q)
        for (int h : bm.face_across[static_cast<std::size_t>(queue[q])]) {
            if (h < 0 || reached[static_cast<std::size_t>(h)] || labels[static_cast<std::size_t>(h)] != region)
                continue;
            if (side[static_cast<std::size_t>(h)] == -want) continue;
            reached[static_cast<std::size_t>(h)] = 1;
            queue.push_back(h);
        }
    return reached;
}

// Whether the part's flood and the rest's (flood_side from the sink side) would share a face,
// without flooding the rest: a shared face is free (each flood stops at the other's tied
// faces), and the rest's flood reaches a free face of the part exactly when the part holds a
// free face beside a sink-tied one (walk the rest's path back to its last sink-tied face: the
// free faces after it are the part's too).
bool part_meets_the_sink(const BoundaryMesh& bm, const Flags& part, const std::vector<int>& side) {
    for (std::size_t f = 0; f < part.size(); ++f) {
        if (!part[f] || side[f] != 0) continue;
        for (int h : bm.face_across[f])
            if (h >= 0 && side[static_cast<std::size_t>(h)] == -1) return true;
    }
    return false;
}

// Whether the marked faces are one non-empty edge-connected piece.
bool connected(const BoundaryMesh& bm, const Flags& in) {
    const std::size_t total = static_cast<std::size_t>(std::count(in.begin(), in.end(), std::uint8_t{1}));
    const auto first = std::find(in.begin(), in.end(), std::uint8_t{1});
    if (first == in.end()) return false;
    const int start = static_cast<int>(first - in.begin());
    Flags seen(in.size(), 0);
    std::vector<int> queue{start};
    seen[static_cast<std::size_t>(start)] = 1;
    for (std::size_t q = 0; q < queue.size(); ++q)
        for (int h : bm.face_across[static_cast<std::size_t>(queue[q])])
            if (h >= 0 && in[static_cast<std::size_t>(h)] && !seen[static_cast<std::size_t>(h)]) {
                seen[static_cast<std::size_t>(h)] = 1;
                queue.push_back(h);
            }
    return queue.size() == total;
}

// The mesh edges between the part and the rest, sorted.
std::vector<int> edges_between(const BoundaryMesh& bm, const Flags& part, const Flags& rest) {
    std::vector<int> edges;
    for (std::size_t f = 0; f < part.size(); ++f) {
        if (!part[f]) continue;
        for (std::size_t k = 0; k < 3; ++k) {
            const int h = bm.face_across[f][k];
            if (h >= 0 && rest[static_cast<std::size_t>(h)]) edges.push_back(bm.face_edges[f][k]);
        }
    }
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    return edges;
}

// One walk along unused cut edges from edge e0 at vertex v0, marking them used, until it is back
// at v0 (returns true: a loop) or at a vertex with no unused edge (false: an open path, its last
// vertex included).
bool walk_one(const BoundaryMesh& bm, const std::vector<std::vector<int>>& incident, Flags& used, int e0, int v0,
              std::vector<int>& loop) {
    int v = v0;
    for (int e = e0; e >= 0;) {
        used[static_cast<std::size_t>(e)] = 1;
        loop.push_back(v);
        const auto [a, b] = bm.edge_vertices[static_cast<std::size_t>(e)];
        v = a == v ? b : a;
        if (v == v0) return true;
        const auto& around = incident[static_cast<std::size_t>(v)];
        const auto next =
            std::find_if(around.begin(), around.end(), [&](int x) { return !used[static_cast<std::size_t>(x)]; });
        e = next == around.end() ? -1 : *next;
    }
    loop.push_back(v);
    return false;
}

// The cut edges as vertex loops (a vertex of even degree > 2 is passed through once per pair);
// `incident` lists each vertex's cut edges. Open paths (between the `ends`, the vertices of odd
// degree where the surface ends) are walked first, from an end; then the closed loops.
std::vector<std::vector<int>> walk_loops(const BoundaryMesh& bm, const std::vector<int>& cut_edges,
                                         const std::vector<std::vector<int>>& incident, const std::vector<int>& ends,
                                         std::vector<std::uint8_t>& open) {
    std::vector<std::vector<int>> loops;
    open.clear();
    Flags used(bm.edge_length.size(), 0);
    std::vector<std::pair<int, int>> starts;  // (edge, its vertex to start from)
    for (int v : ends)
        for (int e : incident[static_cast<std::size_t>(v)]) starts.emplace_back(e, v);
    for (int e : cut_edges) starts.emplace_back(e, bm.edge_vertices[static_cast<std::size_t>(e)][0]);
    for (const auto& [e0, v0] : starts) {
        if (used[static_cast<std::size_t>(e0)]) continue;
        std::vector<int> loop;
        open.push_back(walk_one(bm, incident, used, e0, v0, loop) ? 0 : 1);
        loops.push_back(std::move(loop));
    }
    return loops;
}

// Whether the surface ends at vertex v: it lies on the mesh's border. (A boundary that ends at
// another part's faces is not taken: it would cut a wedge off beside an accepted cut.)
bool surface_ends_at(const BoundaryMesh& bm, int v) {
    return bm.mesh->is_boundary(bm.mesh->vertex_handle(static_cast<unsigned>(v)));
}

// The boundary between the part and the rest: its edges, length, strength (mean normalized
// κ_min of its vertices) and loops. Returns why not, or empty.
std::string trace_boundary(const BoundaryMesh& bm, const Flags& part, const Flags& rest, bool open_ends,
                           Boundary& out) {
    out.cut_edges = edges_between(bm, part, rest);
    if (out.cut_edges.empty()) return "the cut is empty";
    std::vector<std::vector<int>> incident(bm.kappa.size());
    for (int e : out.cut_edges) {
        const auto [a, b] = bm.edge_vertices[static_cast<std::size_t>(e)];
        incident[static_cast<std::size_t>(a)].push_back(e);
        incident[static_cast<std::size_t>(b)].push_back(e);
        out.cut_length += bm.edge_length[static_cast<std::size_t>(e)];
    }
    double strength = 0.0;
    std::size_t strength_n = 0;
    std::vector<int> ends;
    for (std::size_t v = 0; v < incident.size(); ++v) {
        if (incident[v].empty()) continue;
        if (incident[v].size() % 2) {
            if (!open_ends || !surface_ends_at(bm, static_cast<int>(v))) return "the boundary is not a closed loop";
            ends.push_back(static_cast<int>(v));
        }
        strength += bm.kappa[v];
        ++strength_n;
    }
    out.strength = strength / static_cast<double>(strength_n);
    out.loops = walk_loops(bm, out.cut_edges, incident, ends, out.open);
    return {};
}

// One zone of a cut: its seed, faces and ties in the graph, and its feature contours (the one
// used marked in the graph); recorded in out.zones and out.region. Returns why not, or empty.
std::string build_zone(const BoundaryMesh& bm, const Labels& labels, const ZoneRequest& z, const BoundaryOptions& o,
                       ZoneGraph& graph, Boundary& out) {
    const Eigen::Vector3d n = z.to_part.normalized();
    const int seed = seed_face(bm, z, n);
    if (seed < 0) return "the cutting plane misses the mesh";
    const int region = labels[static_cast<std::size_t>(seed)];
    if (out.region >= 0 && region != out.region) return "the zones of one cut lie in different parts";
    out.region = region;
    Flags in_zone;
    std::vector<int> zone = flood_zone(bm, labels, z, n, seed, o, in_zone);
    if (std::string why = add_zone(bm, labels, region, z, n, zone, in_zone, graph); !why.empty()) return why;
    ZoneResult zr;
    if (o.method != BoundaryMethod::GraphCut) {
        feature_contours(bm, zone, z, n, o, zr);
        if (zr.used_contour >= 0) {
            for (int v : zr.contours[static_cast<std::size_t>(zr.used_contour)])
                graph.contour_vertex[static_cast<std::size_t>(v)] = 1;
        } else if (z.require_contour && o.contour_required) {
            out.zones.push_back(std::move(zr));
            return "no feature contour in the zone survives the angle test";
        }
    }
    zr.faces = std::move(zone);
    out.zones.push_back(std::move(zr));
    return {};
}

// The edge-connected piece of `in` holding the most graph faces tied to `tie` (the first such
// piece on a tie), as flags.
Flags piece_with_most(const BoundaryMesh& bm, const Flags& in, const ZoneGraph& graph, int tie) {
    const std::size_t nf = in.size();
    std::vector<int> piece(nf, -1);
    std::vector<std::size_t> tied;
    for (std::size_t f0 = 0; f0 < nf; ++f0) {
        if (!in[f0] || piece[f0] >= 0) continue;
        const int id = static_cast<int>(tied.size());
        tied.push_back(0);
        std::vector<int> queue{static_cast<int>(f0)};
        piece[f0] = id;
        for (std::size_t q = 0; q < queue.size(); ++q) {
            const auto f = static_cast<std::size_t>(queue[q]);
            if (graph.node[f] >= 0 && graph.tie[static_cast<std::size_t>(graph.node[f])] == tie) ++tied.back();
            for (int h : bm.face_across[f])
                if (h >= 0 && in[static_cast<std::size_t>(h)] && piece[static_cast<std::size_t>(h)] < 0) {
                    piece[static_cast<std::size_t>(h)] = id;
                    queue.push_back(h);
                }
        }
    }
    const auto best = static_cast<int>(std::max_element(tied.begin(), tied.end()) - tied.begin());
    Flags out(nf, 0);
    for (std::size_t f = 0; f < nf; ++f) out[f] = piece[f] == best ? 1 : 0;
    return out;
}

// Every face of the region that no zone holds, as a free node off the zones (boundary.close).
void add_outside(const BoundaryMesh& bm, const Labels& labels, int region, ZoneGraph& graph) {
    graph.outside.assign(graph.faces.size(), 0);
    for (std::size_t f = 0; f < bm.centroid.size(); ++f) {
        if (labels[f] != region || graph.node[f] >= 0) continue;
        graph.node[f] = static_cast<int>(graph.faces.size());
        graph.faces.push_back(static_cast<int>(f));
        graph.tie.push_back(0);
        graph.outside.push_back(1);
    }
}

// `close`: the cut runs over the region's whole surface (add_outside), not the zones alone.
// The part and the rest of the min cut over the graph's faces, into `out` (its region set): the
// part floods from the source side over the region, never entering a sink-side face, the rest
// from the sink side likewise (a face both reach: the cut leaks). `keep_piece`: the part is the
// source side's piece holding the most part-tied faces (a cut over the whole surface may also
// ring islands that no tie reaches; they go with the rest they lie in). The boundary must have
// `loops` loops. Returns why not, or empty.
std::string split_by_cut(const BoundaryMesh& bm, const Labels& labels, const ZoneGraph& graph, const BoundaryOptions& o,
                         bool keep_piece, std::size_t loops, Boundary& out) {
    const std::size_t nf = bm.centroid.size();
    const CutResult cut = min_cut(cut_graph(bm, graph, o));
    out.cut_value = cut.value;
    std::vector<int> side(nf, 0);  // +1 / −1 for graph faces
    for (std::size_t a = 0; a < graph.faces.size(); ++a)
        side[static_cast<std::size_t>(graph.faces[a])] = cut.source_side[a] ? 1 : -1;
    Flags part = flood_side(bm, labels, out.region, graph.faces, side, 1);
    if (part_meets_the_sink(bm, part, side)) {
        out.leaks = true;
        return "the cut does not separate the part (its boundary is not closed around it)";
    }
    if (keep_piece) part = piece_with_most(bm, part, graph, 1);
    Flags rest_all(nf, 0);
    for (std::size_t f = 0; f < nf; ++f) {
        rest_all[f] = labels[f] == out.region && !part[f];
        if (!part[f]) continue;
        out.part_faces.push_back(static_cast<int>(f));
        out.part_area += bm.face_area[f];
    }
    // Each piece must be one connected piece of surface.
    if (!connected(bm, part) || !connected(bm, rest_all))
        return "the cut leaves a piece in more than one connected part";
    if (std::string why = trace_boundary(bm, part, rest_all, o.open_ends, out); !why.empty()) return why;
    if (out.loops.size() != loops)
        return "the boundary has " + std::to_string(out.loops.size()) + " loops where " + std::to_string(loops) +
               " were cut";
    return {};
}

// `close`: the cut runs over the region's whole surface (add_outside), not the zones alone.
Boundary boundary_of_zones(const BoundaryMesh& bm, const Labels& labels, const std::vector<ZoneRequest>& zones,
                           const BoundaryOptions& o, bool close = false) {
    Boundary out;
    const std::size_t nf = bm.centroid.size();
    SKELSEG_ASSERT(labels.size() == nf && !zones.empty(), "one label per face and at least one zone");
    auto fail = [&](std::string why) {
        out.ok = false;
        out.reason = std::move(why);
        return out;
    };
    ZoneGraph graph{std::vector<int>(nf, -1), {}, {}, Flags(bm.kappa.size(), 0), {}};
    for (const ZoneRequest& z : zones)
        if (std::string why = build_zone(bm, labels, z, o, graph, out); !why.empty()) return fail(why);
    if (close) add_outside(bm, labels, out.region, graph);
    if (std::string why = split_by_cut(bm, labels, graph, o, close, zones.size(), out); !why.empty()) return fail(why);
    out.ok = true;
    return out;
}

// The graph of a cut between terminals: the region's faces of `faces`, tied as `tie` says; whether
// each side has a tie.
ZoneGraph terminal_graph(const BoundaryMesh& bm, const Labels& labels, int region, const std::vector<int>& faces,
                         const std::vector<int>& tie, bool& both_sides) {
    const std::size_t nf = bm.centroid.size();
    ZoneGraph graph{std::vector<int>(nf, -1), {}, {}, Flags(bm.kappa.size(), 0), {}};
    bool any_source = false, any_sink = false;
    for (std::size_t a = 0; a < faces.size(); ++a) {
        const auto f = static_cast<std::size_t>(faces[a]);
        if (f >= nf) throw std::invalid_argument("find_boundary_between: a face index out of range");
        if (labels[f] != region || graph.node[f] >= 0) continue;
        graph.node[f] = static_cast<int>(graph.faces.size());
        graph.faces.push_back(faces[a]);
        const int t = tie[a] > 0 ? 1 : (tie[a] < 0 ? -1 : 0);
        graph.tie.push_back(t);
        any_source = any_source || t > 0;
        any_sink = any_sink || t < 0;
    }
    both_sides = any_source && any_sink;
    return graph;
}

}  // namespace

Boundary find_boundary(const BoundaryMesh& bm, const Labels& labels, const std::vector<ZoneRequest>& zones,
                       const BoundaryOptions& o) {
    o.validate();
    if (boundary_edge_weight(o) && bm.weight.size() != bm.edge_length.size())
        throw std::invalid_argument("find_boundary: boundary.capacity = \"weight\" on a mesh prepared without one");
    Boundary bd = boundary_of_zones(bm, labels, zones, o);
    const bool limited =
        std::any_of(zones.begin(), zones.end(), [](const ZoneRequest& z) { return bool(z.around_section); });
    if (!bd.ok && limited) {
        std::vector<ZoneRequest> balls = zones;
        for (auto& z : balls) z.around_section = {};
        Boundary retry = boundary_of_zones(bm, labels, balls, o);
        if (retry.ok) return retry;
    }
    if (bd.ok || !bd.leaks || !o.close_loops) return bd;
    Boundary closed = boundary_of_zones(bm, labels, zones, o, true);
    return closed.ok ? closed : bd;
}

Boundary find_boundary_between(const BoundaryMesh& bm, const Labels& labels, int region, const std::vector<int>& faces,
                               const std::vector<int>& tie, const BoundaryOptions& o) {
    o.validate();
    if (faces.size() != tie.size() || labels.size() != bm.centroid.size())
        throw std::invalid_argument("find_boundary_between: one tie per face and one label per mesh face");
    if (boundary_edge_weight(o) && bm.weight.size() != bm.edge_length.size())
        throw std::invalid_argument(
            "find_boundary_between: boundary.capacity = \"weight\" on a mesh prepared without one");
    Boundary out;
    out.region = region;
    bool both_sides = false;
    const ZoneGraph graph = terminal_graph(bm, labels, region, faces, tie, both_sides);
    out.reason = both_sides ? split_by_cut(bm, labels, graph, o, true, 1, out) : "no face tied to one side of the cut";
    out.ok = out.reason.empty();
    return out;
}

std::vector<std::array<int, 2>> zone_outline(const BoundaryMesh& bm, const std::vector<ZoneResult>& zones) {
    std::vector<std::array<int, 2>> outline;
    for (const auto& z : zones)
        for (int f : z.faces)
            for (std::size_t e = 0; e < 3; ++e) {
                const int g = bm.face_across[static_cast<std::size_t>(f)][e];
                if (g >= 0 && std::binary_search(z.faces.begin(), z.faces.end(), g)) continue;
                outline.push_back(
                    bm.edge_vertices[static_cast<std::size_t>(bm.face_edges[static_cast<std::size_t>(f)][e])]);
            }
    return outline;
}

}  // namespace skelseg
