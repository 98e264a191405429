#pragma once
//! Midpoint subdivision for the tests of tessellation independence.

#include "core/mesh.hpp"

#include <array>
#include <cstddef>
#include <vector>

namespace skelseg::test {

//! Each triangle split in four at its edges' midpoints: the same piecewise flat surface, four
//! times the faces. The original vertices keep their indices; the children of face f are faces
//! 4f .. 4f + 3.
inline TriMesh midpoint_subdivision(const TriMesh& m) {
    TriMesh out;
    for (const auto v : m.vertices()) out.add_vertex(m.point(v));
    std::vector<TriMesh::VertexHandle> mid(m.n_edges());
    for (const auto e : m.edges()) {
        const auto h = m.halfedge_handle(e, 0);
        mid[static_cast<std::size_t>(e.idx())] =
            out.add_vertex((m.point(m.from_vertex_handle(h)) + m.point(m.to_vertex_handle(h))) * 0.5);
    }
    for (const auto f : m.faces()) {
        std::array<TriMesh::VertexHandle, 3> c;  // c[k] → c[k+1] along the face, e[k] its midpoint
        std::array<TriMesh::VertexHandle, 3> e;
        std::size_t k = 0;
        for (const auto h : m.fh_range(f)) {
            c[k] = out.vertex_handle(static_cast<unsigned>(m.from_vertex_handle(h).idx()));
            e[k] = mid[static_cast<std::size_t>(m.edge_handle(h).idx())];
            ++k;
        }
        out.add_face(c[0], e[0], e[2]);
        out.add_face(e[0], c[1], e[1]);
        out.add_face(e[2], e[1], c[2]);
        out.add_face(e[0], e[1], e[2]);
    }
    return out;
}

}  // namespace skelseg::test
