#include "voxel/distance.hpp"

#include "voxel/vdb_common.hpp"

#include <openvdb/tools/FastSweeping.h>

#include <cmath>

namespace skelseg {

// NOLINTNEXTLINE(readability-function-cognitive-complexity)
std::vector<float> interior_distance(const InteriorMask& mask) {
    init_openvdb();
    const GridGeometry& g = mask.geom;
    std::vector<float> out(g.size(), 0.0f);
    if (mask.count == 0) return out;
    // A fog volume, 1 inside and 0 outside, active on the interior and one voxel around it
    // (fast sweeping solves on the active voxels only).
    auto fog = openvdb::FloatGrid::create(0.0f);
    fog->setTransform(transform_of(g));
    auto acc = fog->getAccessor();
    for (int k = 0; k < g.dims[2]; ++k)
        for (int j = 0; j < g.dims[1]; ++j)
            for (int i = 0; i < g.dims[0]; ++i)
                if (mask.inside[g.index(i, j, k)]) {
                    for (int dk = -1; dk <= 1; ++dk)
                        for (int dj = -1; dj <= 1; ++dj)
                            for (int di = -1; di <= 1; ++di) {
                                const auto c = coord_of(g, i + di, j + dj, k + dk);
                                if (!acc.isValueOn(c)) acc.setValueOn(c, 0.0f);
                            }
                    acc.setValueOn(coord_of(g, i, j, k), 1.0f);
                }
    const auto sdf = openvdb::tools::fogToSdf(*fog, 0.5f, 3);
    const auto sacc = sdf->getConstAccessor();
    for (int k = 0; k < g.dims[2]; ++k)
        for (int j = 0; j < g.dims[1]; ++j)
            for (int i = 0; i < g.dims[0]; ++i) {
                const std::size_t idx = g.index(i, j, k);
                if (!mask.inside[idx]) continue;
                const float d = std::abs(sacc.getValue(coord_of(g, i, j, k)));
                out[idx] = std::isfinite(d) ? static_cast<float>(d / g.voxel_size) : 0.0f;
            }
    return out;
}

double distance_at(const GridGeometry& geom, const std::vector<float>& distance, const Eigen::Vector3d& p) {
    const int i = static_cast<int>(std::lround(p.x())), j = static_cast<int>(std::lround(p.y())),
              k = static_cast<int>(std::lround(p.z()));
    return geom.contains(i, j, k) ? distance[geom.index(i, j, k)] : 0.0;
}

}  // namespace skelseg
