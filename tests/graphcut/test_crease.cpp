#include "core/config.hpp"
#include "core/errors.hpp"
#include "core/metrics.hpp"
#include "graphcut/boundary.hpp"
#include "graphcut/crease.hpp"
#include "voxel/shapes.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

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
    for (const auto& bad :
         {skelseg::BoundaryOptions{.zone_scale = 0.0}, skelseg::BoundaryOptions{.contour_threshold = 1.0},
          skelseg::BoundaryOptions{.contour_angle = 120.0}, skelseg::BoundaryOptions{.contour_bias = std::nan("")}})
        EXPECT_THROW(bad.validate(), skelseg::ConfigError);
}

// A negative area fraction or a NaN threshold would divide the surface at random: refused by
// crease_parts before any work.
TEST(Crease, OptionsOutOfRangeAreConfigErrors) {
    EXPECT_NO_THROW(CreaseOptions{}.validate());
    const ShapeResult s = duo(0.5, 0.3, 0.0);
    const BoundaryMesh bm = prepare_boundary_mesh(s.mesh, EdgeWeight::RM);
    for (const auto& bad : {CreaseOptions{.threshold = std::nan("")}, CreaseOptions{.min_area = -0.1},
                            CreaseOptions{.max_strength = INFINITY}, CreaseOptions{.min_protrusion = -1.0}})
        EXPECT_THROW(crease_parts(bm, bad), ConfigError);
}

// Inside given parts: the big sphere halved by a plane far from the crease (two given parts);
// the crease still divides the half that holds the small sphere, and no part comes to span the
// plane: three parts, the small sphere one of them.
TEST(Crease, TheCreasesDivideEachGivenPartOnItsOwn) {
    const ShapeResult s = duo(0.5, 0.4, 0.0);
    const BoundaryMesh bm = prepare_boundary_mesh(s.mesh, EdgeWeight::RM);
    // The small sphere's label is the rarer one; the plane halves the big sphere at its centre
    // along the axis joining them, the small sphere on the side of label 0.
    const int small =
        std::count(s.labels.begin(), s.labels.end(), 1) < std::count(s.labels.begin(), s.labels.end(), 0) ? 1 : 0;
    Eigen::Vector3d big_c = Eigen::Vector3d::Zero(), small_c = Eigen::Vector3d::Zero();
    double nb = 0, ns = 0;
    for (std::size_t f = 0; f < bm.centroid.size(); ++f)
        (s.labels[f] == small ? (ns += 1, small_c) : (nb += 1, big_c)) += bm.centroid[f];
    big_c /= nb;
    small_c /= ns;
    const Eigen::Vector3d axis = (small_c - big_c).normalized();
    Labels given(bm.centroid.size(), 0);
    for (std::size_t f = 0; f < given.size(); ++f) given[f] = (bm.centroid[f] - big_c).dot(axis) < 0.0 ? 1 : 0;
    const CreaseResult c = crease_parts(bm, {}, &given);
    EXPECT_EQ(c.parts, 3u);
    std::set<int> small_labels, spans;
    std::map<int, int> given_of;
    for (std::size_t f = 0; f < given.size(); ++f) {
        if (s.labels[f] == small) small_labels.insert(c.labels[f]);
        const auto [it, fresh] = given_of.emplace(c.labels[f], given[f]);
        if (!fresh && it->second != given[f]) spans.insert(c.labels[f]);
    }
    EXPECT_TRUE(spans.empty()) << "a part spans the given parts";
    // The small sphere's faces are one part (a few crease faces at the seam may go either way).
    std::map<int, double> area;
    for (std::size_t f = 0; f < given.size(); ++f)
        if (s.labels[f] == small) area[c.labels[f]] += bm.face_area[f];
    double total = 0, most = 0;
    for (const auto& [l, a] : area) total += a, most = std::max(most, a);
    EXPECT_GT(most / total, 0.95);
    // Nothing divides a part without creases: the given parts come back.
    CreaseOptions none;
    none.threshold = -100.0;
    EXPECT_EQ(crease_parts(bm, none, &given).parts, 2u);
}

// Inside given parts a region must protrude: the sunk sphere's cap does (1 / (4π c) above 0.1 for
// its mean normal's length c), so it stays a part at the salience test's 0.1; at 100 nothing
// does. (A flat region, c = 1, gives 1/(4π) < 0.1: the cup's floor in
// Segment.CupIsBodyAndHandleAndTheBowlOnePart.)
TEST(Crease, InsideGivenPartsARegionMustProtrude) {
    const ShapeResult s = duo(0.5, 0.4, 0.0);
    const BoundaryMesh bm = prepare_boundary_mesh(s.mesh, EdgeWeight::RM);
    const Labels one(bm.centroid.size(), 0);
    CreaseOptions o;
    o.min_protrusion = 0.1;
    EXPECT_EQ(crease_parts(bm, o, &one).parts, 2u);  // the sunk sphere's cap protrudes
    o.min_protrusion = 100.0;                        // nothing protrudes that much
    EXPECT_EQ(crease_parts(bm, o, &one).parts, 1u);
}
