#include "voxel/section.hpp"
#include "voxel/detail/section.hpp"
#include "voxel/distance.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>
#include <tuple>
#include <utility>

namespace skelseg {
namespace {

constexpr double kLattice = 0.5;  // plane sampling, voxels

}  // namespace

namespace {

// In-plane lattice steps (kLattice voxels) of the plane with normal n.
std::pair<Eigen::Vector3d, Eigen::Vector3d> plane_steps(const Eigen::Vector3d& n) {
    const Eigen::Vector3d nn = n.normalized();
    const Eigen::Vector3d helper = std::abs(nn.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d u = nn.cross(helper).normalized();
    return {u * kLattice, nn.cross(u) * kLattice};
}

// Flood of the lattice cells (a, b) of the plane through p spanned by the steps u, v whose
// voxel is interior, from (0, 0), 4-connected, within |a|, |b| ≤ m (the grid's diagonal).
// Scanline: each row's run is filled whole, and the rows beside it are scanned over the run for
// the runs to fill next; each cell is sampled once.
class SectionFlood {
public:
    SectionFlood(const InteriorMask& mask, const Eigen::Vector3d& p, const Eigen::Vector3d& u, const Eigen::Vector3d& v)
        : mask_(mask), p_(p), u_(u), v_(v), scratch_(scratch()) {
        const auto& d = mask.geom.dims;
        m_ = static_cast<int>(
                 std::ceil(std::sqrt(double(d[0]) * d[0] + double(d[1]) * d[1] + double(d[2]) * d[2]) / kLattice)) +
             1;
        side_ = 2 * m_ + 1;
        const auto cells = static_cast<std::size_t>(side_) * static_cast<std::size_t>(side_);
        if (scratch_.state.size() < cells) scratch_.state.assign(cells, Unknown);
        scratch_.seeds.clear();
        scratch_.touched.clear();
    }
    SectionFlood(const SectionFlood&) = delete;
    SectionFlood& operator=(const SectionFlood&) = delete;
    ~SectionFlood() {
        for (std::size_t id : scratch_.touched) scratch_.state[id] = Unknown;
    }

    //! Calls visit(a, b) for each cell of the piece through (0, 0) and returns how many.
    template <class Visit>
    std::size_t run(Visit&& visit) {
        if (!inside(0, 0)) return 0;
        scratch_.seeds.push_back(cell(0, 0));
        std::size_t count = 0;
        while (!scratch_.seeds.empty()) {
            const std::size_t c = scratch_.seeds.back();
            scratch_.seeds.pop_back();
            if (scratch_.state[c] == Filled) continue;
            const int a = static_cast<int>(c % static_cast<std::size_t>(side_)) - m_;
            const int b = static_cast<int>(c / static_cast<std::size_t>(side_)) - m_;
            const auto [lo, hi] = run_through(a, b);
            for (int x = lo; x <= hi; ++x) {
                scratch_.state[cell(x, b)] = Filled;
                visit(x, b);
            }
            count += static_cast<std::size_t>(hi - lo + 1);
            seed_row(lo, hi, b - 1);
            seed_row(lo, hi, b + 1);
        }
        return count;
    }

private:
    enum : std::uint8_t { Unknown = 0, Filled = 1, Outside = 2, Inside = 3 };
    struct Scratch {
        std::vector<std::uint8_t> state;
        std::vector<std::size_t> seeds, touched;
    };
    static Scratch& scratch() {
        thread_local Scratch s;
        return s;
    }
    std::size_t cell(int a, int b) const {
        return static_cast<std::size_t>(b + m_) * static_cast<std::size_t>(side_) + static_cast<std::size_t>(a + m_);
    }
    // (p + a u) + b v per coordinate, as Eigen evaluates p + a * u + b * v.
    bool sample(int a, int b) const {
        const double x = (p_.x() + a * u_.x()) + b * v_.x(), y = (p_.y() + a * u_.y()) + b * v_.y(),
                     z = (p_.z() + a * u_.z()) + b * v_.z();
        return mask_.at(nearest_index(x), nearest_index(y), nearest_index(z));
    }
    // Interior (filled or not), sampling the cell the first time it is asked about.
    bool inside(int a, int b) {
        std::uint8_t& s = scratch_.state[cell(a, b)];
        if (s == Unknown) {
            s = sample(a, b) ? Inside : Outside;
            scratch_.touched.push_back(cell(a, b));
        }
        return s != Outside;
    }
    // The run of row b through the unfilled interior cell (a, b): a run is filled whole, so it
    // has no filled cell.
    std::pair<int, int> run_through(int a, int b) {
        int lo = a, hi = a;
        while (lo > -m_ && inside(lo - 1, b)) --lo;
        while (hi < m_ && inside(hi + 1, b)) ++hi;
        return {lo, hi};
    }
    // A seed for each unfilled run of row `row` beside the cells lo..hi.
    void seed_row(int lo, int hi, int row) {
        if (row < -m_ || row > m_) return;
        for (int x = lo; x <= hi; ++x) {
            if (scratch_.state[cell(x, row)] == Filled || !inside(x, row)) continue;
            scratch_.seeds.push_back(cell(x, row));
            while (x < hi && inside(x + 1, row)) ++x;  // the rest of that run
        }
    }

    const InteriorMask& mask_;
    const Eigen::Vector3d &p_, &u_, &v_;
    Scratch& scratch_;
    int m_ = 0, side_ = 0;
};

template <class Visit>
std::size_t flood_section(const InteriorMask& mask, const Eigen::Vector3d& p, const Eigen::Vector3d& u,
                          const Eigen::Vector3d& v, Visit&& visit) {
    SectionFlood flood(mask, p, u, v);
    return flood.run(std::forward<Visit>(visit));
}

}  // namespace

double cross_section_area(const InteriorMask& mask, const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
    const auto [u, v] = plane_steps(n);
    return static_cast<double>(flood_section(mask, p, u, v, [](int, int) {})) * kLattice * kLattice;
}

namespace detail {

double cross_section_area_reference(const InteriorMask& mask, const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
    const auto steps = plane_steps(n);
    const Eigen::Vector3d u = steps.first, v = steps.second;
    auto inside = [&](int a, int b) {
        const Eigen::Vector3d q = p + a * u + b * v;
        return mask.at(nearest_index(q.x()), nearest_index(q.y()), nearest_index(q.z()));
    };
    if (!inside(0, 0)) return 0.0;
    const auto& d = mask.geom.dims;
    const int m = static_cast<int>(std::ceil(
                      std::sqrt(double(d[0]) * d[0] + double(d[1]) * d[1] + double(d[2]) * d[2]) / kLattice)) +
                  1;
    std::set<std::pair<int, int>> seen{{0, 0}};
    std::vector<std::pair<int, int>> stack{{0, 0}};
    std::size_t count = 0;
    while (!stack.empty()) {
        const auto [a, b] = stack.back();
        stack.pop_back();
        ++count;
        for (const auto& [na, nb] :
             {std::pair{a - 1, b}, std::pair{a + 1, b}, std::pair{a, b - 1}, std::pair{a, b + 1}})
            if (std::abs(na) <= m && std::abs(nb) <= m && inside(na, nb) && seen.emplace(na, nb).second)
                stack.emplace_back(na, nb);
    }
    return static_cast<double>(count) * kLattice * kLattice;
}

}  // namespace detail

namespace {

// Chamfer (3-4) distance transform in place, two passes over a width × height raster whose
// zero cells are the piece.
void chamfer_distance(std::vector<float>& d, int width, int height) {
    auto at = [&](int x, int y) -> float& {
        return d[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)];
    };
    const auto straight = static_cast<float>(kLattice), diagonal = static_cast<float>(kLattice * 4.0 / 3.0);
    // Relaxes cell (x, y) from (x + dx, y + dy) where that lies in the raster.
    auto relax = [&](int x, int y, int dx, int dy, float step) {
        if (x + dx < 0 || x + dx >= width || y + dy < 0 || y + dy >= height) return;
        at(x, y) = std::min(at(x, y), at(x + dx, y + dy) + step);
    };
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            relax(x, y, -1, 0, straight);
            relax(x, y, 0, -1, straight);
            relax(x, y, -1, -1, diagonal);
            relax(x, y, 1, -1, diagonal);
        }
    for (int y = height - 1; y >= 0; --y)
        for (int x = width - 1; x >= 0; --x) {
            relax(x, y, 1, 0, straight);
            relax(x, y, 0, 1, straight);
            relax(x, y, 1, 1, diagonal);
            relax(x, y, -1, 1, diagonal);
        }
}

}  // namespace

