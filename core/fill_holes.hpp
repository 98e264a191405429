#pragma once
//! Closing the holes of a mesh, for algorithms that need a closed surface (voxelization).

#include "core/mesh.hpp"

namespace skelseg {

//! A soup with its holes closed, for voxelizing.
struct FilledSoup {
    TriangleSoup soup;             //!< the input triangles first, in order, then the fill
    std::size_t holes_filled = 0;  //!< boundary loops closed
    std::size_t faces_added = 0;   //!< triangles of the fill
};

//! The fill of a soup's holes alone: per boundary loop, its centroid (numbered after the soup's
//! vertices, in order) and a fan of triangles around it, oriented to match the faces along the
//! loop. Empty for a closed soup.
struct HoleFill {
    std::vector<Eigen::Vector3d> points;        //!< the loops' centroids
    std::vector<std::array<int, 3>> triangles;  //!< over the soup's vertices and the centroids
    std::size_t holes = 0;                      //!< boundary loops closed
};

//! The fill of every boundary loop of the soup (see HoleFill); the soup is not copied.
HoleFill hole_fill(const TriangleSoup& soup);

//! The soup with the fill after its own vertices and triangles.
TriangleSoup with_fill(const TriangleSoup& soup, const HoleFill& fill);

//! Closes every boundary loop with a fan of triangles around the loop's centroid, oriented to
//! match the faces along it. Input faces and vertices are kept, in order, in front.
FilledSoup fill_holes(const TriangleSoup& soup);

}  // namespace skelseg
