#include "core/errors.hpp"
#include "core/labels.hpp"
#include "core/mesh_io.hpp"
#include "core/metrics.hpp"
#include "graphcut/binary_cut.hpp"
#include "pipeline/segment.hpp"
#include "subdivision.hpp"
#include "test_support.hpp"
#include "voxel/shapes.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <array>
#include <filesystem>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <sstream>

#include <fmt/format.h>

using namespace skelseg;

namespace {

struct Segmented {
    ShapeResult shape;
    SegmentResult result;
};

// The shape `name` with its parameters `shape_sets` (key=value), segmented with `sets`.
Segmented segment_shape(const std::string& name, const std::vector<std::string>& sets = {},
                        const std::vector<std::string>& shape_sets = {}) {
    Segmented s{make_shape(name, resolve_config(shape_schema(name), std::nullopt, shape_sets)), {}};
    Config config(segment_schema());
    for (const auto& kv : sets) {
        const auto eq = kv.find('=');
        config.set_from_string(kv.substr(0, eq), kv.substr(eq + 1));
    }
    s.result = segment_mesh(s.shape.mesh, config);
    return s;
}

double one_minus_rand(const Segmented& s) {
    return score_segmentation(s.shape.mesh, s.result.labels, s.shape.labels).rand_index;
}

// Each label is one edge-connected piece of surface; every face has a label.
void expect_connected_parts(const TriMesh& mesh, const Labels& labels, std::size_t parts) {
    ASSERT_EQ(labels.size(), mesh.n_faces());
    std::vector<std::uint8_t> seen(mesh.n_faces(), 0);
    std::set<int> started;
    for (const auto f0 : mesh.faces()) {
        if (seen[static_cast<std::size_t>(f0.idx())]) continue;
        const int label = labels[static_cast<std::size_t>(f0.idx())];
        EXPECT_TRUE(started.insert(label).second) << "label " << label << " is in more than one piece";
        std::vector<OpenMesh::FaceHandle> queue{f0};
        seen[static_cast<std::size_t>(f0.idx())] = 1;
        for (std::size_t q = 0; q < queue.size(); ++q)
            for (const auto g : mesh.ff_range(queue[q]))
                if (!seen[static_cast<std::size_t>(g.idx())] && labels[static_cast<std::size_t>(g.idx())] == label) {
                    seen[static_cast<std::size_t>(g.idx())] = 1;
                    queue.push_back(g);
                }
    }
    EXPECT_EQ(started.size(), parts);
}

// Every accepted boundary, at every level, is a path of the input mesh's edges: a closed loop, or
// (boundary.open_ends) an open path whose ends lie where the part's surface ended, on the mesh's
// border or on the loop of a cut accepted before it.
void expect_closed_loops(const TriMesh& mesh, const SegmentResult& r) {
    std::set<int> on_earlier_cuts;
    for (const auto& c : r.cuts) {
        if (!c.accepted) continue;
        ASSERT_FALSE(c.loops.empty());
        ASSERT_EQ(c.loop_open.size(), c.loops.size());
        for (std::size_t k = 0; k < c.loops.size(); ++k) {
            const auto& loop = c.loops[k];
            const bool open = c.loop_open[k] != 0;
            ASSERT_GE(loop.size(), open ? 2u : 3u);
            for (std::size_t i = 0; i + (open ? 1 : 0) < loop.size(); ++i) {
                const auto a = mesh.vertex_handle(static_cast<unsigned>(loop[i]));
                const auto b = mesh.vertex_handle(static_cast<unsigned>(loop[(i + 1) % loop.size()]));
                EXPECT_TRUE(mesh.find_halfedge(a, b).is_valid())
                    << "loop vertices " << loop[i] << " and " << loop[(i + 1) % loop.size()] << " share no edge";
            }
            if (!open) continue;
            for (int end : {loop.front(), loop.back()})
                EXPECT_TRUE(on_earlier_cuts.count(end) ||
                            mesh.is_boundary(mesh.vertex_handle(static_cast<unsigned>(end))))
                    << "an open path ends at vertex " << end << ", inside the part's surface";
        }
        for (const auto& loop : c.loops) on_earlier_cuts.insert(loop.begin(), loop.end());
    }
}

// The shape comes out in `parts` connected parts close to its own (1 − RI below 0.05), cut by
// closed loops.
void expect_shape_parts(const std::string& name, std::size_t parts, const std::vector<std::string>& sets = {}) {
    const Segmented s = segment_shape(name, sets);
    EXPECT_EQ(s.result.parts, parts);
    EXPECT_LT(one_minus_rand(s), 0.05);
    expect_connected_parts(s.shape.mesh, s.result.labels, s.result.parts);
    expect_closed_loops(s.shape.mesh, s.result);
}

}  // namespace

TEST(Segment, StarWithFiveArmsHasSixParts) {
    expect_shape_parts("star", 6);
}

TEST(Segment, QuadrupedHasBodyLegsHeadAndTail) {
    expect_shape_parts("quadruped", 7);  // body, four legs, neck with head, tail
}

// The interior by the crossings alone (voxel.method=crossings) gives the same parts on shapes
// whose walls are thick: the star, the quadruped and the dumbbell.
TEST(Segment, TheCrossingsInteriorGivesTheShapesOfThickPartsTheirParts) {
    expect_shape_parts("star", 6, {"voxel.method=crossings"});
    expect_shape_parts("quadruped", 7, {"voxel.method=crossings"});
    expect_shape_parts("dumbbell", 3, {"voxel.method=crossings"});
}

TEST(Segment, DumbbellIsCutInBothNecks) {
    const Segmented s = segment_shape("dumbbell");
    EXPECT_EQ(s.result.parts, 3u);
    EXPECT_LT(one_minus_rand(s), 0.05);
    // Each accepted cut lies at a neck: the bar (radius 0.35) meets a unit sphere sqrt(1 − 0.35²)
    // from its centre; the centres are one radius inside the ends of the bounding box.
    double lo = 1e300, hi = -1e300;
    for (const auto v : s.shape.mesh.vertices()) {
        lo = std::min(lo, s.shape.mesh.point(v)[0]);
        hi = std::max(hi, s.shape.mesh.point(v)[0]);
    }
    const double neck = std::sqrt(1.0 - 0.35 * 0.35);
    for (const auto& c : s.result.cuts)
        if (c.accepted) {
            const double from_centre =
                std::min(std::abs(c.position.x() - (lo + 1.0)), std::abs(c.position.x() - (hi - 1.0)));
            EXPECT_NEAR(from_centre, neck, 0.25) << c.position.transpose();
        }
    expect_connected_parts(s.shape.mesh, s.result.labels, s.result.parts);
}