SectionFootprint section_footprint(const InteriorMask& mask, const Eigen::Vector3d& p, const Eigen::Vector3d& n,
                                   double margin) {
    SectionFootprint f;
    f.origin = p;
    std::tie(f.u, f.v) = plane_steps(n);
    std::vector<std::pair<int, int>> cells;
    flood_section(mask, p, f.u, f.v, [&](int a, int b) { cells.emplace_back(a, b); });
    if (cells.empty()) return f;
    const int grow = static_cast<int>(std::ceil(margin / kLattice)) + 1;
    int lo_a = cells[0].first, hi_a = lo_a, lo_b = cells[0].second, hi_b = lo_b;
    for (const auto& [a, b] : cells) {
        lo_a = std::min(lo_a, a);
        hi_a = std::max(hi_a, a);
        lo_b = std::min(lo_b, b);
        hi_b = std::max(hi_b, b);
    }
    f.lo_a = lo_a - grow;
    f.lo_b = lo_b - grow;
    f.width = hi_a - lo_a + 1 + 2 * grow;
    f.height = hi_b - lo_b + 1 + 2 * grow;
    constexpr float kFar = 1e30f;
    f.distance.assign(static_cast<std::size_t>(f.width) * static_cast<std::size_t>(f.height), kFar);
    for (const auto& [a, b] : cells)
        f.distance[static_cast<std::size_t>(b - f.lo_b) * static_cast<std::size_t>(f.width) +
                   static_cast<std::size_t>(a - f.lo_a)] = 0.0f;
    chamfer_distance(f.distance, f.width, f.height);
    return f;
}

