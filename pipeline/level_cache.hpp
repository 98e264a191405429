#pragma once
//! The stage reuse of a segmentation level: what voxelize, field and skeleton compute from a mesh
//! and the parameters they read, stored in a StageCache and read back bit for bit, so that a sweep
//! over the downstream keys (sweep.*, zone.*, salience.*, boundary.*, ...) computes each part's
//! skeleton once.

#include "core/config.hpp"
#include "core/mesh.hpp"
#include "core/options.hpp"
#include "core/stage_cache.hpp"
#include "skeleton/skeleton.hpp"
#include "voxel/voxelize.hpp"

#include <cstdint>
#include <optional>
#include <string>

namespace skelseg {

//! The upstream stages' results of one level (the field is not kept: nothing downstream reads it).
struct UpstreamLevel {
    VoxelizeResult vox;
    SkeletonResult skeleton;
};

//! The key of a level's upstream stages: the soup's points and triangles, the value of every
//! voxel.*, charges.*, field.* and skeleton.* key, the genus cap and the program's fingerprint.
CacheKey upstream_key(const TriangleSoup& soup, const VoxelizeOptions& voxel, const FieldOptions& field,
                      const SkeletonOptions& skeleton, long genus_cap);

std::string encode_upstream(const UpstreamLevel& level);
//! Throws CacheFormatError where the bytes are not a whole encoding.
UpstreamLevel decode_upstream(std::string_view bytes);

struct CacheOptions {
    bool enable = true;
    std::string dir;             //!< empty: no cache
    std::int64_t max_mb = 4096;  //!< the folder's size limit, MiB
};

//! The cache the options name (none where dir is empty or enable is false).
std::optional<StageCache> stage_cache(const CacheOptions& options);

//! The cache.* keys: each key's field, default, range and help.
const OptionKeys<CacheOptions>& cache_keys();
ConfigSchema cache_schema();

}  // namespace skelseg
