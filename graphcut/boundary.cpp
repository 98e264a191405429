#include "graphcut/boundary.hpp"

#include "core/errors.hpp"
#include "graphcut/curvature.hpp"
#include "graphcut/min_cut.hpp"

#include <Eigen/Eigenvalues>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <numeric>

namespace skelseg {
namespace {

Eigen::Vector3d vec(const OpenMesh::Vec3d& p) { return {p[0], p[1], p[2]}; }

// Thins a vertex set to curves: border vertices whose in-set neighbours form one contiguous
// run of at least two are removed (topology kept, end points kept), least concave first, until
// none is left to remove.
std::vector<int> thin(const BoundaryMesh& bm, std::vector<int> set) {
    std::vector<std::uint8_t> in(bm.kappa.size(), 0);
    for (int v : set) in[static_cast<std::size_t>(v)] = 1;
    std::sort(set.begin(), set.end(), [&](int a, int b) {
        const double ka = bm.kappa[static_cast<std::size_t>(a)], kb = bm.kappa[static_cast<std::size_t>(b)];
        return ka != kb ? ka > kb : a < b;
    });
    bool changed = true;
    while (changed) {
        changed = false;
        for (int v : set) {
            if (!in[static_cast<std::size_t>(v)]) continue;
            const auto& ring = bm.vertex_ring[static_cast<std::size_t>(v)];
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
    const Eigen::Vector3d lambda = eig.eigenvalues();
    if (lambda(1) < 0.01 * lambda(2)) {
        const double c = std::abs(eig.eigenvectors().col(2).dot(n));
        return std::sqrt(std::max(0.0, 1.0 - c * c));
    }
    return std::abs(eig.eigenvectors().col(0).dot(n));
}

}  // namespace

const char* to_string(BoundaryMethod m) {
    switch (m) {
        case BoundaryMethod::Contour: return "contour";
        case BoundaryMethod::GraphCut: return "graphcut";
        case BoundaryMethod::ContourGraphCut: return "contour+graphcut";
    }
    return "?";
}

const OptionKeys<BoundaryOptions>& boundary_keys() {
    using O = BoundaryOptions;
    static const auto keys =
        OptionKeys<O>()
            .number("zone.scale", &O::zone_scale, 0.1, 100.0, "zone half width d = scale * max(sigma * voxel size, mean edge length)")
            .number("zone.sigma", &O::zone_sigma, 0.0, 100.0, "sigma of the zone width formula, voxels")
            .number("zone.radius_scale", &O::zone_radius_scale, 0.5, 100.0,
                    "zone faces lie within this many inscribed radii of the cutting point (plus d)")
            .number("contour.threshold", &O::contour_threshold, -100.0, 0.0,
                    "concave feature vertices: kappa_min / mean |kappa_min| below this")
            .number("contour.angle", &O::contour_angle, 0.0, 90.0,
                    "degrees: a contour's plane normal must be within this of the sweep direction")
            .choice("boundary.method", &O::method,
                    {{"contour", BoundaryMethod::Contour}, {"graphcut", BoundaryMethod::GraphCut},
                     {"contour+graphcut", BoundaryMethod::ContourGraphCut}},
                    "how a zone's boundary is closed (see README)")
            .number("boundary.contour_bias", &O::contour_bias, 0.0, 1.0, "capacity factor of the feature contour's edges")
            .flag("contour.required", &O::contour_required,
                  "with a contour method, drop a cutting point whose zone has no surviving contour (false: cut without one)")
            .choice("boundary.weight", &O::weight, edge_weight_names(), "edge weight of the graph cut")
            .flag("zone.footprint", &O::zone_footprint,
                  "limit a zone to faces that project onto the cross-section's connected piece (false: a ball of zone.radius_scale radii)")
            .number("zone.footprint_margin", &O::footprint_margin, 0.0, 100.0,
                    "voxels beyond d (zone.scale times max(zone.sigma voxels, mean edge)) that a face may project off that piece");
    return keys;
}

ParamSchema boundary_schema() { return boundary_keys().schema(); }

double zone_half_width(const BoundaryOptions& o, double voxel_size, double mean_edge) {
    return o.zone_scale * std::max(o.zone_sigma * voxel_size, mean_edge);
}
void BoundaryOptions::validate() const { boundary_keys().validate(*this); }
BoundaryOptions boundary_options(const Config& c) { return boundary_keys().read(c); }

BoundaryMesh prepare_boundary_mesh(const TriMesh& mesh, EdgeWeight weight, double orientation, const WeightOptions& weights) {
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
        bm.mean_edge = std::accumulate(bm.edge_length.begin(), bm.edge_length.end(), 0.0) / static_cast<double>(bm.edge_length.size());
    bm.vertex_ring.resize(mesh.n_vertices());
    for (const auto v : mesh.vertices())
        for (const auto u : mesh.vv_range(v)) bm.vertex_ring[static_cast<std::size_t>(v.idx())].push_back(u.idx());
    bm.kappa = normalized_min_curvature(principal_curvatures(mesh, orientation));
    bm.weight = edge_weights(mesh, weight, weights);
    return bm;
}

namespace {

Boundary boundary_of_zones(const BoundaryMesh& bm, const Labels& labels, const std::vector<ZoneRequest>& zones,
                           const BoundaryOptions& o) {
    Boundary out;
    const std::size_t nf = bm.centroid.size();
    SKELSEG_ASSERT(labels.size() == nf && !zones.empty(), "one label per face and at least one zone");
    auto fail = [&](std::string why) {
        out.ok = false;
        out.reason = std::move(why);
        return out;
    };
    const TriMesh& mesh = *bm.mesh;
    auto vpos = [&](int v) { return vec(mesh.point(mesh.vertex_handle(static_cast<unsigned>(v)))); };
    const bool use_contour = o.method != BoundaryMethod::GraphCut;

    // node: −1 not in the graph; otherwise its index. tie: +1 source, −1 sink, 0 free.
    std::vector<int> node(nf, -1);
    std::vector<int> faces;  // graph faces in node order
    std::vector<int> tie;
    std::vector<std::uint8_t> contour_vertex(bm.kappa.size(), 0);
    for (const ZoneRequest& z : zones) {
        ZoneResult zr;
        const Eigen::Vector3d n = z.to_part.normalized();
        auto s = [&](std::size_t f) { return (bm.centroid[f] - z.center).dot(n); };
        // The seed: the face across the plane nearest the centre.
        int seed = -1;
        double best = 0.0;
        for (std::size_t f = 0; f < nf; ++f) {
            double lo = 1e300, hi = -1e300;
            for (int v : bm.face_vertices[f]) {
                const double sv = (vpos(v) - z.center).dot(n);
                lo = std::min(lo, sv);
                hi = std::max(hi, sv);
            }
            if (lo > 0.0 || hi < 0.0) continue;
            const double dist = (bm.centroid[f] - z.center).squaredNorm();
            if (seed < 0 || dist < best) {
                seed = static_cast<int>(f);
                best = dist;
            }
        }
        if (seed < 0) return fail("the cutting plane misses the mesh");
        const int region = labels[static_cast<std::size_t>(seed)];
        if (out.region >= 0 && region != out.region) return fail("the zones of one cut lie in different parts");
        out.region = region;
        const double reach = o.zone_radius_scale * z.radius + z.half_width;
        auto in_ball = [&](std::size_t f) {
            return z.around_section ? z.around_section(bm.centroid[f]) : (bm.centroid[f] - z.center).norm() <= reach;
        };
        // The zone: flood within the slab, the ball and the region.
        std::vector<int> zone{seed};
        std::vector<std::uint8_t> in_zone(nf, 0);
        in_zone[static_cast<std::size_t>(seed)] = 1;
        for (std::size_t q = 0; q < zone.size(); ++q)
            for (int g : bm.face_across[static_cast<std::size_t>(zone[q])]) {
                if (g < 0 || in_zone[static_cast<std::size_t>(g)] || labels[static_cast<std::size_t>(g)] != region) continue;
                const auto gi = static_cast<std::size_t>(g);
                if (std::abs(s(gi)) > z.half_width || !in_ball(gi)) continue;
                in_zone[gi] = 1;
                zone.push_back(g);
            }
        std::sort(zone.begin(), zone.end());
        bool any_source = false, any_sink = false;
        for (int f : zone) {
            const auto fi = static_cast<std::size_t>(f);
            if (node[fi] >= 0) return fail("two zones of one cut overlap");
            node[fi] = static_cast<int>(faces.size());
            faces.push_back(f);
            tie.push_back(0);
        }
        for (int f : zone)
            for (int g : bm.face_across[static_cast<std::size_t>(f)]) {
                if (g < 0 || in_zone[static_cast<std::size_t>(g)] || labels[static_cast<std::size_t>(g)] != region) continue;
                const auto gi = static_cast<std::size_t>(g);
                const double sg = s(gi);
                // Beyond the part-side plane: the part. Beyond the other plane, or in the slab but
                // beyond the ball (the surface the section spreads into, away from the part): the rest.
                const int t = sg > z.half_width ? 1 : -1;
                if (node[gi] >= 0) {
                    if (tie[static_cast<std::size_t>(node[gi])] != t) return fail("two zones of one cut overlap");
                    continue;
                }
                node[gi] = static_cast<int>(faces.size());
                faces.push_back(g);
                tie.push_back(t);
                any_source |= t > 0;
                any_sink |= t < 0;
            }
        if (!any_source || !any_sink) return fail("the zone does not span the part (no faces beyond one of its planes)");

        // Feature contours: concave vertices of the zone, connected pieces, thinned.
        if (use_contour) {
            std::vector<int> concave;
            std::vector<std::uint8_t> is_concave(bm.kappa.size(), 0);
            for (int f : zone)
                for (int v : bm.face_vertices[static_cast<std::size_t>(f)])
                    if (bm.kappa[static_cast<std::size_t>(v)] < o.contour_threshold && !is_concave[static_cast<std::size_t>(v)]) {
                        is_concave[static_cast<std::size_t>(v)] = 1;
                        concave.push_back(v);
                    }
            std::sort(concave.begin(), concave.end());
            std::vector<std::uint8_t> seen(bm.kappa.size(), 0);
            for (int v0 : concave) {
                if (seen[static_cast<std::size_t>(v0)]) continue;
                std::vector<int> piece{v0};
                seen[static_cast<std::size_t>(v0)] = 1;
                for (std::size_t q = 0; q < piece.size(); ++q)
                    for (int u : bm.vertex_ring[static_cast<std::size_t>(piece[q])])
                        if (is_concave[static_cast<std::size_t>(u)] && !seen[static_cast<std::size_t>(u)]) {
                            seen[static_cast<std::size_t>(u)] = 1;
                            piece.push_back(u);
                        }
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
                    (zr.used_contour < 0 || zr.contours[c].size() > zr.contours[static_cast<std::size_t>(zr.used_contour)].size()))
                    zr.used_contour = static_cast<int>(c);
            if (zr.used_contour >= 0)
                for (int v : zr.contours[static_cast<std::size_t>(zr.used_contour)]) contour_vertex[static_cast<std::size_t>(v)] = 1;
            else if (z.require_contour && o.contour_required) {
                out.zones.push_back(std::move(zr));
                return fail("no feature contour in the zone survives the angle test");
            }
        }
        zr.faces = std::move(zone);
        out.zones.push_back(std::move(zr));
    }

    // The min cut over the graph faces.
    CutGraph g;
    g.nodes = faces.size();
    for (std::size_t a = 0; a < faces.size(); ++a) {
        const auto f = static_cast<std::size_t>(faces[a]);
        if (tie[a] > 0) g.sources.push_back(static_cast<int>(a));
        if (tie[a] < 0) g.sinks.push_back(static_cast<int>(a));
        for (int k = 0; k < 3; ++k) {
            const int h = bm.face_across[f][static_cast<std::size_t>(k)];
            if (h < 0 || node[static_cast<std::size_t>(h)] < 0 || h < faces[a]) continue;
            const int e = bm.face_edges[f][static_cast<std::size_t>(k)];
            const auto ei = static_cast<std::size_t>(e);
            const auto [va, vb] = bm.edge_vertices[ei];
            double cap;
            if (o.method == BoundaryMethod::Contour) {
                const double kap = 0.5 * (bm.kappa[static_cast<std::size_t>(va)] + bm.kappa[static_cast<std::size_t>(vb)]);
                cap = bm.edge_length[ei] / (1.0 + std::max(0.0, -kap));
            } else {
                cap = bm.weight[ei];
            }
            if (contour_vertex[static_cast<std::size_t>(va)] && contour_vertex[static_cast<std::size_t>(vb)]) cap *= o.contour_bias;
            g.edges.emplace_back(static_cast<int>(a), node[static_cast<std::size_t>(h)]);
            g.capacity.push_back(cap);
        }
    }
    const CutResult cut = min_cut(g);
    out.cut_value = cut.value;

    // The part: flood from the source side over the region, never entering a sink-side face;
    // the rest: flood from the sink side likewise. A face both reach means the zones leak.
    std::vector<int> side(nf, 0);  // +1 / −1 for graph faces
    for (std::size_t a = 0; a < faces.size(); ++a) side[static_cast<std::size_t>(faces[a])] = cut.source_side[a] ? 1 : -1;
    auto flood = [&](int want) {
        std::vector<std::uint8_t> reached(nf, 0);
        std::vector<int> queue;
        for (int f : faces)
            if (side[static_cast<std::size_t>(f)] == want) {
                reached[static_cast<std::size_t>(f)] = 1;
                queue.push_back(f);
            }
        for (std::size_t q = 0; q < queue.size(); ++q)
            for (int h : bm.face_across[static_cast<std::size_t>(queue[q])]) {
                if (h < 0 || reached[static_cast<std::size_t>(h)] || labels[static_cast<std::size_t>(h)] != out.region) continue;
                if (side[static_cast<std::size_t>(h)] == -want) continue;
                reached[static_cast<std::size_t>(h)] = 1;
                queue.push_back(h);
            }
        return reached;
    };
    const auto part = flood(1), rest = flood(-1);
    for (std::size_t f = 0; f < nf; ++f)
        if (part[f] && rest[f]) {
            out.leaks = true;
            return fail("the cut does not separate the part (its boundary is not closed around it)");
        }
    for (std::size_t f = 0; f < nf; ++f)
        if (part[f]) {
            out.part_faces.push_back(static_cast<int>(f));
            out.part_area += bm.face_area[f];
        }
    // Each piece must be one connected piece of surface.
    auto connected = [&](const std::vector<std::uint8_t>& in) {
        int start = -1;
        std::size_t total = 0;
        for (std::size_t f = 0; f < nf; ++f)
            if (in[f]) {
                ++total;
                if (start < 0) start = static_cast<int>(f);
            }
        if (start < 0) return false;
        std::vector<std::uint8_t> seen(nf, 0);
        std::vector<int> queue{start};
        seen[static_cast<std::size_t>(start)] = 1;
        for (std::size_t q = 0; q < queue.size(); ++q)
            for (int h : bm.face_across[static_cast<std::size_t>(queue[q])])
                if (h >= 0 && in[static_cast<std::size_t>(h)] && !seen[static_cast<std::size_t>(h)]) {
                    seen[static_cast<std::size_t>(h)] = 1;
                    queue.push_back(h);
                }
        return queue.size() == total;
    };
    std::vector<std::uint8_t> rest_all(nf, 0);
    for (std::size_t f = 0; f < nf; ++f) rest_all[f] = labels[f] == out.region && !part[f];
    if (!connected(part) || !connected(rest_all)) return fail("the cut leaves a piece in more than one connected part");

    // The boundary: edges between the two pieces, as closed loops.
    std::vector<std::vector<int>> incident(bm.kappa.size());
    for (std::size_t f = 0; f < nf; ++f) {
        if (!part[f]) continue;
        for (int k = 0; k < 3; ++k) {
            const int h = bm.face_across[f][static_cast<std::size_t>(k)];
            if (h < 0 || !rest_all[static_cast<std::size_t>(h)]) continue;
            const int e = bm.face_edges[f][static_cast<std::size_t>(k)];
            out.cut_edges.push_back(e);
        }
    }
    std::sort(out.cut_edges.begin(), out.cut_edges.end());
    out.cut_edges.erase(std::unique(out.cut_edges.begin(), out.cut_edges.end()), out.cut_edges.end());
    if (out.cut_edges.empty()) return fail("the cut is empty");
    double strength = 0.0;
    std::size_t strength_n = 0;
    for (int e : out.cut_edges) {
        const auto [a, b] = bm.edge_vertices[static_cast<std::size_t>(e)];
        incident[static_cast<std::size_t>(a)].push_back(e);
        incident[static_cast<std::size_t>(b)].push_back(e);
        out.cut_length += bm.edge_length[static_cast<std::size_t>(e)];
    }
    for (std::size_t v = 0; v < incident.size(); ++v) {
        if (incident[v].empty()) continue;
        if (incident[v].size() % 2) return fail("the boundary is not a closed loop");
        strength += bm.kappa[v];
        ++strength_n;
    }
    out.strength = strength / static_cast<double>(strength_n);
    // Walk the loops (a vertex of even degree > 2 is passed through once per pair).
    std::vector<std::uint8_t> used(bm.edge_length.size(), 0);
    for (int e0 : out.cut_edges) {
        if (used[static_cast<std::size_t>(e0)]) continue;
        std::vector<int> loop;
        int v = bm.edge_vertices[static_cast<std::size_t>(e0)][0];
        const int start = v;
        int e = e0;
        while (e >= 0) {
            used[static_cast<std::size_t>(e)] = 1;
            loop.push_back(v);
            const auto [a, b] = bm.edge_vertices[static_cast<std::size_t>(e)];
            v = a == v ? b : a;
            e = -1;
            if (v == start) break;
            for (int x : incident[static_cast<std::size_t>(v)])
                if (!used[static_cast<std::size_t>(x)]) {
                    e = x;
                    break;
                }
        }
        out.loops.push_back(std::move(loop));
    }
    if (out.loops.size() != zones.size())
        return fail("the boundary has " + std::to_string(out.loops.size()) + " loops where " + std::to_string(zones.size()) +
                    " were cut");
    out.ok = true;
    return out;
}

}  // namespace

Boundary find_boundary(const BoundaryMesh& bm, const Labels& labels, const std::vector<ZoneRequest>& zones,
                       const BoundaryOptions& o) {
    o.validate();
    Boundary bd = boundary_of_zones(bm, labels, zones, o);
    const bool limited = std::any_of(zones.begin(), zones.end(), [](const ZoneRequest& z) { return bool(z.around_section); });
    if (bd.ok || !limited) return bd;
    std::vector<ZoneRequest> balls = zones;
    for (auto& z : balls) z.around_section = {};
    Boundary retry = boundary_of_zones(bm, labels, balls, o);
    return retry.ok ? retry : bd;
}

std::vector<std::array<int, 2>> zone_outline(const BoundaryMesh& bm, const std::vector<ZoneResult>& zones) {
    std::vector<std::array<int, 2>> outline;
    for (const auto& z : zones)
        for (int f : z.faces)
            for (std::size_t e = 0; e < 3; ++e) {
                const int g = bm.face_across[static_cast<std::size_t>(f)][e];
                if (g >= 0 && std::binary_search(z.faces.begin(), z.faces.end(), g)) continue;
                outline.push_back(bm.edge_vertices[static_cast<std::size_t>(bm.face_edges[static_cast<std::size_t>(f)][e])]);
            }
    return outline;
}

}  // namespace skelseg