// A limb of constant radius bent at a right angle: the bend does not narrow, yet the swept
// plane, kept at the upper limb's normal, meets the lower limb lengthwise and its section grows.
TEST(Segment, ALimbBentAtARightAngleIsCutAtTheBend) {
    const Segmented s = segment_shape("bent-limb");
    EXPECT_EQ(s.result.parts, 3u);  // body, upper and lower limb
    EXPECT_LT(one_minus_rand(s), 0.02);
    // The bend is at (body radius + upper length, 0, 0) = (2.8, 0, 0); one accepted cut lies
    // within a limb radius (0.3) of it.
    const Eigen::Vector3d bend(2.8, 0.0, 0.0);
    double nearest = 1e300;
    for (const auto& c : s.result.cuts)
        if (c.accepted) nearest = std::min(nearest, (c.position - bend).norm());
    EXPECT_LT(nearest, 0.3);
    expect_connected_parts(s.shape.mesh, s.result.labels, s.result.parts);
    expect_closed_loops(s.shape.mesh, s.result);
}

// How a fin shape's segmentation splits body (truth 0) and fin (truth 1): the fractions of fin
// faces in the label holding most body faces, and of body faces outside it.
std::pair<double, double> fin_split(const Segmented& s) {
    std::map<int, std::size_t> body_labels;
    for (std::size_t f = 0; f < s.shape.labels.size(); ++f)
        if (s.shape.labels[f] == 0) ++body_labels[s.result.labels[f]];
    const int body = std::max_element(body_labels.begin(), body_labels.end(), [](const auto& a, const auto& b) {
                         return a.second < b.second;
                     })->first;
    std::size_t fin_faces = 0, fin_with_body = 0, body_faces = 0, body_elsewhere = 0;
    for (std::size_t f = 0; f < s.shape.labels.size(); ++f) {
        const bool with_body = s.result.labels[f] == body;
        if (s.shape.labels[f] == 1) {
            ++fin_faces;
            fin_with_body += with_body ? 1 : 0;
        } else {
            ++body_faces;
            body_elsewhere += with_body ? 0 : 1;
        }
    }
    return {static_cast<double>(fin_with_body) / static_cast<double>(fin_faces),
            static_cast<double>(body_elsewhere) / static_cast<double>(body_faces)};
}

// A sheet on a blob: a fin 0.1 thick standing 1.0 on a body of radius 0.6 comes off where it
// joins the body: few fin faces stay with the body (those near the root: the curvature fit blurs
// the root of a sheet this thin) and no body face goes with the fin.
TEST(Segment, AThinFinIsCutWhereItJoinsTheBody) {
    const Segmented s = segment_shape("fin");
    EXPECT_LT(one_minus_rand(s), 0.03);
    const auto [fin_with_body, body_elsewhere] = fin_split(s);
    EXPECT_LT(fin_with_body, 0.15);
    EXPECT_LT(body_elsewhere, 0.02);
    expect_connected_parts(s.shape.mesh, s.result.labels, s.result.parts);
}

// The labels do not depend on how the field's sum is rounded: on the mirror planes of a
// symmetric shape the two sums differ only below the field's zero floor, which is stored as zero.
TEST(Segment, DirectAndFftSumsGiveTheSameLabelsOnSymmetricShapes) {
    for (const char* name : {"fin", "torus", "double-torus"}) {
        SCOPED_TRACE(name);
        const Segmented direct = segment_shape(name, {"field.method=direct"});
        const Segmented fft = segment_shape(name, {"field.method=fft"});
        EXPECT_EQ(direct.result.labels, fft.result.labels);
    }
}

// A low fin (0.5 high, 1.4 long, 0.1 thick on a body 1.2 thick) has no skeleton branch of its
// own and its join no change of cross-section the sweep sees: without the sheet cuts (and the
// creases) the shape is one part. The sheet cut takes it off at the join, as one loop.
TEST(Segment, ALowFinWithoutASkeletonBranchIsCutAsASheet) {
    const Segmented s = segment_shape("fin", {}, {"fin_height=0.5"});
    std::size_t sheet_cuts = 0;
    for (const auto& c : s.result.cuts) {
        if (!c.accepted || c.kind != CutKind::Sheet) continue;
        ++sheet_cuts;
        EXPECT_EQ(c.loops.size(), 1u);
        EXPECT_GT(c.to_part.z(), 0.9);  // from the join up into the fin (the fin stands along +z)
    }
    EXPECT_EQ(sheet_cuts, 1u);
    EXPECT_LT(one_minus_rand(s), 0.02);
    const auto [fin_with_body, body_elsewhere] = fin_split(s);
    EXPECT_LT(fin_with_body, 0.1);
    EXPECT_LT(body_elsewhere, 0.02);
    expect_closed_loops(s.shape.mesh, s.result);
    const Segmented off = segment_shape("fin", {"sheet.enable=false", "crease.enable=false"}, {"fin_height=0.5"});
    EXPECT_EQ(off.result.parts, 1u);
}

// A body with two wings across its middle: sweeping each half of the body towards the wings'
// branch node, the section grows where the plane meets a wing edge-on (a peak), yet the body runs
// on beyond the node as thick as before, and the grown section is no wider across than the
// body's: no cut (sweep.through_angle). The wings come off at their roots and the body stays
// whole; without the rule the body is cut in two at the wings.
TEST(Segment, ABodyRunsOnThroughItsWings) {
    const Segmented s = segment_shape("plane");
    EXPECT_EQ(s.result.parts, 3u);
    EXPECT_LT(one_minus_rand(s), 0.02);
    expect_connected_parts(s.shape.mesh, s.result.labels, s.result.parts);
    std::size_t through = 0;
    for (const auto& c : s.result.cuts)
        if (c.reason == "the tube runs on through the branch node") {
            ++through;
            EXPECT_EQ(c.kind, CutKind::Peak);
            EXPECT_GT(std::abs(c.to_part.x()), 0.9);  // along the body
        }
    EXPECT_GE(through, 1u);
    const Segmented off = segment_shape("plane", {"sweep.through_angle=0"});
    EXPECT_GT(off.result.parts, 3u);
    EXPECT_GT(one_minus_rand(off), 0.1);
}

