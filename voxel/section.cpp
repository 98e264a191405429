#include "voxel/section.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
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
// voxel is interior, from (0, 0); calls visit(a, b) for each and returns how many.
template <class Visit>
std::size_t flood_section(const InteriorMask& mask, const Eigen::Vector3d& p, const Eigen::Vector3d& u,
                          const Eigen::Vector3d& v, Visit&& visit) {
    auto inside = [&](int a, int b) {
        const Eigen::Vector3d q = p + a * u + b * v;
        return mask.at(nearest_index(q.x()), nearest_index(q.y()), nearest_index(q.z()));
    };
    if (!inside(0, 0)) return 0;
    const auto& d = mask.geom.dims;
    const int m = static_cast<int>(std::ceil(
                      std::sqrt(double(d[0]) * d[0] + double(d[1]) * d[1] + double(d[2]) * d[2]) / kLattice)) +
                  1;
    const int side = 2 * m + 1;
    thread_local std::vector<std::uint8_t> seen;
    thread_local std::vector<int> stack, touched;
    if (seen.size() < static_cast<std::size_t>(side) * static_cast<std::size_t>(side))
        seen.assign(static_cast<std::size_t>(side) * static_cast<std::size_t>(side), 0);
    auto cell = [&](int a, int b) {
        return static_cast<std::size_t>(b + m) * static_cast<std::size_t>(side) + static_cast<std::size_t>(a + m);
    };
    stack.clear();
    touched.clear();
    stack.push_back(static_cast<int>(cell(0, 0)));
    seen[cell(0, 0)] = 1;
    touched.push_back(static_cast<int>(cell(0, 0)));
    std::size_t count = 0;
    while (!stack.empty()) {
        const int c = stack.back();
        stack.pop_back();
        ++count;
        const int a = c % side - m, b = c / side - m;
        visit(a, b);
        const int na[4] = {a - 1, a + 1, a, a}, nb[4] = {b, b, b - 1, b + 1};
        for (int q = 0; q < 4; ++q) {
            if (na[q] < -m || na[q] > m || nb[q] < -m || nb[q] > m) continue;
            const std::size_t id = cell(na[q], nb[q]);
            if (seen[id]) continue;  // flooded, or sampled outside before
            touched.push_back(static_cast<int>(id));
            if (!inside(na[q], nb[q])) {
                seen[id] = 2;
                continue;
            }
            seen[id] = 1;
            stack.push_back(static_cast<int>(id));
        }
    }
    for (int id : touched) seen[static_cast<std::size_t>(id)] = 0;
    return count;
}

}  // namespace

double cross_section_area(const InteriorMask& mask, const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
    const auto [u, v] = plane_steps(n);
    return static_cast<double>(flood_section(mask, p, u, v, [](int, int) {})) * kLattice * kLattice;
}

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