SectionAreas section_areas(const InteriorMask& mask, const std::vector<float>& distance, const Eigen::Vector3d& p,
                           const Eigen::Vector3d& n, double min_depth) {
    const auto steps = plane_steps(n);
    const Eigen::Vector3d u = steps.first, v = steps.second;
    std::size_t core = 0;
    const std::size_t full = flood_section(mask, p, u, v, [&](int a, int b) {
        const Eigen::Vector3d q = p + a * u + b * v;
        if (distance_at(mask.geom, distance, q) >= min_depth) ++core;
    });
    return {static_cast<double>(full) * kLattice * kLattice, static_cast<double>(core) * kLattice * kLattice};
}

double section_minor_spread(const InteriorMask& mask, const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
    const auto [u, v] = plane_steps(n);
    double count = 0.0, sa = 0.0, sb = 0.0, saa = 0.0, sbb = 0.0, sab = 0.0;
    flood_section(mask, p, u, v, [&](int a, int b) {
        count += 1.0;
        sa += a;
        sb += b;
        saa += static_cast<double>(a) * a;
        sbb += static_cast<double>(b) * b;
        sab += static_cast<double>(a) * b;
    });
    if (count == 0.0) return 0.0;
    const double ma = sa / count, mb = sb / count;
    const double caa = saa / count - ma * ma, cbb = sbb / count - mb * mb, cab = sab / count - ma * mb;
    const double half_trace = 0.5 * (caa + cbb);
    const double root = std::sqrt(std::max(0.0, 0.25 * (caa - cbb) * (caa - cbb) + cab * cab));
    return std::sqrt(std::max(0.0, half_trace - root)) * u.norm();
}

double SectionFootprint::distance_to(const Eigen::Vector3d& q) const {
    if (distance.empty()) return 1e300;
    const Eigen::Vector3d r = q - origin;
    const int x = static_cast<int>(std::lround(r.dot(u) / u.squaredNorm())) - lo_a;
    const int y = static_cast<int>(std::lround(r.dot(v) / v.squaredNorm())) - lo_b;
    if (x < 0 || y < 0 || x >= width || y >= height) return 1e300;
    return distance[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)];
}

}  // namespace skelseg
