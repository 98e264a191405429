#include "analytic_mask.hpp"
#include "core/errors.hpp"
#include "core/mesh_info.hpp"
#include "core/mesh_io.hpp"
#include "skeleton/connect.hpp"
#include "skeleton/skeleton.hpp"
#include "test_support.hpp"
#include "voxel/distance.hpp"
#include "voxel/field.hpp"
#include "voxel/shapes.hpp"
#include "voxel/voxelize.hpp"

#include <tbb/global_control.h>

#include <cmath>
#include <functional>
#include <numbers>

using namespace skelseg;

namespace {

using skelseg::test::analytic_mask;

struct SkelRun {
    ForceField field;
    SkeletonResult skeleton;
};

SkelRun skeleton_of(const InteriorMask& mask, const SkeletonOptions& o = {}) {
    SkelRun r{compute_field(mask), {}};
    r.skeleton = compute_skeleton(r.field, o);
    return r;
}

SkelRun skeleton_of_shape(const std::string& name, int resolution = 96, const std::vector<std::string>& sets = {},
                          const SkeletonOptions& o = {}) {
    const ShapeResult s = make_shape(name, resolve_config(shape_schema(name), std::nullopt, sets));
    VoxelizeOptions vo;
    vo.resolution = resolution;
    vo.padding = 5;
    return skeleton_of(voxelize(soup_of(s.mesh), vo).mask, o);
}

// Points of the skeleton that lie on an edge.
std::vector<Eigen::Vector3d> skeleton_points(const SkelRun& r) {
    std::vector<Eigen::Vector3d> out;
    for (std::size_t i = 0; i < r.skeleton.graph.points.size(); ++i)
        if (r.skeleton.analysis.degree[i] > 0) out.push_back(r.skeleton.graph.points[i]);
    return out;
}

std::vector<Eigen::Vector3d> terminals(const SkelRun& r) {
    std::vector<Eigen::Vector3d> out;
    for (std::size_t i = 0; i < r.skeleton.graph.points.size(); ++i)
        if (r.skeleton.analysis.degree[i] == 1) out.push_back(r.field.geom.world(r.skeleton.graph.points[i]));
    return out;
}

}  // namespace

TEST(Skeleton, SphereHasOneAttractorAtItsCentreAndNoLongBranch) {
    const InteriorMask mask = analytic_mask({49, 49, 49}, [](double x, double y, double z) {
        return (x - 24) * (x - 24) + (y - 24) * (y - 24) + (z - 24) * (z - 24) < 400;
    });
    const SkelRun r = skeleton_of(mask);
    std::size_t attractors = 0;
    for (const auto& cp : r.skeleton.critical_points)
        if (cp.type == CriticalType::Attracting) {
            ++attractors;
            EXPECT_LT((cp.position - Eigen::Vector3d(24, 24, 24)).norm(), 1.0);
        }
    EXPECT_EQ(attractors, 1u);
    for (const auto& b : r.skeleton.analysis.branches) {
        double len = 0;
        for (std::size_t i = 1; i < b.points.size(); ++i)
            len += (r.skeleton.graph.points[static_cast<std::size_t>(b.points[i])] -
                    r.skeleton.graph.points[static_cast<std::size_t>(b.points[i - 1])])
                       .norm();
        EXPECT_LE(len, 2.0);
    }
}

TEST(Skeleton, CapsuleIsOneBranchOnItsAxis) {
    // Axis from x = 12 to x = 52 at y = z = 14, radius 8.
    const InteriorMask mask = analytic_mask({65, 29, 29}, [](double x, double y, double z) {
        const double t = std::clamp(x, 12.0, 52.0);
        return (x - t) * (x - t) + (y - 14) * (y - 14) + (z - 14) * (z - 14) < 64;
    });
    const SkelRun r = skeleton_of(mask);
    EXPECT_EQ(r.skeleton.analysis.components, 1u);
    EXPECT_EQ(r.skeleton.analysis.branches.size(), 1u);
    double lo = 1e9, hi = -1e9;
    for (const auto& p : skeleton_points(r)) {
        EXPECT_LT(std::hypot(p.y() - 14, p.z() - 14), 1.0);
        lo = std::min(lo, p.x());
        hi = std::max(hi, p.x());
    }
    EXPECT_GE(hi - lo, 0.8 * 40.0);
}

