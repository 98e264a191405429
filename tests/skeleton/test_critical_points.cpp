#include "analytic_mask.hpp"
#include "skeleton/critical_points.hpp"
#include "voxel/field.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace skelseg;

namespace {

using skelseg::test::analytic_mask;

ForceField field_by(const InteriorMask& mask, FieldMethod method) {
    FieldOptions o;
    o.method = method;
    return compute_field(mask, o);
}

// A fin 3 voxels thick (y = 9, 10, 11): a trapezoid in x and z, 13 wide at its top (z = 24) and
// 31 at its foot (z = 6), mirror-symmetric about x = 20 and y = 10.
InteriorMask fin() {
    return analytic_mask({41, 21, 31}, [](double x, double y, double z) {
        return std::abs(y - 10) <= 1 && z >= 6 && z <= 24 && std::abs(x - 20) <= 6 + 0.5 * (24 - z);
    });
}

}  // namespace

// Across a sheet this thin the force has no normal component: on the mid-plane it is zero by
// symmetry, and the voxels beside it are boundary-layer voxels, which take their mid-plane
// neighbours' mean. So the Jacobian is singular (nothing changes across the sheet), and the
// points on the fin's mirror line where the in-plane force vanishes are critical points neutral
// across the sheet: saddles, each with its outflow directions within the sheet (where its
// traces are to run) and none across it.
TEST(CriticalPoints, AThinFinsMirrorLineHoldsSaddlesNeutralAcrossIt) {
    const InteriorMask mask = fin();
    for (const FieldMethod method : {FieldMethod::Direct, FieldMethod::Fft}) {
        SCOPED_TRACE(to_string(method));
        int on_mirror = 0;
        for (const auto& cp : find_critical_points(field_by(mask, method))) {
            if (std::abs(cp.position.x() - 20.0) > 1e-6) continue;
            ++on_mirror;
            EXPECT_EQ(cp.type, CriticalType::Saddle);
            int neutral = 0, outflow = 0;
            for (int q = 0; q < 3; ++q) {
                const Eigen::Vector3d v = cp.eigenvectors.col(q);
                if (std::abs(cp.eigenvalues[q]) < 1e-6) {
                    ++neutral;
                    EXPECT_NEAR(std::abs(v.y()), 1.0, 1e-6);
                } else if (cp.eigenvalues[q] > 0) {
                    ++outflow;
                    EXPECT_NEAR(v.y(), 0.0, 1e-6);
                }
            }
            EXPECT_EQ(neutral, 1);
            EXPECT_GE(outflow, 1);
        }
        EXPECT_GE(on_mirror, 2);  // the fin's centre and the points its mirror line narrows to
    }
}

// The two sums differ in their round-off, which on the symmetry planes of a symmetric shape is
// all there is; below the field's zero floor it is stored as zero, so both give the same points.
TEST(CriticalPoints, DirectAndFftFindTheSamePointsOnASymmetricFin) {
    const InteriorMask mask = fin();
    const auto direct = find_critical_points(field_by(mask, FieldMethod::Direct));
    const auto fft = find_critical_points(field_by(mask, FieldMethod::Fft));
    ASSERT_EQ(direct.size(), fft.size());
    for (std::size_t i = 0; i < direct.size(); ++i) {
        EXPECT_EQ(direct[i].type, fft[i].type) << i;
        EXPECT_LT((direct[i].position - fft[i].position).norm(), 1e-6) << i;
    }
}