// A thin frame: two rings (tube radius 0.06) and a bridge, 4.7 long. At 96³ the tubes are about
// 2.4 voxels across: the voxels hold the two tunnels but the skeleton is one branch without a
// ring, and every cut separates nothing. With the defaults (voxel.ring_refine) the run goes on to
// 144³, where the skeleton has its rings, and the rings and the bridge come apart. voxel.min_radius
// 2 chooses the grid from the surface's median medial radius (0.87 voxels at 96: about 220) in one
// step.
TEST(Segment, AThinFrameIsSegmentedOnAGridThatHoldsItsRings) {
    auto expect_frame = [](const Segmented& s) {
        EXPECT_TRUE(s.result.grid.finer);
        EXPECT_GT(s.result.grid.resolution, 96);
        EXPECT_LE(s.result.grid.resolution, 256);  // voxel.max_resolution
        EXPECT_GE(s.result.parts, 3u);
        EXPECT_LE(s.result.parts, 5u);
        EXPECT_LT(one_minus_rand(s), 0.08);
        expect_connected_parts(s.shape.mesh, s.result.labels, s.result.parts);
    };
    const Segmented plain = segment_shape("glasses");
    expect_frame(plain);
    EXPECT_EQ(plain.result.grid.ring_refinements, 1);
    EXPECT_EQ(plain.result.levels.front().skeleton.analysis.rings, 2);
    const Segmented chosen = segment_shape("glasses", {"voxel.min_radius=2"});
    expect_frame(chosen);
    EXPECT_EQ(chosen.result.grid.ring_refinements, 0);
    EXPECT_LT(chosen.result.grid.median_radius, 1.5);
    EXPECT_LT(one_minus_rand(chosen), 0.04);
    // Neither: one part at 96³.
    const Segmented coarse = segment_shape("glasses", {"voxel.ring_refine=false"});
    EXPECT_FALSE(coarse.result.grid.finer);
    EXPECT_EQ(coarse.result.parts, 1u);
}

TEST(Segment, DumbbellCanKeepTheBarWithAnEnd) {
    // Two parts instead of three: only troughs (the first neck) make cuts, one level (and the
    // creases inside the parts, which would find the second neck, are off).
    const Segmented s =
        segment_shape("dumbbell", {"sweep.peak=100", "hierarchy.max_level=1", "crease.every_part=false"});
    EXPECT_EQ(s.result.parts, 2u);
}

TEST(Segment, LShapeSplitsAtTheCorner) {
    const Segmented s = segment_shape("L");
    EXPECT_EQ(s.result.parts, 2u);
    // The corner cube is [0, 1]² in (x, y): the boundary stays in the corner region and runs
    // through the inner crease (the line x = y = 1).
    std::size_t accepted = 0;
    for (const auto& c : s.result.cuts) {
        if (!c.accepted) continue;
        ++accepted;
        double crease = 1e300;
        for (const auto& loop : c.loops)
            for (int v : loop) {
                const auto& p = s.shape.mesh.point(s.shape.mesh.vertex_handle(static_cast<unsigned>(v)));
                EXPECT_LT(std::max(p[0], p[1]), 1.2) << p;
                crease = std::min(crease, std::hypot(p[0] - 1.0, p[1] - 1.0));
            }
        EXPECT_LT(crease, 0.1);
    }
    EXPECT_EQ(accepted, 1u);
    EXPECT_LT(one_minus_rand(s), 0.05);  // the foot is cut off the upright, which keeps the corner
    // The per-sample G of the paper's formula never passes the thresholds at this resolution;
    // the per-radius G does (see the README).
    EXPECT_EQ(segment_shape("L", {"sweep.g_step_radius=0"}).result.parts, 1u);
}

namespace {

// The candidates of the L's one profile inside the corner cube (x, y < 1.2).
std::vector<CuttingPoint> corner_candidates(const Segmented& s) {
    std::vector<CuttingPoint> out;
    const auto& level = s.result.levels.at(0);
    for (const auto& prof : level.profiles)
        for (const auto& c : prof.candidates) {
            const Eigen::Vector3d w = level.geom.world(c.position);
            if (w.x() < 1.2 && w.y() < 1.2) out.push_back(c);
        }
    return out;
}

}  // namespace

TEST(Segment, LShapeProfileAndTheExclusionRule) {
    // Fig. 4 of the paper: sweeping round the corner, G(p) peaks where the plane meets the
    // upright and dips where the section shrinks back; the dip's candidate lies in the peak's
    // space, and the exclusion rule removes it.
    const Segmented s = segment_shape("L");
    ASSERT_EQ(s.result.levels.at(0).profiles.size(), 1u);
    const auto& prof = s.result.levels[0].profiles[0];
    const auto corner = corner_candidates(s);
    ASSERT_EQ(corner.size(), 2u);
    EXPECT_EQ(corner[0].kind, CutKind::Peak);
    EXPECT_GT(corner[0].strength, 0.4);  // the spec's peak threshold
    EXPECT_TRUE(corner[0].kept);
    EXPECT_EQ(corner[1].kind, CutKind::Trough);
    EXPECT_GT(corner[1].strength, 0.1);  // a trough below sweep.trough
    EXPECT_FALSE(corner[1].kept);
    double lowest = 0.0;
    for (std::size_t i = corner[0].sample; i < corner[1].sample; ++i) lowest = std::min(lowest, prof.g[i]);
    EXPECT_LT(lowest, -0.1);
    // Without the rule both stay candidates.
    const auto all = corner_candidates(segment_shape("L", {"sweep.exclusion=false"}));
    ASSERT_EQ(all.size(), 2u);
    EXPECT_TRUE(all[0].kept && all[1].kept);
}

TEST(Segment, TShapeLosesItsStem) {
    // The core skeleton ends in an attracting node where stem and crossbar meet; both arms of
    // the crossbar are traced from it, and the stem is cut below the crossbar.
    expect_shape_parts("T", 2);
}

TEST(Segment, DuoSpheresSplitIntoTheTwoSpheres) {
    expect_shape_parts("duo-spheres", 2);
}

