#include "voxel/distance.hpp"

#include "voxel/vdb_common.hpp"

#include <openvdb/tools/Dense.h>
#include <openvdb/tools/FastSweeping.h>
#include <openvdb/tools/Morphology.h>

#include <cmath>
#include <cstdint>

namespace skelseg {

namespace {

// A fog volume, 1 inside and 0 outside, active on the interior and one voxel around it (fast
// sweeping solves on the active voxels only): the mask copied in (in parallel, 1 inside), then
// the ring of zeros made active by one dilation over the 26 neighbours.
openvdb::FloatGrid::Ptr interior_fog(const InteriorMask& mask) {
    const GridGeometry& g = mask.geom;
    auto fog = openvdb::FloatGrid::create(0.0f);
    fog->setTransform(transform_of(g));
    const openvdb::CoordBBox box(coord_of(g, 0, 0, 0), coord_of(g, g.dims[0] - 1, g.dims[1] - 1, g.dims[2] - 1));
    const openvdb::tools::Dense<const std::uint8_t, openvdb::tools::LayoutXYZ> dense(box, mask.inside.data());
    openvdb::tools::copyFromDense(dense, *fog, 0.0f);
    // Whole leaves of interior become tiles in the copy; they are voxels again, as the sweep needs.
    openvdb::tools::dilateActiveValues(fog->tree(), 1, openvdb::tools::NN_FACE_EDGE_VERTEX,
                                       openvdb::tools::EXPAND_TILES);
    fog->tree().voxelizeActiveTiles();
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