TEST(Skeleton, TorusIsOneRingOnItsCoreCircle) {
    const SkelRun r = skeleton_of_shape("torus");
    EXPECT_EQ(r.skeleton.analysis.rings, 1);
    EXPECT_EQ(r.skeleton.analysis.components, 1u);
    for (const auto& p : skeleton_points(r)) {
        const Eigen::Vector3d w = r.field.geom.world(p);
        const double off_core = std::hypot(std::hypot(w.x(), w.y()) - 1.0, w.z());
        EXPECT_LT(off_core, r.field.geom.voxel_size)
            << "a point " << off_core / r.field.geom.voxel_size << " voxels off";
    }
}

TEST(Skeleton, DoubleTorusHasTwoRings) {
    const SkelRun r = skeleton_of_shape("double-torus");
    EXPECT_EQ(r.skeleton.analysis.rings, 2);
    EXPECT_EQ(r.skeleton.analysis.components, 1u);
}

TEST(Skeleton, StarHasOneTerminalInsideEachArm) {
    // Known failure, not tested: with 3 arms a second, parallel branch runs along each of the two
    // oblique arms near its surface (5 terminals); see the note on issue 4.
    for (int k : {4, 5, 6}) {
        SCOPED_TRACE(k);
        const SkelRun r = skeleton_of_shape("star", 96, {"arms=" + std::to_string(k)});
        EXPECT_EQ(r.skeleton.analysis.components, 1u);
        const auto ends = terminals(r);
        ASSERT_EQ(ends.size(), static_cast<std::size_t>(k));
        std::vector<int> hits(static_cast<std::size_t>(k), 0);
        for (const auto& e : ends) {
            // Inside arm i: beyond the body, near the arm's axis (radius 0.3).
            const double angle = std::atan2(e.y(), e.x());
            const int arm = static_cast<int>(std::lround(angle / (2 * std::numbers::pi / k) + k)) % k;
            const double a = 2 * std::numbers::pi * arm / k;
            const Eigen::Vector3d axis(std::cos(a), std::sin(a), 0);
            const double along = e.dot(axis), across = (e - along * axis).norm();
            EXPECT_GT(along, 1.0);
            EXPECT_LT(across, 0.3);
            ++hits[static_cast<std::size_t>(arm)];
        }
        for (int h : hits) EXPECT_EQ(h, 1);
    }
}

TEST(Skeleton, QuadrupedHasATerminalInEachLegHeadAndTail) {
    const SkelRun r = skeleton_of_shape("quadruped");
    EXPECT_EQ(r.skeleton.analysis.components, 1u);
    const auto ends = terminals(r);
    ASSERT_EQ(ends.size(), 6u);
    int legs = 0, head = 0, tail = 0;
    for (const auto& e : ends) {
        if (e.z() < -0.6 - 0.2)
            ++legs;  // below the body: leg capsules reach z = -2.0
        else if (e.x() > 1.2)
            ++head;  // beyond the front of the body
        else if (e.x() < -1.2)
            ++tail;  // beyond the back
    }
    EXPECT_EQ(legs, 4);
    EXPECT_EQ(head, 1);
    EXPECT_EQ(tail, 1);
}

TEST(Skeleton, DumbbellSkeletonPassesThroughTheNeck) {
    const SkelRun r = skeleton_of_shape("dumbbell");
    EXPECT_EQ(r.skeleton.analysis.components, 1u);
    bool through = false;
    for (const auto& p : skeleton_points(r)) {
        const Eigen::Vector3d w = r.field.geom.world(p);
        through = through || (std::fabs(w.x() - 2.0) < 0.2 && std::hypot(w.y(), w.z()) < 0.2);
    }
    EXPECT_TRUE(through);
}