namespace {
// The share of truth part `part`'s faces in the label that holds most of them, and that label.
std::pair<double, int> majority(const Segmented& s, int part) {
    std::map<int, std::size_t> count;
    std::size_t total = 0;
    for (std::size_t f = 0; f < s.shape.labels.size(); ++f)
        if (s.shape.labels[f] == part) {
            ++count[s.result.labels[f]];
            ++total;
        }
    const auto best =
        std::max_element(count.begin(), count.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
    return {static_cast<double>(best->second) / static_cast<double>(total), best->first};
}
}  // namespace

TEST(Segment, DoubleTorusCyclesAreDivided) {
    // Its skeleton is a theta graph: no branch is a ring, every branch is on a cycle. One cut
    // on such a branch separates nothing; two together cut a part off. Each torus is mostly one
    // part, and the two are different parts (the join may be a part of its own).
    const Segmented s = segment_shape("double-torus");
    EXPECT_GE(s.result.parts, 2u);
    const auto [share1, label1] = majority(s, 0);
    const auto [share2, label2] = majority(s, 1);
    EXPECT_GT(share1, 0.8);
    EXPECT_GT(share2, 0.8);
    EXPECT_NE(label1, label2);
    EXPECT_LT(one_minus_rand(s), 0.2);
    expect_connected_parts(s.shape.mesh, s.result.labels, s.result.parts);
    expect_closed_loops(s.shape.mesh, s.result);
}

TEST(Segment, TorusIsDividedByTheRingConstraint) {
    // Two ring cuts, at the smallest section and on the half opposite it: two arcs, the smaller
    // at least a quarter of the ring.
    const Segmented s = segment_shape("torus");
    ASSERT_EQ(s.result.parts, 2u);
    const auto smaller = static_cast<double>(std::count(s.result.labels.begin(), s.result.labels.end(), 1));
    const double faces = static_cast<double>(s.result.labels.size());
    EXPECT_GT(std::min(smaller, faces - smaller), 0.25 * faces);
    expect_connected_parts(s.shape.mesh, s.result.labels, s.result.parts);
    std::size_t ring = 0;
    for (const auto& c : s.result.cuts) ring += c.accepted && c.kind == CutKind::Ring;
    EXPECT_GE(ring, 1u);
}

TEST(Segment, SameResultAtOneAndTwoThreads) {
    // The parts of a level are refined in parallel and joined in label order: the labels, and the
    // order of the levels and cuts, are those of one thread.
    auto run = [](std::size_t threads) {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, threads);
        return segment_shape("quadruped").result;
    };
    const SegmentResult one = run(1), two = run(2);
    EXPECT_EQ(one.labels, two.labels);
    ASSERT_GT(one.levels.size(), 2u) << "the quadruped's parts are refined";
    ASSERT_EQ(one.levels.size(), two.levels.size());
    for (std::size_t i = 0; i < one.levels.size(); ++i) {
        EXPECT_EQ(one.levels[i].level, two.levels[i].level) << i;
        EXPECT_EQ(one.levels[i].parent_label, two.levels[i].parent_label) << i;
        EXPECT_EQ(one.levels[i].geom.dims, two.levels[i].geom.dims) << i;
    }
    ASSERT_EQ(one.cuts.size(), two.cuts.size());
    for (std::size_t i = 0; i < one.cuts.size(); ++i) {
        EXPECT_EQ(one.cuts[i].level, two.cuts[i].level) << i;
        EXPECT_EQ(one.cuts[i].accepted, two.cuts[i].accepted) << i;
        EXPECT_EQ(one.cuts[i].position, two.cuts[i].position) << i;
        EXPECT_EQ(one.cuts[i].loops, two.cuts[i].loops) << i;
    }
    EXPECT_EQ(one.paths, two.paths);
}

TEST(Segment, WritesEveryOutput) {
    const Segmented s = segment_shape("star");
    test::TempDir dir;
    write_segmentation(dir.path(), s.shape.mesh, s.result, Config(segment_schema()), {{"mesh", "star"}});
    for (const char* f : {"labels.seg", "segmented.ply", "cutting_points.csv", "profiles.csv", "boundaries.obj",
                          "zones.obj", "report.json", "skeleton/skeleton.obj"})
        EXPECT_TRUE(std::filesystem::exists(dir.path() / f)) << f;
    EXPECT_EQ(read_seg(dir.path() / "labels.seg", s.shape.mesh.n_faces()), s.result.labels);
    const std::string report = test::read_file(dir.path() / "report.json");
    EXPECT_NE(report.find("\"parts\": 6"), std::string::npos);
}

TEST(Segment, HierarchyRefinesParts) {
    // A limb bent by 75 degrees: level 0 cuts it off the body at the narrowing; the bend's cut on
    // the whole shape's skeleton is refused (its boundary too weak), the one on the limb's own,
    // re-voxelized at level 1, is taken.
    const std::vector<std::string> bent{"turn=75"};
    const Segmented one = segment_shape("bent-limb", {"hierarchy.max_level=1"}, bent);
    const Segmented two = segment_shape("bent-limb", {"hierarchy.max_level=2"}, bent);
    EXPECT_EQ(one.result.parts, 2u);
    EXPECT_EQ(two.result.parts, 3u);
    std::size_t refined = 0;
    for (const auto& c : two.result.cuts) refined += c.accepted && c.level == 1;
    EXPECT_EQ(refined, 1u);
    EXPECT_LT(one_minus_rand(two), 0.03);
    EXPECT_GT(one_minus_rand(one), one_minus_rand(two) + 0.03);
    expect_connected_parts(two.shape.mesh, two.result.labels, two.result.parts);
    expect_closed_loops(two.shape.mesh, two.result);
}

TEST(Segment, EverySharedMeshSegmentsAt96) {
    SKELSEG_REQUIRE_DATA(data);
    Config config(segment_schema());
    std::size_t refined = 0;
    for (const auto& entry : std::filesystem::directory_iterator(data / "meshes")) {
        SCOPED_TRACE(entry.path().filename().string());
        const LoadedMesh m = load_mesh(entry.path());
        const SegmentResult r = segment_mesh(m.mesh.tri, config);
        EXPECT_EQ(r.labels.size(), m.mesh.n_faces());
        // Every shared mesh has parts people name (limbs, ears, a head, a tail, fingers).
        EXPECT_GE(r.parts, 2u);
        // The refinements' boundaries and zones are carried over to the input mesh.
        expect_closed_loops(m.mesh.tri, r);
        for (const auto& c : r.cuts) {
            refined += c.accepted && c.level > 0;
            // Its level run, of its depth, swept the branch it is on: the profile has it as a
            // candidate (level and profile alone repeat across the parts of one depth).
            ASSERT_LT(c.run, r.levels.size());
            EXPECT_EQ(r.levels[c.run].level, c.level);
            if (c.kind == CutKind::Sheet) continue;  // a flat appendage's cut lies on no profile
            ASSERT_LT(c.profile, r.levels[c.run].profiles.size());
            const auto& cands = r.levels[c.run].profiles[c.profile].candidates;
            EXPECT_TRUE(c.kind == CutKind::Ring ||
                        std::any_of(cands.begin(), cands.end(),
                                    [&](const CuttingPoint& k) { return k.sample == c.sample && k.kind == c.kind; }))
                << "run " << c.run << " profile " << c.profile << " sample " << c.sample;
            for (int f : c.zone_faces) ASSERT_LT(static_cast<std::size_t>(f), m.mesh.n_faces());
            for (const auto& e : c.zone_outline)
                EXPECT_TRUE(m.mesh.tri
                                .find_halfedge(m.mesh.tri.vertex_handle(static_cast<unsigned>(e[0])),
                                               m.mesh.tri.vertex_handle(static_cast<unsigned>(e[1])))
                                .is_valid());
        }
    }
    EXPECT_GT(refined, 0u) << "no refinement accepted a cut: the carry-over is untested";
}

