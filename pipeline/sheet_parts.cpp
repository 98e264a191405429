#include "pipeline/sheet_parts.hpp"

#include "core/errors.hpp"
#include "graphcut/salience.hpp"

#include <algorithm>
#include <numeric>

namespace skelseg {
namespace {

using Flags = std::vector<std::uint8_t>;

Eigen::Vector3d point_of(const TriMesh& mesh, int v) {
    const auto& p = mesh.point(mesh.vertex_handle(static_cast<unsigned>(v)));
    return {p[0], p[1], p[2]};
}

// The edge-connected pieces of the marked faces, each sorted, in the order of their first face.
std::vector<std::vector<int>> pieces_of(const BoundaryMesh& bm, const Flags& in) {
    std::vector<std::vector<int>> pieces;
    Flags seen(in.size(), 0);
    for (std::size_t f0 = 0; f0 < in.size(); ++f0) {
        if (!in[f0] || seen[f0]) continue;
        std::vector<int> piece{static_cast<int>(f0)};
        seen[f0] = 1;
        for (std::size_t q = 0; q < piece.size(); ++q)
            for (int h : bm.face_across[static_cast<std::size_t>(piece[q])])
                if (h >= 0 && in[static_cast<std::size_t>(h)] && !seen[static_cast<std::size_t>(h)]) {
                    seen[static_cast<std::size_t>(h)] = 1;
                    piece.push_back(h);
                }
        std::sort(piece.begin(), piece.end());
        pieces.push_back(std::move(piece));
    }
    return pieces;
}

double area_of(const BoundaryMesh& bm, const std::vector<int>& faces) {
    double a = 0.0;
    for (int f : faces) a += bm.face_area[static_cast<std::size_t>(f)];
    return a;
}

// The cut's graph for one sheet piece: the piece (tied to the part), the region's faces reached
// from it without entering a body face (free), and the body faces bordering those (tied to the
// rest). `faces` and `tie` as find_boundary_between takes them.
void sheet_graph(const BoundaryMesh& bm, const Labels& labels, int region, const std::vector<int>& piece,
                 const Flags& body, std::vector<int>& faces, std::vector<int>& tie) {
    faces.clear();
    tie.clear();
    std::vector<int> node_tie(labels.size(), 2);  // 2: not in the graph
    for (int f : piece) {
        node_tie[static_cast<std::size_t>(f)] = 1;
        faces.push_back(f);
        tie.push_back(1);
    }
    for (std::size_t q = 0; q < faces.size(); ++q) {
        if (tie[q] < 0) continue;
        for (int h : bm.face_across[static_cast<std::size_t>(faces[q])]) {
            if (h < 0 || labels[static_cast<std::size_t>(h)] != region || node_tie[static_cast<std::size_t>(h)] != 2)
                continue;
            const int t = body[static_cast<std::size_t>(h)] ? -1 : 0;
            node_tie[static_cast<std::size_t>(h)] = t;
            faces.push_back(h);
            tie.push_back(t);
        }
    }
}

// The record of one sheet cut: where its loop lies, pointing into the part.
CutRecord sheet_record(const BoundaryMesh& bm, const Boundary& bd, int level) {
    CutRecord rec;
    rec.level = level;
    rec.kind = CutKind::Sheet;
    rec.part_area = bd.part_area;
    rec.cut_length = bd.cut_length;
    rec.strength = bd.strength;
    rec.protrusion = protrusion(bd);
    Eigen::Vector3d at = Eigen::Vector3d::Zero(), part = Eigen::Vector3d::Zero();
    std::size_t n = 0;
    for (const auto& loop : bd.loops)
        for (int v : loop) {
            at += point_of(*bm.mesh, v);
            ++n;
        }
    if (n > 0) at /= static_cast<double>(n);
    for (int f : bd.part_faces)
        part += bm.face_area[static_cast<std::size_t>(f)] * bm.centroid[static_cast<std::size_t>(f)];
    if (bd.part_area > 0) part /= bd.part_area;
    rec.position = at;
    rec.to_part = (part - at).norm() > 0 ? Eigen::Vector3d((part - at).normalized()) : Eigen::Vector3d::UnitX();
    return rec;
}

}  // namespace

std::vector<double> face_medial_radius(const BoundaryMesh& bm, const InteriorVolume& volume, double orientation,
                                       const Labels& labels, int region) {
    std::vector<Eigen::Vector3d> points(bm.mesh->n_vertices());
    for (std::size_t v = 0; v < points.size(); ++v) points[v] = point_of(*bm.mesh, static_cast<int>(v));
    std::vector<std::uint8_t> in_region(labels.size(), 0);
    for (std::size_t f = 0; f < labels.size(); ++f) in_region[f] = labels[f] == region ? 1 : 0;
    return triangle_medial_radius(volume, points, bm.face_vertices, orientation, in_region);
}

namespace {

// The sheet and body flags of region `region`'s faces (see cut_sheet_parts); r = 0: the voxels
// do not hold the face, neither.
void classify(const std::vector<double>& r, const Labels& labels, int region, double reference, const SheetParts& o,
              Flags& sheet, Flags& body) {
    sheet.assign(labels.size(), 0);
    body.assign(labels.size(), 0);
    for (std::size_t f = 0; f < labels.size(); ++f) {
        if (labels[f] != region || r[f] <= 0) continue;
        sheet[f] = r[f] <= o.thin * reference ? 1 : 0;
        body[f] = r[f] >= o.thick * reference ? 1 : 0;
    }
}

// The edge-connected pieces of sheet faces of at least `min_area`, largest first (ties: in the
// order of their first face).
std::vector<std::vector<int>> pieces_by_area(const BoundaryMesh& bm, const Flags& sheet, double min_area) {
    std::vector<std::vector<int>> pieces = pieces_of(bm, sheet);
    std::vector<double> area(pieces.size());
    for (std::size_t p = 0; p < pieces.size(); ++p) area[p] = area_of(bm, pieces[p]);
    std::vector<std::size_t> order(pieces.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return area[a] > area[b]; });
    std::vector<std::vector<int>> out;
    for (std::size_t p : order)
        if (area[p] >= min_area) out.push_back(std::move(pieces[p]));
    return out;
}

// One piece's cut: its record, and its part labelled `label` when kept.
CutRecord try_piece(const BoundaryMesh& bm, Labels& labels, int region, const std::vector<int>& piece,
                    const Flags& body, const SegmentOptions& o, int level, int label) {
    std::vector<int> faces, tie;
    sheet_graph(bm, labels, region, piece, body, faces, tie);
    const Boundary bd = find_boundary_between(bm, labels, region, faces, tie, o.boundary);
    CutRecord rec = sheet_record(bm, bd, level);
    if (!bd.ok) {
        rec.reason = bd.reason;
        return rec;
    }
    double region_area = 0.0;
    for (std::size_t f = 0; f < labels.size(); ++f)
        if (labels[f] == region) region_area += bm.face_area[f];
    rec.reason = 2.0 * bd.part_area > region_area ? "the sheet's side is larger than the body it hangs off"
                                                  : salience_failure(bd, bm.total_area, false, o.salience);
    if (!rec.reason.empty()) return rec;
    rec.accepted = true;
    rec.label = label;
    rec.loops = bd.loops;
    rec.loop_open = bd.open;
    for (int f : bd.part_faces) labels[static_cast<std::size_t>(f)] = label;
    return rec;
}

}  // namespace

