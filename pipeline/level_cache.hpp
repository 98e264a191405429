#pragma once
//! The stage reuse of a segmentation level: what voxelize, field and skeleton compute from a mesh
//! and the parameters they read, stored in a StageCache and read back bit for bit, so that a sweep
//! over the downstream keys (sweep.*, zone.*, salience.*, boundary.*, ...) computes each part's
//! skeleton once.

#include "core/config.hpp"
#include "core/mesh.hpp"
#include "core/stage_cache.hpp"
#include "skeleton/skeleton.hpp"
#include "voxel/voxelize.hpp"

#include <optional>
#include <string>

namespace skelseg {

//! The upstream stages' results of one level (the field is not kept: nothing downstream reads it).
struct UpstreamLevel {
    VoxelizeResult vox;
    SkeletonResult skeleton;
};

//! The key of a level's upstream stages: the soup's points and triangles, every voxel_schema(),
//! field_schema() and skeleton_schema() key's value, the genus cap and the program's fingerprint.
CacheKey upstream_key(const TriangleSoup& soup, const Config& config, long genus_cap);

std::string encode_upstream(const UpstreamLevel& level);
//! Throws CacheFormatError where the bytes are not a whole encoding.
UpstreamLevel decode_upstream(std::string_view bytes);

//! The cache a config names (cache.dir; none when empty or cache.enable is false), sized by cache.max_mb.
std::optional<StageCache> stage_cache(const Config& config);

//! The cache.* keys.
ParamSchema cache_schema();

}  // namespace skelseg