namespace {
// The mean 1 − RI of `labels` over the human segmentations of dev model `model` (none: a failure).
double mean_one_minus_rand(const std::filesystem::path& data, const std::string& model, const TriMesh& mesh,
                           const Labels& labels) {
    double sum = 0;
    int refs = 0;
    for (const auto& entry : std::filesystem::directory_iterator(data / "psb-dev/seg" / model)) {
        sum += score_segmentation(mesh, labels, read_seg(entry.path(), mesh.n_faces())).rand_index;
        ++refs;
    }
    EXPECT_GT(refs, 0) << "no reference segmentation of model " << model;
    return refs > 0 ? sum / refs : 1.0;
}
}  // namespace

// The same surface finely tessellated gives the same parts: armadillo_15k subdivided to 4× and
// 16× its faces against its own labels, each face's children taking its label (docs/method.md §7:
// the curvature and the boundary's capacity are measured at a scale set by the voxels).
TEST(Segment, AFinerTessellationOfTheSameSurfaceGivesTheSameParts) {
    SKELSEG_REQUIRE_DATA(data);
    const LoadedMesh m = load_mesh(data / "meshes/armadillo_15k.obj");
    const Config config(segment_schema());
    const SegmentResult coarse = segment_mesh(m.mesh.tri, config);
    TriMesh fine = m.mesh.tri;
    Labels expected = coarse.labels;
    for (int times = 1; times <= 2; ++times) {
        SCOPED_TRACE(fmt::format("subdivided {} times", times));
        fine = test::midpoint_subdivision(fine);
        Labels children(expected.size() * 4);
        for (std::size_t f = 0; f < children.size(); ++f) children[f] = expected[f / 4];
        expected = std::move(children);
        ASSERT_EQ(fine.n_faces(), expected.size());
        const SegmentResult r = segment_mesh(fine, config);
        EXPECT_LE(score_segmentation(fine, r.labels, expected).rand_index, 0.05);
    }
}

TEST(Segment, LoneRingCutsOfOneCyclePairUp) {
    // The dev split's chair 101: its back is a frame (genus 1) whose loop the skeleton carries in
    // several branches, each with one cut that separates nothing alone. Paired, they cut the back
    // off as people do (mean 1 − RI over the references 0.06; before the pairing 0.39).
    SKELSEG_REQUIRE_DATA(data);
    const LoadedMesh m = load_mesh(data / "psb-dev/off/101.off");
    Config config(segment_schema());
    const SegmentResult r = segment_mesh(m.mesh.tri, config);
    std::size_t paired = 0;
    for (const auto& c : r.cuts) paired += c.accepted && !c.paired_with.empty();
    EXPECT_GE(paired, 1u);
    EXPECT_LT(mean_one_minus_rand(data, "101", m.mesh.tri, r.labels), 0.15);
}

TEST(Segment, FingersSideBySideAreCutOff) {
    // The dev split's hand 183: three fingers lie side by side, and a finger's zone reaches over
    // the palm onto its neighbours. The cut closed over the whole surface (boundary.close) also
    // rings the neighbours' tips; those islands go with the rest and the finger comes off (mean
    // 1 − RI over the references 0.16; while islands refused the cut, 0.30 and 6 parts).
    SKELSEG_REQUIRE_DATA(data);
    const LoadedMesh m = load_mesh(data / "psb-dev/off/183.off");
    Config config(segment_schema());
    const SegmentResult r = segment_mesh(m.mesh.tri, config);
    EXPECT_GE(r.parts, 7u);  // a palm and five fingers at least
    EXPECT_LT(mean_one_minus_rand(data, "183", m.mesh.tri, r.labels), 0.2);
    expect_closed_loops(m.mesh.tri, r);
}

TEST(Segment, CupIsBodyAndHandleAndTheBowlOnePart) {
    // The handle's loop runs back over the cup's thin wall: its two cuts make the handle the part
    // (the thinner side), not the wall between them, which spreads past both zones.
    expect_shape_parts("cup", 2);
    expect_shape_parts("bowl", 1);
}

TEST(Segment, PerturbedCupsAreBodyAndHandle) {
    // Cut from its handle, the body keeps a false ring round the rim, broken at its thinnest edge;
    // where it breaks shapes the body's skeleton. Read at the voxel nearest each edge's midpoint,
    // the rim's edges tied in whole runs and the break fell where the distances' last bits put it
    // (at seeds 3, 4 and 5: 5, 5 and 10 parts); interpolated, every cup varied by 5% is two parts.
    for (const int seed : {3, 4, 5}) {
        SCOPED_TRACE(seed);
        const Segmented s = segment_shape("cup", {}, {fmt::format("seed={}", seed), "perturb=0.05"});
        EXPECT_EQ(s.result.parts, 2u);
        EXPECT_LT(one_minus_rand(s), 0.05);
    }
}

