#include "core/decimate.hpp"
#include "core/mesh_info.hpp"
#include "voxel/shapes.hpp"

#include <gtest/gtest.h>

using namespace skelseg;

TEST(Decimate, ReachesTheTargetAndKeepsTheSurfaceClosed) {
    const ShapeResult star = make_shape("star");
    const TriMesh coarse = decimate(star.mesh, 2000);
    EXPECT_LE(coarse.n_faces(), 2000u);
    EXPECT_GE(coarse.n_faces(), 1900u);
    const MeshInfo info = analyze_mesh(soup_of(coarse));
    EXPECT_TRUE(info.closed);
    ASSERT_EQ(info.components.size(), 1u);
    EXPECT_EQ(info.components[0].genus, 0);
    // Already coarse enough: unchanged.
    EXPECT_EQ(decimate(coarse, 5000).n_faces(), coarse.n_faces());
}
