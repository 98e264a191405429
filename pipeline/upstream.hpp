#pragma once
//! The upstream stages of one mesh, once: voxelize, field, the interior's distances and
//! topology, the skeleton (docs/method.md §1–4). The segmentation's levels, `skelseg skeleton`,
//! the Python module and the demo all run them through compute_upstream.

#include "core/config.hpp"
#include "core/mesh.hpp"
#include "skeleton/skeleton.hpp"
#include "voxel/field.hpp"
#include "voxel/volume.hpp"
#include "voxel/voxelize.hpp"

namespace skelseg {

//! What the upstream stages read: the voxel.*, charges.*, field.* and skeleton.* keys' values.
struct UpstreamOptions {
    VoxelizeOptions voxel;     //!< its padding is set from the field's charge layers and the shell
    FieldOptions field;        //!< charges and the force
    SkeletonOptions skeleton;  //!< with genus_cap: the surface's genus (−1: none known)
};

//! The upstream options of a resolved config holding those keys; genus_cap −1.
UpstreamOptions upstream_options(const Config& config);
//! The same for one mesh, its genus cap the surface's genus (surface_genus; −1 where it has
//! none): how `skelseg skeleton`, the Python module and the segmentation's levels run a mesh.
UpstreamOptions upstream_options(const Config& config, const TriMesh& mesh);

//! A mesh's upstream stages and what each took.
struct Upstream {
    VoxelizeResult vox;             //!< the voxelization (its topology moved into `volume`)
    ForceField field;               //!< the repulsive force
    InteriorVolume volume;          //!< the interior, its distances and topology
    SkeletonResult skeleton;        //!< the skeleton
    double seconds_voxelize = 0.0;  //!< the voxelization
    double seconds_field = 0.0;     //!< the field
    double seconds_skeleton = 0.0;  //!< the topology's count and the skeleton
};

//! The voxelization's options of `options`: its padding what the field's charge layers and the
//! shell need (as compute_upstream voxelizes).
VoxelizeOptions padded_voxel_options(const UpstreamOptions& options);

//! Throws ConfigError when the grid of `soup` at these options would need more memory for its field
//! than field.max_memory_gb allows, the interior bounded by the whole grid (compute_field checks
//! the exact interior again).
void check_upstream_memory(const TriangleSoup& soup, const UpstreamOptions& options);

//! Voxelizes the soup, computes the field, the interior volume and the skeleton. A grid whose
//! field would need more than field.max_memory_gb is refused (ConfigError) from its size alone,
//! before voxelizing.
Upstream compute_upstream(const TriangleSoup& soup, const UpstreamOptions& options);

}  // namespace skelseg