namespace {
// Two unit cubes as one OFF mesh, the second moved by dx along x.
std::string two_cubes_off(double dx) {
    std::string off = "OFF\n16 24 0\n";
    for (int c = 0; c < 2; ++c)
        for (const auto& p : {"0 0 0", "1 0 0", "1 1 0", "0 1 0", "0 0 1", "1 0 1", "1 1 1", "0 1 1"}) {
            std::istringstream in(p);
            double x, y, z;
            in >> x >> y >> z;
            off += fmt::format("{} {} {}\n", x + c * dx, y, z);
        }
    const int faces[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                              {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
    for (int c = 0; c < 2; ++c)
        for (const auto& f : faces) off += fmt::format("3 {} {} {}\n", f[0] + 8 * c, f[1] + 8 * c, f[2] + 8 * c);
    return off;
}
}  // namespace

TEST(Segment, PiecesApartInTheVolumeArePartsAndOverlappingOnesOneVolume) {
    skelseg::test::TempDir dir;
    Config config(segment_schema());
    for (const auto& [dx, pieces] : {std::pair{3.0, 2u}, std::pair{0.5, 1u}}) {
        SCOPED_TRACE(dx);
        skelseg::test::write_file(dir / "cubes.off", two_cubes_off(dx));
        const LoadedMesh m = load_mesh(dir / "cubes.off");
        const SegmentResult r = segment_mesh(m.mesh.tri, config);
        EXPECT_EQ(r.levels.front().volume_pieces, pieces);
        if (pieces == 2) {
            EXPECT_GE(r.parts, 2u);
            // No label spans both cubes.
            for (std::size_t f = 0; f < 12; ++f)
                for (std::size_t g = 12; g < 24; ++g) EXPECT_NE(r.labels[f], r.labels[g]);
        }
    }
}

// segment.parts = k on the quadruped (7 parts of its own): k parts for k = 2…7, each connected,
// and each of the shape's parts lies (≥ 95% of its faces) in one of them: fewer parts are unions
// of the shape's, by merging. At k = 8 the relaxed salience tests add cuts.
// With more parts asked than the salience tests give, the hierarchy runs again with relaxed tests;
// the upstream stages of level 0 (and of every part that comes out the same) are the first run's,
// not computed again, and the stage cache is not involved (cache.dir is empty).
TEST(Segment, ARelaxedRunTakesTheUpstreamStagesComputedBefore) {
    const ShapeResult shape = make_shape("quadruped");
    Config config(segment_schema());
    config.set("segment.parts", std::int64_t{8});
    const SegmentResult r = segment_mesh(shape.mesh, config);
    ASSERT_GT(r.salience_relaxed, 0);
    ASSERT_FALSE(r.levels.empty());
    EXPECT_TRUE(r.levels[0].upstream_cached);
    EXPECT_EQ(r.levels[0].seconds_field, 0.0);
    std::size_t reused = 0;
    for (const auto& l : r.levels) reused += l.upstream_cached ? 1 : 0;
    EXPECT_GE(reused, 7u) << "level 0 and the six parts the first run refined";
}

TEST(Segment, APartCountGivesThatManyPartsOnTheQuadruped) {
    const ShapeResult shape = make_shape("quadruped");
    // The default rule (salience) at every k, the others at every second k.
    for (const std::string merge : {"salience", "concavity", "smallest", "hierarchy"})
        for (int k = merge == "hierarchy" ? 3 : 2; k <= 8; k += merge == "salience" ? 1 : 2) {
            SCOPED_TRACE(fmt::format("k = {}, segment.merge = {}", k, merge));
            Config config(segment_schema());
            config.set("segment.parts", std::int64_t{k});
            config.set("segment.merge", merge);
            const SegmentResult r = segment_mesh(shape.mesh, config);
            EXPECT_EQ(r.parts, static_cast<std::size_t>(k));
            EXPECT_EQ(r.parts_requested, static_cast<std::size_t>(k));
            // Down to k from the shape's 7 by merging; above 7 the relaxed tests cut more (then merge to k).
            if (k <= 7) {
                EXPECT_EQ(r.parts_merged, static_cast<std::size_t>(7 - k));
            }
            EXPECT_EQ(r.salience_relaxed > 0, k > 7);
            expect_connected_parts(shape.mesh, r.labels, r.parts);
            if (k > 7) continue;
            std::map<std::pair<int, int>, std::size_t> overlap;
            std::map<int, std::size_t> size;
            for (std::size_t f = 0; f < r.labels.size(); ++f) {
                ++overlap[{shape.labels[f], r.labels[f]}];
                ++size[shape.labels[f]];
            }
            for (const auto& [part, faces] : size) {
                std::size_t best = 0;
                for (const auto& [key, n] : overlap)
                    if (key.first == part) best = std::max(best, n);
                EXPECT_GE(static_cast<double>(best), 0.95 * static_cast<double>(faces)) << "shape part " << part;
            }
        }
}

// Each part's hierarchy path starts with its level-0 part, and segment.merge = hierarchy undoes the
// finest cuts first: on the double torus (one cut at each of levels 0, 1 and 2) a request for as
// many parts as level 0 made gives back exactly level 0's parts.
TEST(Segment, TheHierarchyMergeUndoesTheFinestCutsFirst) {
    const ShapeResult shape = make_shape("double-torus");
    const SegmentResult all = segment_mesh(shape.mesh, Config(segment_schema()));
    ASSERT_EQ(all.paths.size(), all.parts);
    std::set<int> level0;
    std::size_t deepest = 0;
    for (const auto& path : all.paths) {
        ASSERT_FALSE(path.empty());
        level0.insert(path.front());
        deepest = std::max(deepest, path.size());
    }
    ASSERT_GE(level0.size(), 2u);
    ASSERT_GT(all.parts, level0.size()) << "the shape no longer has a level-1 cut to undo";
    ASSERT_GE(deepest, 3u);
    Config config(segment_schema());
    config.set("segment.parts", static_cast<std::int64_t>(level0.size()));
    config.set("segment.merge", std::string("hierarchy"));
    const SegmentResult merged = segment_mesh(shape.mesh, config);
    EXPECT_EQ(merged.parts, level0.size());
    EXPECT_EQ(merged.parts_merged, all.parts - level0.size());
    // Merged part ↔ level-0 part, one to one.
    std::set<std::pair<int, int>> pairs;
    for (std::size_t f = 0; f < merged.labels.size(); ++f)
        pairs.insert({merged.labels[f], all.paths[static_cast<std::size_t>(all.labels[f])].front()});
    EXPECT_EQ(pairs.size(), level0.size());
    for (std::size_t f = 0; f < merged.labels.size(); ++f)
        ASSERT_EQ(merged.paths[static_cast<std::size_t>(merged.labels[f])].front(),
                  all.paths[static_cast<std::size_t>(all.labels[f])].front());
}

// A part whose refinement fails (here: forced through the level set without closing its cut-open
// boundary, so its interior is empty) stays one part; the failure is recorded, with what the
// failed attempt had recorded removed, and the run goes on.
TEST(Segment, APartThatFailsToRefineIsRecordedAndLeftWhole) {
    const Segmented plain = segment_shape("quadruped", {"hierarchy.max_level=1"});
    const Segmented s =
        segment_shape("quadruped", {"voxel.fill_holes=false", "voxel.method=level-set", "hierarchy.max_level=2"});
    EXPECT_EQ(s.result.labels, plain.result.labels);
    EXPECT_EQ(s.result.levels.size(), 1u);
    EXPECT_EQ(s.result.cuts.size(), plain.result.cuts.size());
    ASSERT_EQ(s.result.part_failures.size(), 7u);
    for (const auto& f : s.result.part_failures) {
        EXPECT_EQ(f.level, 1);
        EXPECT_FALSE(f.error.empty());
    }
    const auto report = segmentation_report(s.shape.mesh, s.result, Config(segment_schema()));
    ASSERT_TRUE(report.contains("part_failures"));
    EXPECT_EQ(report["part_failures"].size(), 7u);
}

// A star whose arms are 3.4 voxels across at the default grid: the field has no critical point in
// them and the skeleton reaches one arm pair only; the concave creases where the arms join divide
// the part the skeleton left whole (crease.every_part). Off, it came out in 3 parts (1 − RI 0.28).
TEST(Segment, AStarWithThinArmsHasSixPartsAtTheDefaultGrid) {
    Config shape(shape_schema("star"));
    shape.set("arm_radius", 0.1);
    shape.set("resolution", std::int64_t{160});
    const ShapeResult s = make_shape("star", shape);
    const SegmentResult r = segment_mesh(s.mesh, Config(segment_schema()));
    EXPECT_EQ(r.parts, 6u);
    EXPECT_LT(score_segmentation(s.mesh, r.labels, s.labels).rand_index, 0.05);
    expect_connected_parts(s.mesh, r.labels, r.parts);
}

// A star whose arms (0.04 across) are thinner than a voxel at the default grid (0.05): the
// interior holds the body alone, so no skeleton reaches the arms and no cut is tried. With the
// creases off, the arms were the body's; unresolved.enable makes each arm's surface, which no
// interior voxel holds, a part of its own. One arm runs along a row of voxel centres and keeps a
// line of interior voxels, so it stays with the body: 5 of the 6 parts.
TEST(Segment, SurfaceThinnerThanAVoxelIsAPartOfItsOwn) {
    Config shape(shape_schema("star"));
    shape.set("arm_radius", 0.02);
    shape.set("arm_length", 1.5);
    shape.set("resolution", std::int64_t{512});
    const ShapeResult s = make_shape("star", shape);
    Config config(segment_schema());
    config.set("crease.enable", false);
    const SegmentResult r = segment_mesh(s.mesh, config);
    EXPECT_GE(r.parts, 5u);
    EXPECT_LE(r.parts, 6u);
    EXPECT_LT(score_segmentation(s.mesh, r.labels, s.labels).rand_index, 0.05);
    expect_connected_parts(s.mesh, r.labels, r.parts);
    // Without it, and without the sheet cuts (the arms' roots, which the voxels hold in part,
    // are thin surface on a blob), the star is one part: nothing else cuts surface the voxels
    // do not hold.
    config.set("unresolved.enable", false);
    config.set("sheet.enable", false);
    const SegmentResult whole = segment_mesh(s.mesh, config);
    EXPECT_EQ(whole.parts, 1u);
}

// The binary cut's weight options are checked before any work (a negative epsilon would make the
// reciprocal weights negative and the min cut meaningless).
TEST(BinaryCut, OptionsOutOfRangeAreConfigErrors) {
    const ShapeResult shape = make_shape("duo-spheres");
    BinaryCutOptions bad;
    bad.weights.epsilon = -1.0;
    EXPECT_THROW(binary_cut(shape.mesh, {0}, {1}, bad), ConfigError);
    bad = {};
    bad.weights.melax_symmetry = "median";
    EXPECT_THROW(binary_cut(shape.mesh, {0}, {1}, bad), ConfigError);
}

// With cache.dir, a second segmentation reads every level's voxelize, field and skeleton from the
// cache and gives the same labels, cuts and skeletons; entries damaged on disk are recomputed,
// with the same answer again.
TEST(Segment, TheStageCacheGivesTheSameSegmentation) {
    skelseg::test::TempDir dir;
    const ShapeResult shape = make_shape("double-torus");
    const SegmentResult plain = segment_mesh(shape.mesh, Config(segment_schema()));
    Config config(segment_schema());
    config.set("cache.dir", (dir / "cache").string());
    auto same = [&](const SegmentResult& r) {
        EXPECT_EQ(r.labels, plain.labels);
        ASSERT_EQ(r.levels.size(), plain.levels.size());
        for (std::size_t l = 0; l < r.levels.size(); ++l) {
            EXPECT_EQ(r.levels[l].skeleton.graph.points, plain.levels[l].skeleton.graph.points);
            EXPECT_EQ(r.levels[l].skeleton.graph.edges, plain.levels[l].skeleton.graph.edges);
            EXPECT_EQ(r.levels[l].skeleton.analysis.branches.size(), plain.levels[l].skeleton.analysis.branches.size());
            EXPECT_EQ(r.levels[l].skeleton.critical_points.size(), plain.levels[l].skeleton.critical_points.size());
            EXPECT_EQ(r.levels[l].geom.dims, plain.levels[l].geom.dims);
        }
        ASSERT_EQ(r.cuts.size(), plain.cuts.size());
        for (std::size_t c = 0; c < r.cuts.size(); ++c) EXPECT_EQ(r.cuts[c].loops, plain.cuts[c].loops);
    };
    const SegmentResult first = segment_mesh(shape.mesh, config);
    same(first);
    for (const auto& l : first.levels) EXPECT_FALSE(l.upstream_cached);
    const SegmentResult second = segment_mesh(shape.mesh, config);
    same(second);
    for (const auto& l : second.levels) EXPECT_TRUE(l.upstream_cached);
    std::size_t damaged = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir / "cache")) {
        std::string bytes = skelseg::test::read_file(e.path());
        bytes[bytes.size() / 3] ^= 0x01;
        skelseg::test::write_file(e.path(), bytes);
        ++damaged;
    }
    EXPECT_EQ(damaged, plain.levels.size());
    const SegmentResult third = segment_mesh(shape.mesh, config);
    same(third);
    for (const auto& l : third.levels) EXPECT_FALSE(l.upstream_cached);
    // An upstream key changes the entry: a new one is computed beside the old.
    config.set("skeleton.prune_length", 9.0);
    const SegmentResult other = segment_mesh(shape.mesh, config);
    EXPECT_FALSE(other.levels.front().upstream_cached);
}