int cut_sheet_parts(const BoundaryMesh& bm, const InteriorVolume& volume, const WholeMesh& whole,
                    const SegmentOptions& o, int level, Labels& labels, int next_label, std::vector<CutRecord>& cuts,
                    double& largest_world) {
    largest_world = 0.0;
    if (!o.sheet.enable) return next_label;
    if (!(o.sheet.thin < o.sheet.thick))
        throw ConfigError("sheet.thin must be below sheet.thick (a sheet is thinner than the body it hangs off)");
    constexpr int kRegion = 0;
    const std::vector<double> r = face_medial_radius(bm, volume, whole.orientation >= 0 ? 1.0 : -1.0, labels, kRegion);
    const double largest = r.empty() ? 0.0 : *std::max_element(r.begin(), r.end());
    const double voxel = volume.mask.geom.voxel_size;
    largest_world = largest * voxel;
    // Against the whole mesh's body: deeper in the hierarchy a part's own largest radius would
    // make the rim of a part that is itself a sheet (a fin cut off by the skeleton) a sheet of it.
    const double reference = whole.medial_radius > 0 ? whole.medial_radius / voxel : largest;
    if (!(reference > 0)) return next_label;
    Flags sheet, body;
    classify(r, labels, kRegion, reference, o.sheet, sheet, body);
    // A piece of sheet smaller than salience.min_area of the whole mesh is no part: deeper in the
    // hierarchy a part's own area would let ever smaller pieces of its tips through.
    const double min_piece = o.salience.min_area * (whole.area > 0 ? whole.area : bm.total_area);
    for (const auto& piece : pieces_by_area(bm, sheet, min_piece)) {
        if (labels[static_cast<std::size_t>(piece[0])] != kRegion) continue;  // cut off with an earlier piece
        cuts.push_back(try_piece(bm, labels, kRegion, piece, body, o, level, next_label));
        if (cuts.back().accepted) ++next_label;
    }
    return next_label;
}

}  // namespace skelseg
