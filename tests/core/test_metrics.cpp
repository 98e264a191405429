#include "core/detail/metrics.hpp"
#include "core/labels.hpp"
#include "core/mesh_io.hpp"
#include "core/metrics.hpp"
#include "test_support.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

using namespace skelseg;

namespace {

TriMesh grid(int n) {
    TriangleSoup s;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) s.points.emplace_back(i, j, 0);
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const int a = j * (n + 1) + i;
            s.triangles.push_back({a, a + 1, a + n + 2});
            s.triangles.push_back({a, a + n + 2, a + n + 1});
        }
    s.faces_in_file = s.triangles.size();
    s.source_face.resize(s.triangles.size());
    return build_mesh(s).tri;
}

}  // namespace

TEST(Metrics, IdenticalSegmentationsScoreZero) {
    const TriMesh m = grid(6);
    Labels a(m.n_faces());
    for (std::size_t f = 0; f < a.size(); ++f) a[f] = static_cast<int>(f % 3);
    Labels relabelled = a;
    for (int& l : relabelled) l = 10 - l;  // labels are arbitrary
    const SegmentationScores s = score_segmentation(m, a, relabelled);
    for (double x :
         {s.cut_discrepancy, s.hamming, s.hamming_rm, s.hamming_rf, s.rand_index, s.gce, s.lce, s.gce_area, s.lce_area})
        EXPECT_NEAR(x, 0.0, 1e-15);
}

TEST(Metrics, OneSegmentAgainstEveryFaceItsOwn) {
    const TriMesh m = grid(5);
    const std::size_t n = m.n_faces();
    Labels one(n, 7), every(n);
    for (std::size_t f = 0; f < n; ++f) every[f] = static_cast<int>(f);
    const SegmentationScores s = score_segmentation(m, one, every);
    // Every pair disagrees: the evaluator's 1 − RI is C(n,2) / ((n − 1)²/2) = n/(n − 1).
    EXPECT_NEAR(s.rand_index, static_cast<double>(n) / static_cast<double>(n - 1), 1e-12);
    // One segmentation refines the other: no consistency error either way.
    EXPECT_NEAR(s.gce, 0.0, 1e-15);
    EXPECT_NEAR(s.lce, 0.0, 1e-15);
    // Every reference face is inside the one segment (Rm = 0); the segment misses all but the
    // largest face (Rf = 1 − 1/n on equal areas).
    EXPECT_NEAR(s.hamming_rm, 0.0, 1e-15);
    EXPECT_NEAR(s.hamming_rf, 1.0 - 1.0 / static_cast<double>(n), 1e-12);
    EXPECT_TRUE(std::isnan(s.cut_discrepancy)) << "a one-segment answer has no cut";
}

TEST(Metrics, ScoredAgainstReferencesTheMeanIsOverThem) {
    // Against itself 1 − RI is 0; against every face its own it is n/(n − 1): the mean is half that.
    const TriMesh m = grid(4);
    const std::size_t n = m.n_faces();
    Labels one(n, 0), every(n);
    for (std::size_t f = 0; f < n; ++f) every[f] = static_cast<int>(f);
    const ReferenceScores s = score_against(m, one, {one, every});
    ASSERT_EQ(s.each.size(), 2u);
    EXPECT_NEAR(s.each[0].rand_index, 0.0, 1e-15);
    EXPECT_NEAR(s.each[1].rand_index, static_cast<double>(n) / static_cast<double>(n - 1), 1e-12);
    EXPECT_NEAR(s.mean.rand_index, 0.5 * static_cast<double>(n) / static_cast<double>(n - 1), 1e-12);
    const nlohmann::json j = to_json(s, {"self.seg", "faces.seg"});
    EXPECT_EQ(j["count"], 2);
    ASSERT_EQ(j["references"].size(), 2u);
    EXPECT_EQ(j["references"][1]["reference"], "faces.seg");
    EXPECT_NEAR(j["mean"]["one_minus_rand_index"].get<double>(), s.mean.rand_index, 1e-15);
    EXPECT_FALSE(to_json(s)["references"][0].contains("reference")) << "unnamed references carry no name";
}

TEST(Metrics, GeodesicSearchStoppedAtItsTargetsGivesTheirFullDistances) {
    // A bumpy grid (edge lengths all different); sources and targets scattered, one target a
    // source, one repeated.
    TriMesh m = grid(24);
    for (auto v : m.vertices()) {
        const auto p = m.point(v);
        m.set_point(v, {p[0] + 0.3 * std::sin(3.1 * p[1]), p[1], 0.7 * std::cos(1.3 * p[0] + 0.4 * p[1])});
    }
    const std::vector<int> sources{3, 40, 333}, targets{5, 77, 77, 333, 334, 358, 410};
    const auto full = detail::geodesic_distance(m, sources), early = detail::geodesic_distance(m, sources, targets);
    for (int t : targets) EXPECT_EQ(early[static_cast<std::size_t>(t)], full[static_cast<std::size_t>(t)]) << t;
    EXPECT_EQ(full[333], 0.0);
    EXPECT_GT(full[410], 1.0);
    // It stopped early: the far corner was never reached, and all of the grid is reachable.
    EXPECT_TRUE(std::isinf(early[624]));
    EXPECT_TRUE(std::all_of(full.begin(), full.end(), [](double d) { return std::isfinite(d); }));
}

TEST(Metrics, ReproduceTheBenchmarkEvaluator) {
    SKELSEG_REQUIRE_DATA(data);
    std::ifstream in(data / "psb-dev/REFERENCE_SCORES.tsv");
    std::string line;
    std::getline(in, line);  // header
    std::size_t rows = 0;
    while (std::getline(in, line)) {
        if (line.empty()) continue;
        std::istringstream ss(line);
        std::string model, seg, ref;
        double cd, gce, lce, gce_a, lce_a, hd, rm, rf, ri;
        ss >> model >> seg >> ref >> cd >> gce >> lce >> gce_a >> lce_a >> hd >> rm >> rf >> ri;
        SCOPED_TRACE(model);
        const LoadedMesh m = load_mesh(data / "psb-dev/off" / (model + ".off"));
        const auto n = m.mesh.n_faces();
        const SegmentationScores s = score_segmentation(m.mesh.tri, read_seg(data / "psb-dev/seg" / model / seg, n),
                                                        read_seg(data / "psb-dev/seg" / model / ref, n));
        EXPECT_NEAR(s.gce, gce, 1e-4);
        EXPECT_NEAR(s.lce, lce, 1e-4);
        EXPECT_NEAR(s.gce_area, gce_a, 1e-4);
        EXPECT_NEAR(s.lce_area, lce_a, 1e-4);
        EXPECT_NEAR(s.hamming, hd, 1e-4);
        EXPECT_NEAR(s.hamming_rm, rm, 1e-4);
        EXPECT_NEAR(s.hamming_rf, rf, 1e-4);
        EXPECT_NEAR(s.rand_index, ri, 1e-4);
        // Cut discrepancy pooled over both cuts, as the evaluator does (the mean of the two
        // directional means was off by 2.1e-4 on model 1 and 4.7e-3 on model 283).
        EXPECT_NEAR(s.cut_discrepancy, cd, 1e-5);
        ++rows;
    }
    EXPECT_EQ(rows, 4u);
}