// The typed options tree: its defaults are the schema's (the same segmentation from
// SegmentOptions{} as from a default config), a config's keys land in their stage's field
// (weights.* included), and a field set out of its key's range in code is the key's ConfigError
// before any work.
TEST(Segment, TheOptionsTreeIsTheConfigsTypedForm) {
    const ShapeResult shape = make_shape("dumbbell");
    const SegmentResult from_config = segment_mesh(shape.mesh, Config(segment_schema()));
    const SegmentResult from_struct = segment_mesh(shape.mesh, SegmentOptions{});
    EXPECT_EQ(from_struct.labels, from_config.labels);
    EXPECT_EQ(from_struct.cuts.size(), from_config.cuts.size());

    Config config(segment_schema());
    config.set("weights.lambda", 0.25);
    config.set("sweep.trough", -0.2);
    config.set("salience.max_boundary_strength", -0.5);
    config.set("hierarchy.max_level", std::int64_t{2});
    config.set("segment.merge", std::string("smallest"));
    const SegmentOptions o = segment_options(config);
    EXPECT_EQ(o.weights.lambda, 0.25);
    EXPECT_EQ(o.sweep.trough, -0.2);
    EXPECT_EQ(o.salience.max_strength, -0.5);
    EXPECT_EQ(o.hierarchy.max_level, 2);
    EXPECT_EQ(o.part_count.merge, MergeRule::Smallest);
    Config back(segment_schema());
    segment_keys().write(o, back);
    EXPECT_EQ(back.to_toml(), config.to_toml());

    SegmentOptions bad;
    bad.salience.min_area = 0.9;
    try {
        segment_mesh(shape.mesh, bad);
        ADD_FAILURE() << "no ConfigError";
    } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("salience.min_area"), std::string::npos) << e.what();
    }
}

