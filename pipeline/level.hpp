#pragma once
//! One level of the segmentation on one mesh (docs/method.md §1–7): the upstream stages (or the
//! stage cache), then the cuts branch by branch. The hierarchy (pipeline/segment.cpp) runs it on
//! the mesh and on each part.

#include "core/stage_cache.hpp"
#include "graphcut/boundary.hpp"
#include "pipeline/level_cache.hpp"
#include "pipeline/segment_options.hpp"
#include "pipeline/segment_records.hpp"
#include "voxel/volume.hpp"

#include <functional>
#include <map>
#include <memory>
#include <mutex>

namespace skelseg {

//! A level's labels (0: what is left, 1..: the parts it cut off), cuts and record.
struct LevelRun {
    Labels labels;                 //!< one per face of the level's mesh
    std::vector<CutRecord> cuts;   //!< every cutting point it tried
    SegmentLevel level;            //!< what it computed
    double seconds_prepare = 0.0;  //!< the boundary data (curvature, edge weights)
    std::vector<int> unresolved;   //!< labels of surface the voxels do not hold (not refined: no interior)
    double medial_radius = 0.0;    //!< the largest medial radius of the surface the sheet cuts read, world
};

//! What a level knows of the whole mesh it is a part of (the hierarchy passes it down).
struct WholeMesh {
    double orientation = 1.0;  //!< the whole mesh's surface_orientation: +1 when its faces face outwards
    double area = 0.0;         //!< the whole mesh's area (0: the level's mesh is the whole)
    //! The largest medial radius of the whole mesh's surface, world (LevelRun::medial_radius of
    //! level 0; 0: the level's mesh is the whole), which sheets are measured against.
    double medial_radius = 0.0;
};

//! The boundary data of a mesh prepared elsewhere (the whole mesh's, which the creases share), or
//! an empty function: the level prepares its own.
using PreparedBoundary = std::function<const BoundaryMesh&()>;

//! The world radius of the curvature fits on `mesh` (contour.radius voxels of the grid
//! voxel.resolution lays over it), for prepare_boundary_mesh.
double curvature_radius(const TriMesh& mesh, const SegmentOptions& options);

//! The upstream stages (voxelize, field, skeleton) of the levels one segmentation has run, by
//! upstream_key: the reruns with relaxed salience tests (segment.parts) meet the same meshes and
//! options again, level 0 and every part that comes out the same, and take them from here.
//! Safe to use from the threads that refine a level's parts.
class UpstreamMemo {
public:
    //! What a level's upstream stages leave: the interior with its distances and topology, and
    //! the skeleton.
    struct Entry {
        std::shared_ptr<const InteriorVolume>
            volume;               //!< the interior, its distances and topology (shared with the level that made it)
        SkeletonResult skeleton;  //!< the skeleton
    };
    //! The entry of `key`, or null.
    std::shared_ptr<const Entry> find(const CacheKey& key) const;
    //! Keeps `entry` under `key` (an entry already there stays).
    void put(const CacheKey& key, std::shared_ptr<const Entry> entry);

private:
    mutable std::mutex mutex_;
    std::map<std::pair<std::uint64_t, std::uint64_t>, std::shared_ptr<const Entry>> entries_;
};

//! Throws ConfigError when the level-0 grid of `mesh` at these options would need more memory for
//! its field than field.max_memory_gb allows, the interior bounded by the whole grid: the check
//! segment_mesh makes before any work (compute_field checks the exact interior again).
void check_grid_memory(const TriMesh& mesh, const SegmentOptions& options);

//! Segments one level of `mesh`. `level_index`: 0 for the mesh, its depth for a part;
//! `whole`: the whole mesh's orientation and area. The boundary data of the mesh (its
//! curvature and edge weights) are prepared, or taken from `prepared`, while the upstream stages
//! run: neither reads the other. `memo` (optional): upstream stages computed earlier in the same
//! segmentation, taken from and added to.
LevelRun segment_level(const TriMesh& mesh, const WholeMesh& whole, const SegmentOptions& options, int level_index,
                       const PreparedBoundary& prepared = {}, UpstreamMemo* memo = nullptr);

}  // namespace skelseg
