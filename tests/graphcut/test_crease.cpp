#include "core/config.hpp"
#include "core/metrics.hpp"
#include "core/errors.hpp"
#include "graphcut/boundary.hpp"
#include "graphcut/crease.hpp"
#include "voxel/shapes.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace skelseg;

namespace {

ShapeResult duo(double radius2, double overlap, double blend) {
    Config c(shape_schema("duo-spheres"));
    c.set("radius2", radius2);
    c.set("overlap", overlap);
    c.set("blend", blend);
    return make_shape("duo-spheres", c);
}

}  // namespace

// A small sphere sunk into a big one: the closed concave crease where they meet divides the
// surface into the two spheres' pieces.
TEST(Crease, TheCreaseOfTwoSpheresDividesThem) {
    for (const double overlap : {0.25, 0.6}) {
        SCOPED_TRACE("overlap " + std::to_string(overlap));
        const ShapeResult s = duo(0.5, overlap, 0.0);
        const CreaseResult c = crease_parts(prepare_boundary_mesh(s.mesh, EdgeWeight::RM));
        EXPECT_GT(c.crease_faces, 0u);
        EXPECT_EQ(c.parts, 2u);
        EXPECT_LT(score_segmentation(s.mesh, c.labels, s.labels).rand_index, 0.05);
    }
}

// A bump whose piece of surface is below salience.min_area is merged back: one part; kept when
// no area is required.
TEST(Crease, ABumpBelowTheSalienceAreaIsNoPart) {
    const ShapeResult s = duo(0.08, 0.3, 0.0);  // its surface about 0.5% of the whole
    const CreaseResult c = crease_parts(prepare_boundary_mesh(s.mesh, EdgeWeight::RM));
    EXPECT_GT(c.crease_faces, 0u);
    EXPECT_EQ(c.parts, 1u);
    for (const int l : c.labels) EXPECT_EQ(l, 0);
    CreaseOptions keep_all;
    keep_all.min_area = 0.0;
    EXPECT_EQ(crease_parts(prepare_boundary_mesh(s.mesh, EdgeWeight::RM), keep_all).parts, 2u);
}

TEST(Boundary, OptionsOutOfRangeAreConfigErrors) {
    EXPECT_NO_THROW(skelseg::BoundaryOptions{}.validate());
    for (const auto& bad : {skelseg::BoundaryOptions{.zone_scale = 0.0}, skelseg::BoundaryOptions{.contour_threshold = 1.0},
                            skelseg::BoundaryOptions{.contour_angle = 120.0}, skelseg::BoundaryOptions{.contour_bias = std::nan("")}})
        EXPECT_THROW(bad.validate(), skelseg::ConfigError);
}
