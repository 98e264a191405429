#include "voxel/section.hpp"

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
// voxel is interior, from (0, 0), 4-connected, within |a|, |b| ≤ m (the grid's diagonal); calls
// visit(a, b) for each and returns how many. Scanline: each row's run is filled whole, and the
// rows beside it are scanned over the run for the runs to fill next; each cell is sampled once.
template <class Visit>
std::size_t flood_section(const InteriorMask& mask, const Eigen::Vector3d& p, const Eigen::Vector3d& u,
                          const Eigen::Vector3d& v, Visit&& visit) {
    // (p + a u) + b v per coordinate, as Eigen evaluates p + a * u + b * v.
    auto sample = [&](int a, int b) {
        const double x = (p.x() + a * u.x()) + b * v.x(), y = (p.y() + a * u.y()) + b * v.y(),
                     z = (p.z() + a * u.z()) + b * v.z();
        return mask.at(nearest_index(x), nearest_index(y), nearest_index(z));
    };
    if (!sample(0, 0)) return 0;
    const auto& d = mask.geom.dims;
    const int m = static_cast<int>(std::ceil(
                      std::sqrt(double(d[0]) * d[0] + double(d[1]) * d[1] + double(d[2]) * d[2]) / kLattice)) +
                  1;
    const int side = 2 * m + 1;
    enum : std::uint8_t { kUnknown = 0, kFilled = 1, kOutside = 2, kInside = 3 };
    thread_local std::vector<std::uint8_t> state;
    thread_local std::vector<int> seeds, touched;
    if (state.size() < static_cast<std::size_t>(side) * static_cast<std::size_t>(side))
        state.assign(static_cast<std::size_t>(side) * static_cast<std::size_t>(side), kUnknown);
    auto cell = [&](int a, int b) {
        return static_cast<std::size_t>(b + m) * static_cast<std::size_t>(side) + static_cast<std::size_t>(a + m);
    };
    // Interior (filled or not), sampling the cell the first time it is asked about.
    auto inside = [&](int a, int b) {
        std::uint8_t& s = state[cell(a, b)];
        if (s == kUnknown) {
            s = sample(a, b) ? kInside : kOutside;
            touched.push_back(static_cast<int>(cell(a, b)));
        }
        return s != kOutside;
    };
    seeds.clear();
    touched.clear();
    state[cell(0, 0)] = kInside;
    touched.push_back(static_cast<int>(cell(0, 0)));
    seeds.push_back(static_cast<int>(cell(0, 0)));
    std::size_t count = 0;
    while (!seeds.empty()) {
        const int c = seeds.back();
        seeds.pop_back();
        if (state[static_cast<std::size_t>(c)] == kFilled) continue;
        const int a = c % side - m, b = c / side - m;
        // A run is filled whole, so an unfilled interior cell's run has no filled cell.
        int lo = a, hi = a;
        while (lo > -m && inside(lo - 1, b)) --lo;
        while (hi < m && inside(hi + 1, b)) ++hi;
        for (int x = lo; x <= hi; ++x) {
            state[cell(x, b)] = kFilled;
            visit(x, b);
        }
        count += static_cast<std::size_t>(hi - lo + 1);
        for (const int nb : {b - 1, b + 1}) {
            if (nb < -m || nb > m) continue;
            for (int x = lo; x <= hi; ++x) {
                if (state[cell(x, nb)] == kFilled || !inside(x, nb)) continue;
                seeds.push_back(static_cast<int>(cell(x, nb)));
                while (x < hi && inside(x + 1, nb)) ++x;  // the rest of that run
            }
        }
    }
    for (int id : touched) state[static_cast<std::size_t>(id)] = kUnknown;
    return count;
}

}  // namespace

double cross_section_area(const InteriorMask& mask, const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
    const auto [u, v] = plane_steps(n);
    return static_cast<double>(flood_section(mask, p, u, v, [](int, int) {})) * kLattice * kLattice;
}

namespace detail {

double cross_section_area_reference(const InteriorMask& mask, const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
    const auto [u, v] = plane_steps(n);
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

double SectionFootprint::distance_to(const Eigen::Vector3d& q) const {
    if (distance.empty()) return 1e300;
    const Eigen::Vector3d r = q - origin;
    const int x = static_cast<int>(std::lround(r.dot(u) / u.squaredNorm())) - lo_a;
    const int y = static_cast<int>(std::lround(r.dot(v) / v.squaredNorm())) - lo_b;
    if (x < 0 || y < 0 || x >= width || y >= height) return 1e300;
    return distance[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)];
}

}  // namespace skelseg
