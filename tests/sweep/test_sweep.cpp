#include "analytic_mask.hpp"
#include "core/errors.hpp"
#include "sweep/sweep.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>

using namespace skelseg;
using skelseg::test::analytic_mask;

TEST(Sweep, SamplesOnASheetAreNotSwept) {
    // A branch of 20 voxels over a plate 60 × 60 × 4 (its sections are strips 60 long: on a
    // sheet), and the same branch along a bar 4 × 4 thick (discs: swept).
    for (const bool plate : {true, false}) {
        SCOPED_TRACE(plate ? "plate" : "bar");
        const auto m = analytic_mask({64, 64, 12}, [&](double x, double y, double z) {
            return x >= 2 && x <= 61 && std::abs(z - 6) <= 2 && (plate ? y >= 2 && y <= 61 : std::abs(y - 32) <= 2);
        });
        const InteriorVolume volume = interior_volume(m);
        SkeletonGraph g;
        for (int i = 0; i <= 20; ++i) {
            g.points.emplace_back(22 + i, 32, 6);
            g.critical_point.push_back(-1);
            if (i) g.edges.emplace_back(i - 1, i);
        }
        const SkeletonAnalysis a = analyze_skeleton(g);
        const BranchProfile prof = sweep_branch(volume, g, a, 0, SweepOptions{});
        std::size_t swept = 0;
        for (auto s : prof.swept) swept += s;
        if (plate) {
            EXPECT_EQ(swept, 0u);
            EXPECT_TRUE(prof.candidates.empty());
        } else {
            EXPECT_GT(swept, prof.swept.size() / 2);
        }
        SweepOptions all;
        all.sheet_aspect = 0;
        std::size_t swept_all = 0;
        for (auto s : sweep_branch(volume, g, a, 0, all).swept) swept_all += s;
        EXPECT_GT(swept_all, prof.swept.size() / 2);
    }
}

// A spacing of 0 resampled a branch forever; options from the library are checked against the
// config's ranges (sweep_branch calls validate).
TEST(SweepOptions, OutOfRangeFieldsAreConfigErrors) {
    EXPECT_NO_THROW(SweepOptions{}.validate());
    EXPECT_THROW(SweepOptions{.spacing = 0}.validate(), skelseg::ConfigError);
    EXPECT_THROW(SweepOptions{.trough = 0.5}.validate(), skelseg::ConfigError);
    EXPECT_THROW(SweepOptions{.tangent_window = 0}.validate(), skelseg::ConfigError);
    EXPECT_THROW(SweepOptions{.cap_scale = INFINITY}.validate(), skelseg::ConfigError);
}

namespace {

// A straight branch along x at (·, c, c) from x0 to x1, both ends terminal.
SkeletonGraph straight_branch(int x0, int x1, double c) {
    SkeletonGraph g;
    for (int x = x0; x <= x1; ++x) {
        g.points.emplace_back(x, c, c);
        g.critical_point.push_back(-1);
        if (x > x0) g.edges.emplace_back(x - x0 - 1, x - x0);
    }
    return g;
}

// Bars along x of radius r(x) about (·, c, c), from x = 2 to 61.
InteriorMask stepped_bar(const std::function<double(double)>& r) {
    const double c = 11.5;
    return analytic_mask({64, 24, 24}, [=](double x, double y, double z) {
        return x >= 2 && x <= 61 && (y - c) * (y - c) + (z - c) * (z - c) <= r(x) * r(x);
    });
}

std::vector<CuttingPoint> kept(const BranchProfile& prof) {
    std::vector<CuttingPoint> out;
    for (const auto& c : prof.candidates)
        if (c.kept) out.push_back(c);
    return out;
}

}  // namespace

// A bar of one thickness: G stays near 0 (sections a stride apart are equal), no cutting point.
TEST(Sweep, ABarOfOneThicknessHasNoCuttingPoint) {
    const InteriorVolume volume = interior_volume(stepped_bar([](double) { return 4.5; }));
    const SkeletonGraph g = straight_branch(6, 57, 11.5);
    const BranchProfile prof = sweep_branch(volume, g, analyze_skeleton(g), 0, SweepOptions{});
    EXPECT_TRUE(prof.candidates.empty());
    for (std::size_t i = 0; i < prof.g.size(); ++i) {
        if (prof.swept[i]) {
            EXPECT_LT(std::abs(prof.g[i]), 0.1) << "sample " << i;
        }
    }
}

