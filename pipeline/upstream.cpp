#include "pipeline/upstream.hpp"

#include "core/clock.hpp"
#include "core/mesh_info.hpp"

namespace skelseg {

UpstreamOptions upstream_options(const Config& config) {
    return {volume_voxelize_options(config), field_options(config), skeleton_options(config)};
}

UpstreamOptions upstream_options(const Config& config, const TriMesh& mesh) {
    UpstreamOptions o = upstream_options(config);
    o.skeleton.genus_cap = surface_genus(mesh).value_or(-1);
    return o;
}

VoxelizeOptions padded_voxel_options(const UpstreamOptions& o) {
    VoxelizeOptions voxel = o.voxel;
    voxel.padding = voxel_padding(o.field.charge_layers, o.voxel.shell);
    return voxel;
}

void check_upstream_memory(const TriangleSoup& soup, const UpstreamOptions& o) {
    const GridGeometry grid = voxel_grid(soup, padded_voxel_options(o));
    check_field_memory(grid, grid.size(), o.field);
}

Upstream compute_upstream(const TriangleSoup& soup, const UpstreamOptions& o) {
    const VoxelizeOptions voxel = padded_voxel_options(o);
    check_upstream_memory(soup, o);
    Upstream up;
    auto t = Clock::now();
    up.vox = voxelize(soup, voxel);
    up.seconds_voxelize = seconds_since(t);
    t = Clock::now();
    up.field = compute_field(up.vox.mask, o.field);
    up.seconds_field = seconds_since(t);
    // The volume takes the topology voxelize counted (when it did), not counting it again.
    up.volume = interior_volume(up.vox.mask, std::move(up.vox.topology));
    up.vox.topology.reset();
    t = Clock::now();
    up.skeleton = compute_skeleton(up.field, up.volume, o.skeleton);
    up.seconds_skeleton = up.volume.seconds_topology + seconds_since(t);
    return up;
}

}  // namespace skelseg