TEST(Skeleton, Level1SpursOfRoundPartsArePruned) {
    // The dumbbell's divergence minima lie all over its balls; their traces run to the skeleton
    // and end within an inscribed radius or so of where they join it.
    SkeletonOptions o;
    o.divergence_percent = 30;
    EXPECT_EQ(terminals(skeleton_of_shape("dumbbell", 96, {}, o)).size(), 2u);
    o.level1_spur_scale = 0;
    EXPECT_GT(terminals(skeleton_of_shape("dumbbell", 96, {}, o)).size(), 2u);
}

TEST(Skeleton, LimbsWithoutSaddlesAreReached) {
    // The T's top has no saddle in either arm of its crossbar: its attracting node is extended
    // along both, and the stem's end too: three terminals, one at each end.
    const auto ends = terminals(skeleton_of_shape("T"));
    ASSERT_EQ(ends.size(), 3u);
    int arms = 0, stem = 0;
    for (const auto& e : ends) {
        arms += std::fabs(std::fabs(e.x()) - 1.5) < 0.25 && std::fabs(e.y() - 2.5) < 0.25;
        stem += std::fabs(e.x()) < 0.25 && e.y() < 0.25;
    }
    EXPECT_EQ(arms, 2);
    EXPECT_EQ(stem, 1);
}

TEST(Skeleton, SameAtAnyThreadCount) {
    const ShapeResult s = make_shape("quadruped");
    VoxelizeOptions vo;
    vo.resolution = 64;
    vo.padding = 5;
    const InteriorMask mask = voxelize(soup_of(s.mesh), vo).mask;
    FieldOptions fo;
    fo.method = FieldMethod::Direct;  // bit-identical field, so any difference is the skeleton's
    SkeletonOptions so;
    so.divergence_percent = 10;
    auto run = [&](int threads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
        return compute_skeleton(compute_field(mask, fo), so);
    };
    const SkeletonResult a = run(1), b = run(2);
    ASSERT_EQ(a.graph.points.size(), b.graph.points.size());
    for (std::size_t i = 0; i < a.graph.points.size(); ++i) ASSERT_EQ(a.graph.points[i], b.graph.points[i]);
    EXPECT_EQ(a.graph.edges, b.graph.edges);
}

TEST(Skeleton, RingsGiveTheGenusOfRealMeshes) {
    SKELSEG_REQUIRE_DATA(data);
    for (const int resolution : {96, 128}) {
        for (const auto& [name, genus, threaded] :
             {std::tuple{"kitten_5k.off", 1L, std::size_t{0}}, std::tuple{"fertility_4.5k.off", 4L, std::size_t{1}}}) {
            SCOPED_TRACE(std::string(name) + " at " + std::to_string(resolution));
            VoxelizeOptions vo;
            vo.resolution = resolution;
            vo.padding = 5;
            const SkelRun r = skeleton_of(voxelize(read_soup(data / "meshes" / name), vo).mask);
            ASSERT_EQ(r.skeleton.voxel_components.size(), 1u);
            EXPECT_EQ(r.skeleton.voxel_components[0].genus, genus);
            // Fertility's traces miss one of its four tunnels at both resolutions (at 128 another
            // is closed from a terminal); the medial path threaded through the interior gives it.
            EXPECT_EQ(r.skeleton.analysis.rings, genus);
            EXPECT_EQ(r.skeleton.ring_breaking.tunnels_threaded, threaded);
            EXPECT_EQ(r.skeleton.analysis.components, 1u);
        }
    }
}