// Thin (r 2.5) to thick (r 8) at x = 24, thick to medium (r 3.5) at x = 44. The sweep starts at
// the end with the smaller section (the thin one); entering the thick bar, G rises (a peak at
// the step); leaving it, G falls by 1 − 3.5²/8² (a trough at the second step).
TEST(Sweep, AStepUpIsAPeakAndAStepDownATrough) {
    const InteriorVolume volume = interior_volume(stepped_bar([](double x) {
        return x < 24 ? 2.5 : x < 44 ? 8.0 : 3.5;
    }));
    const SkeletonGraph g = straight_branch(4, 59, 11.5);
    const BranchProfile prof = sweep_branch(volume, g, analyze_skeleton(g), 0, SweepOptions{});
    EXPECT_FALSE(prof.reversed);
    EXPECT_TRUE(prof.start_terminal);
    EXPECT_TRUE(prof.end_terminal);
    const auto cuts = kept(prof);
    ASSERT_EQ(cuts.size(), 2u);
    EXPECT_EQ(cuts[0].kind, CutKind::Peak);
    EXPECT_NEAR(cuts[0].position.x(), 22.0, 4.0);
    EXPECT_GT(cuts[0].strength, 3.0);  // (8² − 2.5²) / 2.5² ≈ 9 at the full step
    EXPECT_EQ(cuts[1].kind, CutKind::Trough);
    EXPECT_NEAR(cuts[1].position.x(), 45.0, 3.0);
    EXPECT_NEAR(cuts[1].strength, 1.0 - 3.5 * 3.5 / 64.0, 0.15);
    EXPECT_GT(cuts[1].normal.x(), 0.9);  // the sweep direction, from the start
}

// Two peaks in the same space (the second a stride after the first) collapse to the larger; with
// sweep.exclusion off both stay.
TEST(Sweep, TheExclusionRuleKeepsTheLargerOfTwoNearPeaks) {
    // r 2.5, then 4 from x = 24, then 8 from x = 27: two growths three voxels apart.
    const InteriorVolume volume = interior_volume(stepped_bar([](double x) {
        return x < 24 ? 2.5 : x < 27 ? 4.0 : 8.0;
    }));
    const SkeletonGraph g = straight_branch(4, 59, 11.5);
    SweepOptions off;
    off.exclusion = false;
    const BranchProfile all = sweep_branch(volume, g, analyze_skeleton(g), 0, off);
    const BranchProfile prof = sweep_branch(volume, g, analyze_skeleton(g), 0, SweepOptions{});
    ASSERT_EQ(all.candidates.size(), 2u);
    EXPECT_EQ(kept(all).size(), 2u);
    ASSERT_EQ(prof.candidates.size(), 2u);
    ASSERT_EQ(kept(prof).size(), 1u);
    EXPECT_EQ(kept(prof)[0].strength, std::max(all.candidates[0].strength, all.candidates[1].strength));
}

namespace {

// A profile of n samples with unit area and the given smaller sections; every sample swept.
BranchProfile flat_profile(std::size_t n, const std::map<std::size_t, double>& smaller) {
    BranchProfile prof;
    for (std::size_t s = 0; s < n; ++s) {
        prof.samples.emplace_back(static_cast<double>(s), 0, 0);
        prof.tangents.emplace_back(1, 0, 0);
        prof.area.push_back(smaller.count(s) ? smaller.at(s) : 10.0);
        prof.swept.push_back(1);
    }
    return prof;
}

std::vector<std::size_t> ring_samples(const BranchProfile& prof) {
    std::vector<std::size_t> out;
    for (const auto& c : prof.candidates)
        if (c.kind == CutKind::Ring && c.kept) out.push_back(c.sample);
    return out;
}

}  // namespace

// A closed ring without cutting points: cuts at its smallest section and at the smallest of the
// opposite half (a quarter of the ring away either side); with one cutting point, only the
// opposite one is added; with two, nothing.
TEST(RingConstraint, AClosedRingGetsTwoOppositeCuts) {
    // 41 samples, the last repeating the first: 40 around the ring.
    BranchProfile none = flat_profile(41, {{7, 3.0}, {29, 5.0}, {20, 6.0}, {12, 4.0}});
    ring_constraint(none, true);
    EXPECT_EQ(ring_samples(none), (std::vector<std::size_t>{7, 29}));

    BranchProfile one = flat_profile(41, {{7, 3.0}, {30, 5.0}});
    one.candidates.push_back({12, one.samples[12], one.tangents[12], CutKind::Trough, 0.5, true});
    ring_constraint(one, true);
    EXPECT_EQ(ring_samples(one), (std::vector<std::size_t>{30}));  // in 22..42 mod 40, not 7

    BranchProfile two = flat_profile(41, {{7, 3.0}});
    for (std::size_t s : {5u, 25u})
        two.candidates.push_back({s, two.samples[s], two.tangents[s], CutKind::Peak, 0.5, true});
    ring_constraint(two, true);
    EXPECT_TRUE(ring_samples(two).empty());
}

// A branch between two branch nodes on a cycle: the smallest swept section of each half.
TEST(RingConstraint, ABranchOnACycleIsCutInBothHalves) {
    BranchProfile prof = flat_profile(40, {{3, 2.0}, {8, 4.0}, {27, 3.0}, {33, 5.0}});
    prof.swept[3] = 0;  // inside an exclusion sphere: not a place for a cut
    ring_constraint(prof, false);
    EXPECT_EQ(ring_samples(prof), (std::vector<std::size_t>{8, 27}));
}
