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

//! Closes every boundary loop with a fan of triangles around the loop's centroid, oriented to
//! match the faces along it. Input faces and vertices are kept, in order, in front.
FilledSoup fill_holes(const TriangleSoup& soup);

}  // namespace skelseg