namespace {

// The mesh with every point moved: scaled by `scale` about the origin, then shifted.
TriMesh placed(const TriMesh& mesh, const Eigen::Vector3d& shift, double scale = 1.0) {
    TriangleSoup soup = soup_of(mesh);
    for (auto& p : soup.points) p = p * scale + shift;
    return build_mesh(soup).tri;
}

SegmentResult segment_with(const TriMesh& mesh, const std::vector<std::string>& sets) {
    Config config(segment_schema());
    for (const auto& kv : sets) {
        const auto eq = kv.find('=');
        config.set_from_string(kv.substr(0, eq), kv.substr(eq + 1));
    }
    return segment_mesh(mesh, config);
}

}  // namespace

// With the lattice anchored at the bounding box, a mesh moved by any fraction of a voxel, moved
// far from the origin or scaled is sampled at the same places: the same labels, face for face.
TEST(Segment, ABoxAnchoredLatticeGivesTheSameLabelsWhereverTheMeshLies) {
    const std::vector<std::string> sets = {"voxel.anchor=box", "cache.enable=false"};
    std::mt19937 rng(20261225);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (const char* name : {"dumbbell", "star"}) {
        const ShapeResult shape = make_shape(name, resolve_config(shape_schema(name), std::nullopt, {}));
        const SegmentResult base = segment_with(shape.mesh, sets);
        const double voxel = bounding_box(shape.mesh).extent().maxCoeff() / 96.0;
        for (int trial = 0; trial < 6; ++trial) {
            const Eigen::Vector3d shift(unit(rng) * voxel, unit(rng) * voxel, unit(rng) * voxel);
            EXPECT_EQ(segment_with(placed(shape.mesh, shift), sets).labels, base.labels)
                << name << " moved by (" << shift.transpose() / voxel << ") voxels";
        }
        EXPECT_EQ(segment_with(placed(shape.mesh, Eigen::Vector3d(1e3, -2e3, 5e2)), sets).labels, base.labels)
            << name << " moved far from the origin";
        EXPECT_EQ(segment_with(placed(shape.mesh, Eigen::Vector3d::Zero(), 1000.0), sets).labels, base.labels)
            << name << " scaled by 1000";
    }
}

// Nothing depends on the file's order: the curvature's sums run in an order of the geometry's,
// ties go by position, and the parts are numbered by geometry (largest first), so the same
// surface written with its vertices and faces in another order, each face's corners turned,
// gets the same labels on every built-in shape.
TEST(Segment, TheSameSurfaceInAnotherFileOrderGetsTheSameLabels) {
    for (const char* name : {"duo-spheres", "dumbbell", "torus", "double-torus", "cup", "bowl", "star", "quadruped"}) {
        const ShapeResult shape = make_shape(name, resolve_config(shape_schema(name), std::nullopt, {}));
        const TriangleSoup soup = soup_of(shape.mesh);
        const SegmentResult base = segment_with(shape.mesh, {"cache.enable=false"});
        std::mt19937 rng(7);
        std::vector<int> vorder(soup.points.size()), forder(soup.triangles.size());
        std::iota(vorder.begin(), vorder.end(), 0);
        std::iota(forder.begin(), forder.end(), 0);
        std::shuffle(vorder.begin(), vorder.end(), rng);
        std::shuffle(forder.begin(), forder.end(), rng);
        std::vector<int> new_index(vorder.size());
        TriangleSoup other;
        for (std::size_t k = 0; k < vorder.size(); ++k) {
            other.points.push_back(soup.points[static_cast<std::size_t>(vorder[k])]);
            new_index[static_cast<std::size_t>(vorder[k])] = static_cast<int>(k);
        }
        for (std::size_t k = 0; k < forder.size(); ++k) {
            const auto& t = soup.triangles[static_cast<std::size_t>(forder[k])];
            const std::size_t turn = k % 3;
            std::array<int, 3> u{};
            for (std::size_t c = 0; c < 3; ++c) u[c] = new_index[static_cast<std::size_t>(t[(c + turn) % 3])];
            other.triangles.push_back(u);
        }
        other.source_face.resize(other.triangles.size());
        std::iota(other.source_face.begin(), other.source_face.end(), std::size_t{0});
        other.faces_in_file = other.triangles.size();
        const SegmentResult r = segment_with(build_mesh(other).tri, {"cache.enable=false"});
        Labels back(r.labels.size());
        for (std::size_t k = 0; k < forder.size(); ++k) back[static_cast<std::size_t>(forder[k])] = r.labels[k];
        EXPECT_EQ(back, base.labels) << name;
        // Part 0 is the largest.
        std::vector<double> area(base.parts, 0.0);
        for (auto fh : shape.mesh.faces())
            area[static_cast<std::size_t>(base.labels[static_cast<std::size_t>(fh.idx())])] +=
                face_area(shape.mesh, fh);
        EXPECT_EQ(std::max_element(area.begin(), area.end()) - area.begin(), 0) << name;
    }
}
