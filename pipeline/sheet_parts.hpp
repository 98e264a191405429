#pragma once
//! Flat appendages (docs/method.md §9): a fin, a wing, an ear or a tail plane is a sheet a few
//! voxels thick hanging off a thicker body. Its skeleton branch is short or missing (the force
//! field has no critical point inside a sheet), and where it joins the body the cross-section's
//! area hardly changes, so neither the sweep nor its cutting points find it. Its surface does
//! tell: the medial radius (the largest inscribed ball touching the surface) drops from the
//! body's to the sheet's.

#include "core/labels.hpp"
#include "graphcut/boundary.hpp"
#include "pipeline/level.hpp"
#include "pipeline/segment_options.hpp"
#include "pipeline/segment_records.hpp"
#include "voxel/volume.hpp"

#include <vector>

namespace skelseg {

//! Per face of region `region` of `labels`: its medial radius in voxels (medial_radius at the
//! centroid, along the inward normal; `orientation` +1 when the faces face outwards, −1
//! inwards); 0 for the faces of other regions.
std::vector<double> face_medial_radius(const BoundaryMesh& bm, const InteriorVolume& volume, double orientation,
                                       const Labels& labels, int region);

//! Cuts the flat appendages off region 0 of `labels` (what the skeleton's cuts left), with
//! sheet.* options. The medial radii are measured against a reference: the whole mesh's largest
//! (`whole.medial_radius`) or, on the whole mesh itself, the region's largest, which goes to
//! `largest` (world). Each edge-connected piece of sheet faces (medial radius at most sheet.thin
//! of the reference; largest pieces first, down to salience.min_area of the whole mesh) is the
//! part's side of a min cut with the boundary's capacities (find_boundary_between), the body's
//! faces (at least sheet.thick of it) bordering the surface reached from the piece the rest's
//! side, the faces between free. A cut is kept when its part is smaller than the rest and it
//! passes the salience tests; its part gets the next label. Every try is appended to `cuts`
//! (kind "sheet"); returns the next free label.
int cut_sheet_parts(const BoundaryMesh& bm, const InteriorVolume& volume, const WholeMesh& whole,
                    const SegmentOptions& options, int level, Labels& labels, int next_label,
                    std::vector<CutRecord>& cuts, double& largest);

}  // namespace skelseg
