#include "voxel/distance.hpp"

#include "voxel/vdb_common.hpp"

#include <openvdb/tools/FastSweeping.h>

#include <cmath>

namespace skelseg {

namespace {

// A fog volume, 1 inside and 0 outside, active on the interior and one voxel around it (fast
// sweeping solves on the active voxels only).
openvdb::FloatGrid::Ptr interior_fog(const InteriorMask& mask) {
    const GridGeometry& g = mask.geom;
    auto fog = openvdb::FloatGrid::create(0.0f);
    fog->setTransform(transform_of(g));
    auto acc = fog->getAccessor();
    for (std::size_t v = 0; v < g.size(); ++v) {
        if (!mask.inside[v]) continue;
        const auto [i, j, k] = g.coords(v);
        for (const auto& d : kAllNeighbours) {
            const auto c = coord_of(g, i + d[0], j + d[1], k + d[2]);
            if (!acc.isValueOn(c)) acc.setValueOn(c, 0.0f);
        }
        acc.setValueOn(coord_of(g, i, j, k), 1.0f);
    }
    return fog;
}

}  // namespace

std::vector<float> interior_distance(const InteriorMask& mask) {
    init_openvdb();
    const GridGeometry& g = mask.geom;
    std::vector<float> out(g.size(), 0.0f);
    if (mask.count == 0) return out;
    const auto sdf = openvdb::tools::fogToSdf(*interior_fog(mask), 0.5f, 3);
    const auto sacc = sdf->getConstAccessor();
    for (std::size_t v = 0; v < g.size(); ++v) {
        if (!mask.inside[v]) continue;
        const auto [i, j, k] = g.coords(v);
        const float d = std::abs(sacc.getValue(coord_of(g, i, j, k)));
        out[v] = std::isfinite(d) ? static_cast<float>(d / g.voxel_size) : 0.0f;
    }
    return out;
}

double distance_at(const GridGeometry& geom, const std::vector<float>& distance, const Eigen::Vector3d& p) {
    const int i = static_cast<int>(std::lround(p.x())), j = static_cast<int>(std::lround(p.y())),
              k = static_cast<int>(std::lround(p.z()));
    return geom.contains(i, j, k) ? distance[geom.index(i, j, k)] : 0.0;
}

}  // namespace skelseg
