// A peer for the comparisons (experiments/figures, Figs. 9 and 10): CGAL's segmentations of a
// mesh, written as a .seg in the mesh's face order.
//   cgal_segment MESH.off OUT.seg [sdf|skeleton] [clusters=5] [smoothing=0.26]
// sdf: Surface_mesh_segmentation's shape-diameter function (25 rays, the package defaults).
// skeleton: the same graph-cut clustering on a skeleton-based diameter — each vertex's distance
// to the point of CGAL's mean-curvature-flow skeleton it contracted to, averaged per face (the
// approach of CGAL's Surface_mesh_skeletonization segmentation example).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/IO/polygon_mesh_io.h>
#include <CGAL/extract_mean_curvature_flow_skeleton.h>
#include <CGAL/mesh_segmentation.h>

#include <boost/graph/graph_traits.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using face_descriptor = boost::graph_traits<Mesh>::face_descriptor;
using vertex_descriptor = boost::graph_traits<Mesh>::vertex_descriptor;
using Skeletonization = CGAL::Mean_curvature_flow_skeletonization<Mesh>;

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: cgal_segment MESH OUT.seg [sdf|skeleton] [clusters] [smoothing]\n");
        return 2;
    }
    const std::string method = argc > 3 ? argv[3] : "sdf";
    const std::size_t clusters = argc > 4 ? std::stoul(argv[4]) : 5;
    const double smoothing = argc > 5 ? std::stod(argv[5]) : 0.26;
    Mesh mesh;
    if (!CGAL::IO::read_polygon_mesh(argv[1], mesh) || mesh.is_empty() || !CGAL::is_triangle_mesh(mesh)) {
        std::fprintf(stderr, "cgal_segment: error: cannot read a triangle mesh from '%s'\n", argv[1]);
        return 1;
    }
    auto sdf = mesh.add_property_map<face_descriptor, double>("f:sdf", 0.0).first;
    if (method == "sdf") {
        CGAL::sdf_values(mesh, sdf);
    } else if (method == "skeleton") {
        Skeletonization::Skeleton skeleton;
        CGAL::extract_mean_curvature_flow_skeleton(mesh, skeleton);
        std::map<vertex_descriptor, Point> skel_point;
        for (auto v : CGAL::make_range(vertices(skeleton)))
            for (vertex_descriptor mv : skeleton[v].vertices) skel_point[mv] = skeleton[v].point;
        for (face_descriptor f : faces(mesh)) {
            double sum = 0.0;
            int n = 0;
            for (vertex_descriptor v : vertices_around_face(halfedge(f, mesh), mesh)) {
                const auto it = skel_point.find(v);
                if (it == skel_point.end()) continue;
                sum += std::sqrt(CGAL::squared_distance(mesh.point(v), it->second));
                ++n;
            }
            sdf[f] = n ? sum / n : 0.0;
        }
        CGAL::sdf_values_postprocessing(mesh, sdf);
    } else {
        std::fprintf(stderr, "cgal_segment: error: unknown method '%s' (sdf or skeleton)\n", method.c_str());
        return 2;
    }
    auto seg = mesh.add_property_map<face_descriptor, std::size_t>("f:sid", 0).first;
    const std::size_t segments = CGAL::segmentation_from_sdf_values(mesh, sdf, seg, clusters, smoothing);
    std::ofstream out(argv[2]);
    for (face_descriptor f : faces(mesh)) out << seg[f] << '\n';
    if (!out) {
        std::fprintf(stderr, "cgal_segment: error: cannot write '%s'\n", argv[2]);
        return 1;
    }
    std::printf("%s: %zu faces, %zu segments (%s)\n", argv[1], static_cast<std::size_t>(mesh.number_of_faces()),
                segments, method.c_str());
    return 0;
}
