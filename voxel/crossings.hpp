#pragma once
//! Gaps thinner than a voxel, kept open in the interior mask.
//!
//! Sampling the signed distance at voxel centres joins two parts of an object that come closer
//! than a voxel (a hand resting on a thigh, two fingers, a tail against a leg): the last interior
//! centre of one part and the first of the other are face neighbours, and the voxel object gains a
//! tunnel the surface does not have. The segment between two face-neighbour centres crosses the
//! surface; read along it with the surface's outward orientation, it leaves the object and enters
//! it again (a penetrating or nested sheet is entered before it is left, and is not a gap). Of each
//! such pair, the centre nearer its own crossing is removed from the interior, so that the two
//! parts are no longer face neighbours there.
//!
//! The sign test itself errs near walls thinner than a few voxels; the crossings decide there.
//!
//! The dual defect: a part thinner than about a voxel (a curled ear, a thin rim) is sampled with
//! holes, and six voxels of a 2×2×2 block round two missing opposite corners already make a
//! tunnel of the voxel complex. Where the voxel genus exceeds the closed surface's, such holes
//! are filled, nearest the surface first, one voxel each, until the two agree.

#include "core/mesh.hpp"
#include "voxel/grid.hpp"
#include "voxel/topology.hpp"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace skelseg {

struct CrossingCorrection {
    std::size_t added = 0;    //!< centres the sign test put outside and the crossings inside
    std::size_t removed = 0;  //!< centres the sign test put inside and the crossings outside
    std::size_t edges = 0;    //!< interior face-neighbour pairs whose segment leaves and re-enters
    std::size_t voxels = 0;   //!< interior voxels removed (one per such pair, shared ones once)
};

//! Corrects `inside` (one byte per voxel of geom, from a sign test) by the soup's crossings with
//! the grid lines through voxel centres: the winding number along each line whose crossings
//! close decides a centre where two such lines agree (the level set's sign errs near thin walls:
//! on a thin-walled cup about 90 centres each way, confirmed by ray casting); then, of each pair of
//! interior face neighbours between which the line leaves the object and enters it again, the
//! centre nearer its own crossing is removed. The soup should be closed and consistently
//! oriented (outward or inward, read from its signed volume). Deterministic: the result does not
//! depend on triangle order or thread count.
struct CrossingOptions {
    bool correct_sign = true;  //!< let the crossings decide the centres the sign test disagrees on
    bool open_gaps = true;     //!< remove a centre of each interior pair across a gap
};
CrossingCorrection correct_by_crossings(const TriangleSoup& soup, const GridGeometry& geom,
                                        std::vector<std::uint8_t>& inside, const CrossingOptions& options = {});

//! The interior of a closed, consistently oriented soup from its crossings alone: a centre is
//! inside where most of the three grid lines through it whose crossings close put it at a
//! positive winding number (a line with no crossing puts it outside; one whose crossings do not
//! close, a crossing lost to rounding at a triangle edge, has no vote); centres no line decides
//! go by the majority of their face neighbours. With `open_gaps`, the gaps' centres are removed as
//! correct_by_crossings removes them.
struct CrossingInterior {
    std::vector<std::uint8_t> inside;     //!< one byte per voxel of the grid
    std::vector<float> surface_distance;  //!< per voxel, voxels: the plane through the nearest crossing along each axis
    std::size_t undecided = 0;            //!< centres decided by their neighbours
    CrossingCorrection gaps;              //!< the gaps opened (edges, voxels)
};
CrossingInterior interior_by_crossings(const TriangleSoup& soup, const GridGeometry& geom, bool open_gaps);

struct PerforationFill {
    std::size_t voxels = 0;  //!< background voxels added to the interior
    int genus_before = 0;    //!< voxel genus (all components) before
    int genus_after = 0;     //!< and after
};

//! Adds background voxels to `inside`, each one that closes a tunnel of the voxel complex
//! (voxel/topology.hpp) without joining components or sealing a cavity (its local change of χ is
//! +1), those with the smallest `outside_distance` first, while the voxel genus exceeds
//! `surface_genus`; then, where tunnels remain, pairs of face neighbours that close one together. The result is checked
//! against a recount of the topology; where the recount disagrees, nothing is added.
//! When `topology` is given it receives the topology of `inside` as left (counted either way).
PerforationFill fill_perforations(const GridGeometry& geom, std::vector<std::uint8_t>& inside, int surface_genus,
                                  const std::function<double(std::size_t)>& outside_distance,
                                  VoxelTopology* topology = nullptr);

}  // namespace skelseg
