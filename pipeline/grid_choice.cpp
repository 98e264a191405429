#include "pipeline/grid_choice.hpp"

#include "core/clock.hpp"
#include "core/errors.hpp"
#include "pipeline/segment.hpp"
#include "pipeline/upstream.hpp"
#include "voxel/volume.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace skelseg {
namespace {

// The area-weighted median of the faces' medial radii (faces the voxels do not hold left out).
double median_medial_radius(const TriangleSoup& soup, const InteriorVolume& volume, double orientation) {
    const std::vector<double> r = triangle_medial_radius(volume, soup.points, soup.triangles, orientation);
    std::vector<double> area(r.size());
    for (std::size_t q = 0; q < r.size(); ++q) {
        const auto& t = soup.triangles[q];
        const Eigen::Vector3d& a = soup.points[static_cast<std::size_t>(t[0])];
        area[q] = 0.5 * (soup.points[static_cast<std::size_t>(t[1])] - a)
                            .cross(soup.points[static_cast<std::size_t>(t[2])] - a)
                            .norm();
    }
    std::vector<std::size_t> order;
    for (std::size_t q = 0; q < r.size(); ++q)
        if (r[q] > 0) order.push_back(q);
    if (order.empty()) return 0.0;
    std::sort(order.begin(), order.end(), [&](auto x, auto y) { return r[x] < r[y] || (r[x] == r[y] && x < y); });
    double total = 0.0;
    for (std::size_t q : order) total += area[q];
    double below = 0.0;
    for (std::size_t q : order) {
        below += area[q];
        if (below >= 0.5 * total) return r[q];
    }
    return r[order.back()];
}

}  // namespace

GridChoice choose_grid(const TriMesh& mesh, double orientation, const SegmentOptions& o) {
    GridChoice choice;
    choice.resolution = o.voxel.resolution;
    if (o.voxel.size > 0 || !(o.grid.min_radius > 0) || o.grid.max_resolution <= o.voxel.resolution) return choice;
    const auto t = Clock::now();
    const TriangleSoup soup = soup_of(mesh);
    UpstreamOptions up{o.voxel, o.field, o.skeleton};
    const InteriorVolume volume = interior_volume(voxelize(soup, padded_voxel_options(up)).mask);
    choice.median_radius = median_medial_radius(soup, volume, orientation >= 0 ? 1.0 : -1.0);
    choice.seconds = seconds_since(t);
    if (!(choice.median_radius > 0) || choice.median_radius >= o.grid.min_radius) return choice;
    int res = std::min(o.grid.max_resolution,
                       static_cast<int>(std::ceil(o.voxel.resolution * o.grid.min_radius / choice.median_radius)));
    // As fine as the field's memory allows, never coarser than asked.
    for (; res > o.voxel.resolution; res = std::max(o.voxel.resolution, res * 7 / 8)) {
        up.voxel.resolution = res;
        try {
            check_upstream_memory(soup, up);
            break;
        } catch (const ConfigError&) {
            continue;
        }
    }
    choice.resolution = res;
    choice.finer = res > o.voxel.resolution;
    return choice;
}

}  // namespace skelseg