TEST(Skeleton, ThinWalledCupAndBowlHaveTheirGenusInRings) {
    // Without the ring rule the cup's wall gives a net of about 200 rings and the bowl's 2200;
    // the tree the rule leaves had 107 and 189 branches before sheet spurs were pruned.
    for (const auto& [name, genus, most] : {std::tuple{"cup", 1L, 24u}, std::tuple{"bowl", 0L, 8u}}) {
        SCOPED_TRACE(name);
        const SkelRun r = skeleton_of_shape(name);
        ASSERT_EQ(r.skeleton.voxel_components.size(), 1u);
        EXPECT_EQ(r.skeleton.voxel_components[0].genus, genus);
        EXPECT_EQ(r.skeleton.analysis.rings, genus);
        EXPECT_GT(r.skeleton.ring_breaking.rings_before, 100);
        EXPECT_GT(r.skeleton.sheet_spurs, 40u);
        EXPECT_LE(r.skeleton.analysis.branches.size(), most);
        if (genus == 1) {
            // The ring is the handle's loop (the handle sticks out along +x), not a loop round
            // the rim, which the fan test passes too but which contracts through the bottom.
            const auto& a = r.skeleton.analysis;
            int far = -1;
            for (std::size_t p = 0; p < a.degree.size(); ++p)
                if (a.degree[p] > 0 && (far < 0 || r.skeleton.graph.points[p].x() >
                                                       r.skeleton.graph.points[static_cast<std::size_t>(far)].x()))
                    far = static_cast<int>(p);
            bool on_ring = false;
            for (const auto& b : a.branches)
                if (b.on_cycle && std::find(b.points.begin(), b.points.end(), far) != b.points.end()) on_ring = true;
            EXPECT_TRUE(on_ring);
        }
    }
    // Limbs and round parts have no sheet: nothing pruned as lying across one.
    for (const char* name : {"quadruped", "star", "dumbbell"}) {
        SCOPED_TRACE(name);
        EXPECT_EQ(skeleton_of_shape(name, 64).skeleton.sheet_spurs, 0u);
    }
}

TEST(Skeleton, EverySharedMeshGivesASkeletonAt96) {
    SKELSEG_REQUIRE_DATA(data);
    std::size_t connected = 0, meshes = 0;
    for (const auto& entry : std::filesystem::directory_iterator(data / "meshes")) {
        SCOPED_TRACE(entry.path().filename().string());
        VoxelizeOptions vo;
        vo.resolution = 96;
        vo.padding = 5;
        const TriangleSoup soup = read_soup(entry.path());
        SkeletonOptions o;
        o.genus_cap = surface_genus(build_mesh(soup).tri).value_or(-1);
        const SkelRun r = skeleton_of(voxelize(soup, vo).mask, o);
        ++meshes;
        connected += r.skeleton.analysis.components == 1;
        EXPECT_FALSE(r.skeleton.critical_points.empty());
        // One skeleton per interior piece (pieces with no skeleton point aside), and in each its
        // ring target: the voxel genus, or the surface's where the voxels join what it keeps apart.
        EXPECT_LE(r.skeleton.analysis.components, r.skeleton.voxel_components.size());
        EXPECT_EQ(r.skeleton.component_rings, r.skeleton.ring_target);
        // And the ring target is the voxel genus itself once perforations are filled, but on the
        // cow: a non-manifold vertex sends it through the shell, whose closing joins its parts.
        if (entry.path().stem() != "cow_2903") {
            for (std::size_t c = 0; c < r.skeleton.voxel_components.size(); ++c)
                EXPECT_EQ(r.skeleton.ring_target[c], r.skeleton.voxel_components[c].genus) << "component " << c;
        }
    }
    // Before the skeleton was joined through the interior, 12 of the 19 came out in one piece.
    EXPECT_EQ(connected, meshes) << connected << " of " << meshes << " connected";
}

