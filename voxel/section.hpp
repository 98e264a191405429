#pragma once
//! Plane sections of the interior: the connected piece of the section through a point (AreaCS,
//! docs/method.md §6), sampled on a lattice of half-voxel spacing in the plane.

#include "voxel/grid.hpp"

#include <Eigen/Core>

#include <vector>

namespace skelseg {

//! Area (voxels²) of the connected piece of the section of the interior by the plane through
//! p with normal n that contains p; 0 when p is outside.
double cross_section_area(const InteriorMask& mask, const Eigen::Vector3d& p, const Eigen::Vector3d& n);

//! The connected piece of a plane section that AreaCS counts, as a map of in-plane distances to
//! it: the restricting zone's faces are those that project onto it (or near it).
struct SectionFootprint {
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();  //!< the point the section was taken at (voxel coordinates)
    Eigen::Vector3d u = Eigen::Vector3d::Zero();       //!< in-plane lattice steps
    Eigen::Vector3d v = Eigen::Vector3d::Zero();       //!< in-plane lattice steps
    int lo_a = 0;                                      //!< lattice box, margin included
    int lo_b = 0;                                      //!< lattice box, margin included
    int width = 0;                                     //!< lattice box, margin included
    int height = 0;                                    //!< lattice box, margin included
    std::vector<float> distance;                       //!< per lattice cell: voxels to the piece (chamfer)
    //! In-plane distance (voxels) from the projection of q (voxel coordinates) to the piece;
    //! huge beyond the margin it was built with, or when the section was empty.
    double distance_to(const Eigen::Vector3d& q) const;
};
//! The footprint of the section through p with normal n (voxel coordinates): the connected piece
//! holding p and a chamfer distance map to it, `margin` voxels beyond it.
SectionFootprint section_footprint(const InteriorMask& mask, const Eigen::Vector3d& p, const Eigen::Vector3d& n,
                                   double margin);

//! AreaCS and the area of its core (sweep.core_depth).
struct SectionAreas {
    double full = 0.0;  //!< voxels²
    double core = 0.0;  //!< voxels²
};
//! AreaCS of the section through p with normal n, and the area of its cells at least
//! `min_depth` voxels deep (interior distance `distance`, per voxel of mask.geom, read at the
//! nearest voxel) in the same connected piece.
SectionAreas section_areas(const InteriorMask& mask, const std::vector<float>& distance, const Eigen::Vector3d& p,
                           const Eigen::Vector3d& n, double min_depth);

//! The section's narrower spread: the smaller principal standard deviation (voxels) of the
//! connected piece of the section through p with normal n that holds p; 0 when p is outside. A
//! disc of radius r gives r/2; a strip, its thickness over √12, however long it is.
double section_minor_spread(const InteriorMask& mask, const Eigen::Vector3d& p, const Eigen::Vector3d& n);

//! How a section spreads: its width across, AreaCS / 2r (r the inscribed radius at its point, at
//! least half a voxel), and how many times as long as thick it is, width / 2r. A limb's section
//! is about 0.8 times as long as thick, a cube's across its diagonal about 4, a thin wall's tens.
struct SectionExtent {
    double width = 0.0;   //!< voxels
    double aspect = 0.0;  //!< width / 2r
};
//! A section at least this many times as long as it is thick (SectionExtent::aspect) is a
//! sheet's: a limb's is about 0.8, a cube's across its diagonal about 4 (the default of both
//! skeleton.sheet_aspect and sweep.sheet_aspect).
constexpr double kSheetAspect = 6.0;

//! The extent of a section of `area` voxels at a point of inscribed radius `radius` voxels.
inline SectionExtent section_extent(double area, double radius) {
    const double thick = 2.0 * (radius > 0.5 ? radius : 0.5);
    const double width = area / thick;
    return {width, width / thick};
}

}  // namespace skelseg
