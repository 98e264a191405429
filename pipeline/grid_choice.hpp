#pragma once
//! The level-0 grid chosen from the object (docs/method.md §1): a frame a voxel or two thick at
//! voxel.resolution has no interior the skeleton can follow (glasses at 96³: the rings'
//! tubes 2.4 voxels across, one skeleton branch, no ring, one part). voxel.resolution is where
//! the choice starts; a grid finer, up to voxel.max_resolution, is taken where the surface's
//! typical medial radius spans fewer than voxel.min_radius voxels.

#include "core/mesh.hpp"

namespace skelseg {

struct SegmentOptions;

//! What the choice measured and chose.
struct GridChoice {
    int resolution = 0;          //!< the level-0 voxel.resolution to segment at
    double median_radius = 0.0;  //!< the area-weighted median medial radius of the faces, voxels of the first grid
    bool finer = false;          //!< a finer grid than voxel.resolution was chosen
    double seconds = 0.0;        //!< the probe's voxelization and medial radii
    int ring_refinements = 0;    //!< times the grid was refined for a skeleton short of its rings (voxel.ring_refine)
};

//! The level-0 resolution for `mesh` (`orientation`: its surface_orientation). Voxelizes at
//! voxel.resolution and reads each face's medial radius (medial_radius); where their
//! area-weighted median m is below voxel.min_radius, the resolution grows by min_radius / m, up to
//! voxel.max_resolution and to what field.max_memory_gb allows. With voxel.size set, with
//! voxel.min_radius 0, or where the voxels hold no face, voxel.resolution as it is.
GridChoice choose_grid(const TriMesh& mesh, double orientation, const SegmentOptions& options);

}  // namespace skelseg