TEST(Skeleton, PiecesInOnePieceOfTheInteriorAreJoinedThroughIt) {
    // Two balls of radius 8 joined by a rod of radius 1.5 (thinner than the field resolves), and a
    // third ball apart from them. The skeleton: a segment in each ball.
    const auto m = skelseg::test::analytic_mask({80, 24, 24}, [](double x, double y, double z) {
        const double r = std::hypot(y - 12, z - 12);
        return std::hypot(x - 12, r) < 8 || std::hypot(x - 44, r) < 8 || (x > 12 && x < 44 && r < 1.5) ||
               std::hypot(x - 68, r) < 8;
    });
    SkeletonGraph g;
    for (double c : {12.0, 44.0, 68.0}) {
        const int first = static_cast<int>(g.points.size());
        for (int i = -3; i <= 3; ++i) {
            g.points.emplace_back(c + i, 12, 12);
            g.critical_point.push_back(-1);
        }
        for (int i = 0; i < 6; ++i) g.edges.emplace_back(first + i, first + i + 1);
    }
    const std::size_t before = g.points.size();
    const Connection c = connect_through_interior(g, m.geom, m.inside, interior_distance(m));
    EXPECT_EQ(c.joins, 1u);  // the third ball is a piece of its own
    EXPECT_EQ(c.points_added, g.points.size() - before);
    const SkeletonAnalysis a = analyze_skeleton(g);
    EXPECT_EQ(a.components, 2u);
    EXPECT_EQ(a.rings, 0);
    // The path runs along the rod's axis, from the first ball's segment to the second's.
    ASSERT_GE(c.points_added, 20u);
    for (std::size_t p = before; p < g.points.size(); ++p) {
        EXPECT_LE(std::hypot(g.points[p].y() - 12, g.points[p].z() - 12), 1.0) << p;
        EXPECT_GT(g.points[p].x(), 15.0);
        EXPECT_LT(g.points[p].x(), 41.0);
    }
}

TEST(Skeleton, TheSurfaceGenusCapsTheRingTarget) {
    // A torus of voxels whose surface says genus 0, as a ring cut through by a slit narrower than
    // a voxel does (its mesh is a bent cylinder; the voxels join across the slit): the cap of 0
    // leaves no ring, the skeleton still one piece.
    const auto m = analytic_mask({60, 60, 24}, [](double x, double y, double z) {
        return std::hypot(std::hypot(x - 30, y - 30) - 18, z - 12) < 6;
    });
    const SkelRun fused = skeleton_of(m);
    ASSERT_EQ(fused.skeleton.voxel_components.size(), 1u);
    ASSERT_EQ(fused.skeleton.voxel_components[0].genus, 1);
    EXPECT_EQ(fused.skeleton.analysis.rings, 1);
    EXPECT_EQ(fused.skeleton.ring_target, std::vector<long>{1});
    SkeletonOptions o;
    o.genus_cap = 0;
    const SkelRun capped = skeleton_of(m, o);
    EXPECT_EQ(capped.skeleton.ring_target, std::vector<long>{0});
    EXPECT_EQ(capped.skeleton.analysis.rings, 0);
    EXPECT_EQ(capped.skeleton.analysis.components, 1u);
    const nlohmann::json t = topology_json(capped.skeleton);
    EXPECT_FALSE(t["rings_match_genus"].get<bool>());
    EXPECT_TRUE(t["rings_match_target"].get<bool>());
}

// A step of 0 would trace forever, a negative prune length prune nothing sensible: refused.
TEST(Skeleton, OptionsOutOfRangeAreConfigErrors) {
    EXPECT_NO_THROW(SkeletonOptions{}.validate());
    auto with = [](auto set) {
        SkeletonOptions o;
        set(o);
        return o;
    };
    for (const auto& bad : {with([](auto& o) { o.step = 0.0; }), with([](auto& o) { o.max_steps = 0; }),
                            with([](auto& o) { o.prune_length = -1.0; }),
                            with([](auto& o) { o.critical.merge_distance = std::nan(""); })})
        EXPECT_THROW(bad.validate(), skelseg::ConfigError);
}
