#include "skeleton/critical_points.hpp"

#include "core/config.hpp"
#include "core/point_index.hpp"
#include "core/union_find.hpp"
#include "skeleton/field_sampler.hpp"

#include <tbb/parallel_for.h>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <optional>
#include <unordered_map>

namespace skelseg {
namespace {

// Sign test over the 8 corner vectors: each component not all > 0 and not all < 0.
bool straddles(const std::array<Eigen::Vector3d, 8>& c) {
    for (int a = 0; a < 3; ++a) {
        bool pos = true, neg = true;
        for (const auto& v : c) {
            pos = pos && v[a] > 0;
            neg = neg && v[a] < 0;
        }
        if (pos || neg) return false;
    }
    return true;
}

// The field within one cell, its eight corner forces at hand (FieldSampler::at's index and
// bounds arithmetic skipped); FieldSampler::at outside it. The same operations in the same order
// as FieldSampler::at, so the same doubles: a cell's refinement samples inside it, Newton's
// steps and differences now and then outside.
class CellSampler {
public:
    CellSampler(const FieldSampler& s, int i, int j, int k, const std::array<Eigen::Vector3d, 8>& corners)
        : s_(s), i_(i), j_(j), k_(k), corners_(corners) {}
    Eigen::Vector3d at(const Eigen::Vector3d& p) const {
        if (static_cast<int>(std::floor(p.x())) != i_ || static_cast<int>(std::floor(p.y())) != j_ ||
            static_cast<int>(std::floor(p.z())) != k_)
            return s_.at(p);
        const double u = p.x() - i_, v = p.y() - j_, w = p.z() - k_;
        Eigen::Vector3d out = Eigen::Vector3d::Zero();
        for (int c = 0; c < 8; ++c)
            out += FieldSampler::corner_weight(c, u, v, w) * corners_[static_cast<std::size_t>(c)];
        return out;
    }
    Eigen::Matrix3d jacobian(const Eigen::Vector3d& p, double h) const {
        return FieldSampler::central_jacobian(*this, p, h);
    }

private:
    const FieldSampler& s_;
    int i_, j_, k_;
    const std::array<Eigen::Vector3d, 8>& corners_;
};

template <class Sampler>
std::optional<Eigen::Vector3d> newton(const Sampler& s, const Eigen::Vector3d& lo, double size) {
    Eigen::Vector3d p = lo + Eigen::Vector3d::Constant(size / 2);
    const double h = std::max(size * 1e-3, 1e-7);
    for (int it = 0; it < 30; ++it) {
        const Eigen::Vector3d f = s.at(p);
        if (f.norm() < 1e-9) return p;
        const Eigen::Matrix3d J = s.jacobian(p, h);
        Eigen::FullPivLU<Eigen::Matrix3d> lu(J);
        // A singular Jacobian: the field is constant along some direction, as across a sheet so
        // thin that its force has no normal component at all (a symmetry plane's exact zeros):
        // the least-norm step, which leaves the point where it is along that direction.
        p -= lu.isInvertible() ? Eigen::Vector3d(lu.solve(f))
                               : Eigen::Vector3d(Eigen::CompleteOrthogonalDecomposition<Eigen::Matrix3d>(J).solve(f));
        if ((p - lo).minCoeff() < -1e-9 || (p - lo).maxCoeff() > size + 1e-9) return std::nullopt;
    }
    return s.at(p).norm() < 1e-6 ? std::optional<Eigen::Vector3d>(p) : std::nullopt;
}

// Every critical point of a cell: Newton from the centre of each sub-cell that still passes the
// sign test, subdividing where it fails. The first `min_depth` levels subdivide whether or not
// Newton converges, so that a cell holding two critical points (a saddle beside a node, common
// at symmetry centres) gives both rather than the one Newton finds from the cell's centre.
template <class Sampler>
void refine(const Sampler& s, const Eigen::Vector3d& lo, double size, int depth, const CriticalPointOptions& o,
            std::vector<Eigen::Vector3d>& out, int& budget) {
    if (--budget < 0) return;
    if (depth >= o.min_depth)
        if (auto p = newton(s, lo, size)) {
            out.push_back(*p);
            return;
        }
    if (depth >= o.max_depth) return;
    const double half = size / 2;
    // The sub-cells' corners: the 3 × 3 × 3 lattice lo + half · (0, 1, 2), each point sampled once.
    // Along an axis a sub-cell's corner is (lo + half · c) + half · q for c, q in {0, 1}: index 0 is
    // (c, q) = (0, 0), 2 is (1, 1), and the two ways to 1 give the same double (one term is an
    // exact zero), so lattice index x is taken as c = x / 2, q = x − c.
    std::array<Eigen::Vector3d, 27> lattice;
    for (int z = 0; z < 3; ++z)
        for (int y = 0; y < 3; ++y)
            for (int x = 0; x < 3; ++x) {
                const Eigen::Vector3d sub = lo + half * Eigen::Vector3d(x >> 1, y >> 1, z >> 1);
                const int at = 9 * z + 3 * y + x;
                lattice[static_cast<std::size_t>(at)] =
                    s.at(sub + half * Eigen::Vector3d(x - (x >> 1), y - (y >> 1), z - (z >> 1)));
            }
    for (int c = 0; c < 8; ++c) {
        const int cx = c & 1, cy = c >> 1 & 1, cz = c >> 2 & 1;
        const Eigen::Vector3d sub = lo + half * Eigen::Vector3d(cx, cy, cz);
        std::array<Eigen::Vector3d, 8> corners;
        for (int q = 0; q < 8; ++q) {
            const int at = 9 * (cz + (q >> 2 & 1)) + 3 * (cy + (q >> 1 & 1)) + cx + (q & 1);
            corners[static_cast<std::size_t>(q)] = lattice[static_cast<std::size_t>(at)];
        }
        if (straddles(corners)) refine(s, sub, half, depth + 1, o, out, budget);
    }
}

}  // namespace

const char* to_string(CriticalType t) {
    switch (t) {
        case CriticalType::Attracting:
            return "attracting";
        case CriticalType::Repelling:
            return "repelling";
        case CriticalType::Saddle:
            return "saddle";
        case CriticalType::Reversal:
            return "reversal";
    }
    return "?";
}

void CriticalPointOptions::validate() const {
    check_range("critical points max_depth", max_depth, 0, 40);
    check_range("critical points min_depth", min_depth, 0, std::min(4, max_depth));
    check_range("critical points cell_budget", cell_budget, 1, 1 << 24);
    check_range("critical points merge_distance", merge_distance, 0.0, 2.0);
}

namespace {

// The critical point at p: its Jacobian's eigenvalues in ascending order, with unit eigenvectors,
// and its type from their signs.
CriticalPoint classify(const FieldSampler& s, const Eigen::Vector3d& p) {
    CriticalPoint cp;
    cp.position = p;
    Eigen::EigenSolver<Eigen::Matrix3d> es(s.jacobian(p, 1e-3));
    std::array<int, 3> order = {0, 1, 2};
    const Eigen::Vector3d re = es.eigenvalues().real();
    std::sort(order.begin(), order.end(), [&](int x, int y) { return re[x] < re[y]; });
    for (int q = 0; q < 3; ++q) {
        cp.eigenvalues[q] = re[order[static_cast<std::size_t>(q)]];
        Eigen::Vector3d vec = es.eigenvectors().col(order[static_cast<std::size_t>(q)]).real();
        const double n = vec.norm();
        cp.eigenvectors.col(q) = n > 0 ? Eigen::Vector3d(vec / n) : Eigen::Vector3d::Zero();
    }
    // An eigenvalue within round-off of zero (a direction the field is constant along) is
    // neither inflow nor outflow: a node that repels in a plane and is neutral across it (the
    // middle of a thin sheet) is a saddle, whose outflow traces follow the sheet.
    const double neutral = 1e-9 * cp.eigenvalues.cwiseAbs().maxCoeff();
    const int positive = (cp.eigenvalues.array() > neutral).count();
    cp.type = positive == 0 ? CriticalType::Attracting : positive == 3 ? CriticalType::Repelling : CriticalType::Saddle;
    return cp;
}

// The critical points in the cell with lowest corner (i, j, k), when all its corners are
// interior and the field straddles zero on them.
void cell_critical_points(const ForceField& field, const FieldSampler& s, int i, int j, int k,
                          const CriticalPointOptions& o, std::vector<CriticalPoint>& out) {
    const GridGeometry& g = field.geom;
    std::array<Eigen::Vector3d, 8> corners;
    for (int c = 0; c < 8; ++c) {
        const std::size_t v = g.index(i + (c & 1), j + (c >> 1 & 1), k + (c >> 2 & 1));
        if (field.interior[v] == 0) return;
        corners[static_cast<std::size_t>(c)] = field.force[v].cast<double>();
    }
    if (!straddles(corners)) return;
    std::vector<Eigen::Vector3d> found;
    int budget = o.cell_budget;
    refine(CellSampler(s, i, j, k, corners), Eigen::Vector3d(i, j, k), 1.0, 0, o, found, budget);
    for (const auto& p : found) out.push_back(classify(s, p));
}

// Merges clusters of points of one type closer than merge_distance (single linkage, in cell
// order) into the cluster's first point. Two saddles a fraction of a voxel apart are one feature
// of the field resolved twice; kept apart, each one's trace ends on the other and makes a false
// ring. A saddle beside a node of another type is kept: in a limb one or two voxels thick the
// narrowing and the bulge it leads to are that close and both matter.
std::vector<CriticalPoint> merge_clusters(const std::vector<CriticalPoint>& found, double merge_distance) {
    UnionFind uf(found.size());
    std::vector<Eigen::Vector3d> positions(found.size());
    for (std::size_t i = 0; i < found.size(); ++i) positions[i] = found[i].position;
    const PointIndex<std::size_t> index(positions);
    for (std::size_t i = 0; i < found.size(); ++i)
        index.for_each_within(found[i].position, merge_distance, [&](std::size_t j, const Eigen::Vector3d& q) {
            if (j < i && found[j].type == found[i].type && (q - found[i].position).norm() < merge_distance)
                uf.unite(i, j);
        });
    std::vector<long> chosen(found.size(), -1);  // per cluster root: its first point
    for (std::size_t i = 0; i < found.size(); ++i)
        if (chosen[uf.find(i)] < 0) chosen[uf.find(i)] = static_cast<long>(i);
    std::vector<CriticalPoint> all;
    for (std::size_t i = 0; i < found.size(); ++i)
        if (chosen[uf.find(i)] == static_cast<long>(i)) all.push_back(found[i]);
    return all;
}

}  // namespace

std::vector<CriticalPoint> find_critical_points(const ForceField& field, const CriticalPointOptions& o) {
    o.validate();
    const GridGeometry& g = field.geom;
    const FieldSampler s(field);
    const int nx = g.dims[0] - 1, ny = g.dims[1] - 1, nz = g.dims[2] - 1;
    std::vector<std::vector<CriticalPoint>> per_slice(static_cast<std::size_t>(std::max(nz, 0)));
    tbb::parallel_for(0, std::max(nz, 0), [&](int k) {
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i)
                cell_critical_points(field, s, i, j, k, o, per_slice[static_cast<std::size_t>(k)]);
    });
    std::vector<CriticalPoint> found;
    for (auto& v : per_slice)
        for (auto& cp : v) found.push_back(cp);
    return merge_clusters(found, o.merge_distance);
}

}  // namespace skelseg
