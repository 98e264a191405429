#include "voxel/shapes.hpp"

#include "core/errors.hpp"
#include "core/options.hpp"
#include "core/progress.hpp"
#include "voxel/vdb_common.hpp"

#include <fmt/format.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Composite.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <openvdb/tools/VolumeToMesh.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <mutex>
#include <numbers>
#include <numeric>
#include <random>
#include <utility>
#include <variant>

namespace skelseg {
namespace {

using Vec = Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;

// ------------------------------------------------------------------------------ primitives
struct Primitive {
    // Cup: an open-topped cylinder of outer radius big_r and height b.z() with a bottom, walls r
    // thick, standing on a. Bowl: the lower half of a spherical shell of outer radius big_r, r
    // thick, centred at a. Handle: the arc of a torus (ring big_r, tube r, centre a, ring in the
    // xz-plane) outside the cylinder of radius b.x() about the vertical axis through (b.y(), b.z()).
    enum class Kind { Sphere, Capsule, Box, Torus, Cup, Bowl, Handle } kind;
    Vec a = Vec::Zero();  // centre (sphere, box, torus) or first end (capsule)
    Vec b = Vec::Zero();  // second end (capsule) or half extents (box)
    double r = 0.0;       // radius (sphere, capsule), rounding (box), tube radius (torus)
    double big_r = 0.0;   // torus ring radius (ring in the xy-plane)
    int part = 0;

    double sdf(const Vec& p) const {
        switch (kind) {
            case Kind::Sphere:
                return (p - a).norm() - r;
            case Kind::Capsule: {
                const Vec ab = b - a;
                const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
                return (p - (a + t * ab)).norm() - r;
            }
            case Kind::Box: {
                const Vec q = (p - a).cwiseAbs() - (b - Vec::Constant(r));
                return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0) - r;
            }
            case Kind::Torus: {
                const Vec d = p - a;
                const double ring = std::hypot(d.x(), d.y()) - big_r;
                return std::hypot(ring, d.z()) - r;
            }
            case Kind::Cup: {
                const Vec d = p - a;
                const double h = b.z();
                const double outer = cylinder(std::hypot(d.x(), d.y()) - big_r, std::fabs(d.z() - h / 2) - h / 2);
                // The cavity reaches past the rim, so the top is open.
                const double inner =
                    cylinder(std::hypot(d.x(), d.y()) - (big_r - r), std::fabs(d.z() - (h + 2 * r) / 2) - h / 2);
                return std::max(outer, -inner);
            }
            case Kind::Bowl: {
                const Vec d = p - a;
                const double shell = std::fabs(d.norm() - (big_r - r / 2)) - r / 2;
                return std::max(shell, d.z());
            }
            case Kind::Handle: {
                const Vec d = p - a;
                const double ring = std::hypot(d.x(), d.z()) - big_r;
                const double tube = std::hypot(ring, d.y()) - r;
                return std::max(tube, b.x() - std::hypot(p.x() - b.y(), p.y() - b.z()));
            }
        }
        return 0.0;
    }

    // Signed distance of a capped cylinder from its radial and axial excesses.
    static double cylinder(double radial, double axial) {
        return std::hypot(std::max(radial, 0.0), std::max(axial, 0.0)) + std::min(std::max(radial, axial), 0.0);
    }

    void bounds(Vec& lo, Vec& hi) const {
        switch (kind) {
            case Kind::Sphere:
                lo = a.array() - r;
                hi = a.array() + r;
                return;
            case Kind::Capsule:
                lo = a.cwiseMin(b).array() - r;
                hi = a.cwiseMax(b).array() + r;
                return;
            case Kind::Box:
                lo = a - b;
                hi = a + b;
                return;
            case Kind::Torus: {
                const Vec e(big_r + r, big_r + r, r);
                lo = a - e;
                hi = a + e;
                return;
            }
            case Kind::Cup:
                lo = a - Vec(big_r, big_r, 0);
                hi = a + Vec(big_r, big_r, b.z());
                return;
            case Kind::Bowl:
                lo = a - Vec::Constant(big_r);
                hi = a + Vec(big_r, big_r, 0);
                return;
            case Kind::Handle: {
                const Vec e(big_r + r, r, big_r + r);
                lo = a - e;
                hi = a + e;
                return;
            }
        }
    }
    //! Whether the primitive's pieces must keep their places (a perturbation of its own would
    //! detach a cup's handle): such primitives are perturbed together, by one scale.
    bool rigid() const { return kind == Kind::Cup || kind == Kind::Bowl || kind == Kind::Handle; }
};

Primitive sphere(const Vec& c, double r, int part) {
    return {Primitive::Kind::Sphere, c, Vec::Zero(), r, 0.0, part};
}
Primitive capsule(const Vec& a, const Vec& b, double r, int part) {
    return {Primitive::Kind::Capsule, a, b, r, 0.0, part};
}
Primitive box(const Vec& lo, const Vec& hi, double rounding, int part) {
    return {Primitive::Kind::Box, (lo + hi) / 2, (hi - lo) / 2, rounding, 0.0, part};
}
Primitive torus(const Vec& c, double ring, double tube, int part) {
    return {Primitive::Kind::Torus, c, Vec::Zero(), tube, ring, part};
}
Primitive cup(const Vec& base, double radius, double height, double wall, int part) {
    return {Primitive::Kind::Cup, base, Vec(0, 0, height), wall, radius, part};
}
Primitive bowl(const Vec& centre, double radius, double wall, int part) {
    return {Primitive::Kind::Bowl, centre, Vec::Zero(), wall, radius, part};
}
Primitive handle(const Vec& centre, double ring, double tube, double clip_radius, double axis_x, double axis_y,
                 int part) {
    return {Primitive::Kind::Handle, centre, Vec(clip_radius, axis_x, axis_y), tube, ring, part};
}

struct ShapeSpec {
    std::vector<Primitive> primitives;
    std::vector<std::string> parts;
    int genus = 0;
    double blend = 0.0;  // > 0: smooth union with this blend radius instead of OpenVDB's sharp CSG
};

// Polynomial smooth minimum (blend radius k): min(a, b) rounded over |a − b| < k.
double smooth_min(double a, double b, double k) {
    const double h = std::max(k - std::fabs(a - b), 0.0) / k;
    return std::min(a, b) - h * h * k / 4.0;
}

// ------------------------------------------------------------------------------ registry
[[noreturn]] void invalid(const std::string& shape, const std::string& why) {
    throw InputError(fmt::format("shape '{}': {}", shape, why));
}

// What the registry knows of a shape's struct S: its name, what it is, its config keys and
// its primitives. Each key's default is S's own.
template <class S>
struct Def;

// The keys every shape has, first.
template <class S>
OptionKeys<S> common_keys() {
    OptionKeys<S> keys;
    keys.number("resolution", &S::resolution, 16, 512, "voxels along the longest side of the grid it is meshed at")
        .number("seed", &S::seed, 0, std::numeric_limits<std::int32_t>::max(), "seed of the random perturbation")
        .number("perturb", &S::perturb, 0.0, 0.2,
                "random relative change of every primitive's sizes and position (0: none)");
    return keys;
}

template <>
struct Def<DuoSpheresShape> {
    using S = DuoSpheresShape;
    static constexpr const char* kName = "duo-spheres";
    static constexpr const char* kDescription = "two overlapping spheres (the duo-spheres paper's test object)";
    static const OptionKeys<S>& keys() {
        static const auto k =
            common_keys<S>()
                .number("radius", &S::radius, 0.05, 100.0, "radius of the first sphere")
                .number("radius2", &S::radius2, 0.05, 100.0, "radius of the second sphere")
                .number("overlap", &S::overlap, 0.02, 0.9, "depth of the overlap as a fraction of the smaller diameter")
                .number("blend", &S::blend, 0.0, 100.0, "radius of a smooth fillet at the join (0: the sharp crease)");
        return k;
    }
    static ShapeSpec build(const S& s) {
        const double dist = duo_spheres_distance(s.radius, s.radius2, s.overlap);
        ShapeSpec spec{
            {sphere({0, 0, 0}, s.radius, 0), sphere({dist, 0, 0}, s.radius2, 1)}, {"sphere-1", "sphere-2"}, 0};
        spec.blend = s.blend;
        return spec;
    }
};

template <>
struct Def<DumbbellShape> {
    using S = DumbbellShape;
    static constexpr const char* kName = "dumbbell";
    static constexpr const char* kDescription = "two spheres joined by a bar";
    static const OptionKeys<S>& keys() {
        static const auto k = common_keys<S>()
                                  .number("radius", &S::radius, 0.05, 100.0, "radius of the end spheres")
                                  .number("bar_radius", &S::bar_radius, 0.01, 100.0, "radius of the bar")
                                  .number("length", &S::length, 0.1, 1000.0, "distance between the sphere centres");
        return k;
    }
    static ShapeSpec build(const S& s) {
        if (s.bar_radius >= s.radius) invalid(kName, "bar_radius must be smaller than radius");
        if (s.length <= 2 * s.radius) invalid(kName, "length must exceed twice the radius so the bar shows");
        return ShapeSpec{{sphere({0, 0, 0}, s.radius, 0), capsule({0, 0, 0}, {s.length, 0, 0}, s.bar_radius, 1),
                          sphere({s.length, 0, 0}, s.radius, 2)},
                         {"end-1", "bar", "end-2"},
                         0};
    }
};

template <>
struct Def<LShape> {
    using S = LShape;
    static constexpr const char* kName = "L";
    static constexpr const char* kDescription =
        "the L-shaped object of the short-cut-rule paper: an upright bar on a foot";
    static const OptionKeys<S>& keys() {
        static const auto k = common_keys<S>()
                                  .number("height", &S::height, 0.1, 1000.0, "height of the upright bar")
                                  .number("length", &S::length, 0.1, 1000.0, "length of the foot")
                                  .number("thickness", &S::thickness, 0.05, 1000.0, "thickness of both bars")
                                  .number("rounding", &S::rounding, 0.0, 100.0, "radius of the rounded box edges");
        return k;
    }
    static ShapeSpec build(const S& s) {
        const double t = s.thickness;
        if (s.height <= t || s.length <= t) invalid(kName, "height and length must exceed the thickness");
        if (2 * s.rounding >= t) invalid(kName, "rounding must be less than half the thickness");
        return ShapeSpec{
            {box({0, 0, 0}, {t, s.height, t}, s.rounding, 0), box({0, 0, 0}, {s.length, t, t}, s.rounding, 1)},
            {"upright", "foot"},
            0};
    }
};

template <>
struct Def<TShape> {
    using S = TShape;
    static constexpr const char* kName = "T";
    static constexpr const char* kDescription = "a crossbar on an upright stem";
    static const OptionKeys<S>& keys() {
        static const auto k = common_keys<S>()
                                  .number("width", &S::width, 0.1, 1000.0, "length of the crossbar")
                                  .number("height", &S::height, 0.1, 1000.0, "total height")
                                  .number("thickness", &S::thickness, 0.05, 1000.0, "thickness of crossbar and stem")
                                  .number("rounding", &S::rounding, 0.0, 100.0, "radius of the rounded box edges");
        return k;
    }
    static ShapeSpec build(const S& s) {
        const double w = s.width, h = s.height, t = s.thickness;
        if (w <= t || h <= t) invalid(kName, "width and height must exceed the thickness");
        if (2 * s.rounding >= t) invalid(kName, "rounding must be less than half the thickness");
        return ShapeSpec{
            {box({-w / 2, h - t, 0}, {w / 2, h, t}, s.rounding, 0), box({-t / 2, 0, 0}, {t / 2, h, t}, s.rounding, 1)},
            {"crossbar", "stem"},
            0};
    }
};

template <>
struct Def<TorusShape> {
    using S = TorusShape;
    static constexpr const char* kName = "torus";
    static constexpr const char* kDescription = "a ring torus (genus 1)";
    static const OptionKeys<S>& keys() {
        static const auto k = common_keys<S>()
                                  .number("major", &S::major, 0.05, 1000.0, "radius of the ring")
                                  .number("minor", &S::minor, 0.01, 1000.0, "radius of the tube");
        return k;
    }
    static ShapeSpec build(const S& s) {
        if (s.minor >= s.major) invalid(kName, "minor must be smaller than major");
        return ShapeSpec{{torus({0, 0, 0}, s.major, s.minor, 0)}, {"torus"}, 1};
    }
};

template <>
struct Def<DoubleTorusShape> {
    using S = DoubleTorusShape;
    static constexpr const char* kName = "double-torus";
    static constexpr const char* kDescription = "two ring tori fused side by side (genus 2)";
    static const OptionKeys<S>& keys() {
        static const auto k =
            common_keys<S>()
                .number("major", &S::major, 0.05, 1000.0, "radius of each ring")
                .number("minor", &S::minor, 0.01, 1000.0, "radius of each tube")
                .number("separation", &S::separation, 0.01, 1000.0, "distance between the ring centres");
        return k;
    }
    static ShapeSpec build(const S& s) {
        const double big = s.major, r = s.minor, d = s.separation;
        if (r >= big) invalid(kName, "minor must be smaller than major");
        if (d >= 2 * (big + r) || d - big <= r)
            invalid(kName, fmt::format("separation must lie in ({}, {}) = (major + minor, 2 (major + minor)) "
                                       "so the tori fuse and both holes stay open",
                                       big + r, 2 * (big + r)));
        return ShapeSpec{
            {torus({-d / 2, 0, 0}, big, r, 0), torus({d / 2, 0, 0}, big, r, 1)}, {"torus-1", "torus-2"}, 2};
    }
};

template <>
struct Def<CupShape> {
    using S = CupShape;
    static constexpr const char* kName = "cup";
    static constexpr const char* kDescription =
        "a thin-walled open cylinder with a bottom and a handle (genus 1; perturb scales it as a whole)";
    static const OptionKeys<S>& keys() {
        static const auto k =
            common_keys<S>()
                .number("radius", &S::radius, 0.05, 1000.0, "outer radius of the body")
                .number("height", &S::height, 0.05, 1000.0, "height of the body")
                .number("wall", &S::wall, 0.005, 100.0, "thickness of the wall and the bottom")
                .number("handle_radius", &S::handle_radius, 0.01, 1000.0,
                        "radius of the handle's arc (its centre line)")
                .number("handle_thickness", &S::handle_thickness, 0.005, 100.0, "radius of the handle's tube")
                .number("handle_offset", &S::handle_offset, 0.0, 1000.0,
                        "how far outside the wall the arc's centre lies");
        return k;
    }
    static ShapeSpec build(const S& s) {
        const double r = s.radius, h = s.height, w = s.wall;
        const double hr = s.handle_radius, ht = s.handle_thickness, off = s.handle_offset;
        if (w >= r / 2 || 2 * w >= h) invalid(kName, "wall must be thinner than half the radius and half the height");
        if (off + ht >= hr)
            invalid(kName, "handle_offset + handle_thickness must be below handle_radius so the handle meets the wall");
        if (hr + ht >= h / 2)
            invalid(kName, "the handle (handle_radius + handle_thickness) must fit in half the height");
        // The handle's arc dips into the wall and stops at its middle, so it joins the wall
        // without entering the cup.
        return ShapeSpec{{cup({0, 0, 0}, r, h, w, 0), handle({r + off, 0, h / 2}, hr, ht, r - w / 2, 0.0, 0.0, 1)},
                         {"body", "handle"},
                         1};
    }
};

template <>
struct Def<BowlShape> {
    using S = BowlShape;
    static constexpr const char* kName = "bowl";
    static constexpr const char* kDescription =
        "the lower half of a thin spherical shell (genus 0, one part; perturb scales it as a whole)";
    static const OptionKeys<S>& keys() {
        static const auto k = common_keys<S>()
                                  .number("radius", &S::radius, 0.05, 1000.0, "outer radius")
                                  .number("wall", &S::wall, 0.005, 100.0, "thickness of the shell");
        return k;
    }
    static ShapeSpec build(const S& s) {
        if (s.wall >= s.radius / 2) invalid(kName, "wall must be thinner than half the radius");
        return ShapeSpec{{bowl({0, 0, 0}, s.radius, s.wall, 0)}, {"bowl"}, 0};
    }
};

template <>
struct Def<StarShape> {
    using S = StarShape;
    static constexpr const char* kName = "star";
    static constexpr const char* kDescription = "a spherical body with k arms in a plane";
    static const OptionKeys<S>& keys() {
        static const auto k =
            common_keys<S>()
                .number("arms", &S::arms, 1, 16, "number of arms")
                .number("body_radius", &S::body_radius, 0.05, 1000.0, "radius of the body")
                .number("arm_length", &S::arm_length, 0.05, 1000.0, "how far each arm reaches beyond the body")
                .number("arm_radius", &S::arm_radius, 0.01, 1000.0, "radius of each arm");
        return k;
    }
    static ShapeSpec build(const S& s) {
        const double rb = s.body_radius, la = s.arm_length, ra = s.arm_radius;
        if (ra >= rb) invalid(kName, "arm_radius must be smaller than body_radius");
        if (s.arms > 1 && ra >= rb * std::sin(kPi / static_cast<double>(s.arms)))
            invalid(kName, "arms are too thick for their number: they would fuse at the body");
        ShapeSpec spec;
        spec.primitives.push_back(sphere({0, 0, 0}, rb, 0));
        spec.parts.push_back("body");
        for (int i = 0; i < s.arms; ++i) {
            const double angle = 2 * kPi * static_cast<double>(i) / static_cast<double>(s.arms);
            const Vec dir(std::cos(angle), std::sin(angle), 0);
            spec.primitives.push_back(capsule({0, 0, 0}, dir * (rb + la - ra), ra, i + 1));
            spec.parts.push_back(fmt::format("arm-{}", i + 1));
        }
        return spec;
    }
};

template <>
struct Def<QuadrupedShape> {
    using S = QuadrupedShape;
    static constexpr const char* kName = "quadruped";
    static constexpr const char* kDescription = "a four-legged animal: body, four legs, neck with head, tail";
    static const OptionKeys<S>& keys() {
        static const auto k =
            common_keys<S>()
                .number("body_length", &S::body_length, 0.1, 1000.0, "length of the body axis")
                .number("body_radius", &S::body_radius, 0.05, 1000.0, "radius of the body")
                .number("leg_length", &S::leg_length, 0.05, 1000.0, "how far the legs reach below the body")
                .number("leg_radius", &S::leg_radius, 0.01, 1000.0, "radius of the legs")
                .number("neck_length", &S::neck_length, 0.05, 1000.0, "length of the neck")
                .number("head_radius", &S::head_radius, 0.01, 1000.0, "radius of the head")
                .number("tail_length", &S::tail_length, 0.05, 1000.0, "length of the tail")
                .number("tail_radius", &S::tail_radius, 0.01, 1000.0, "radius of the tail");
        return k;
    }
    static ShapeSpec build(const S& s) {
        const double L = s.body_length, rb = s.body_radius, ll = s.leg_length, rl = s.leg_radius;
        const double ln = s.neck_length, rh = s.head_radius, lt = s.tail_length, rt = s.tail_radius;
        if (rl >= 0.6 * rb) invalid(kName, "leg_radius must be below 0.6 body_radius so the legs stay apart");
        if (rt >= rb || rh >= 2 * rb) invalid(kName, "tail or head too thick for the body");
        ShapeSpec spec;
        spec.parts = {"body", "leg-front-left", "leg-front-right", "leg-back-left", "leg-back-right", "head", "tail"};
        spec.primitives.push_back(capsule({-L / 2, 0, 0}, {L / 2, 0, 0}, rb, 0));
        const double lx = 0.8 * L / 2, ly = 0.6 * rb;
        const double top = -0.3 * rb, bottom = -rb - ll + rl;
        int part = 1;
        for (double x : {lx, -lx})
            for (double y : {ly, -ly}) spec.primitives.push_back(capsule({x, y, top}, {x, y, bottom}, rl, part++));
        const Vec neck0(L / 2, 0, 0.3 * rb);
        const Vec neck1 = neck0 + ln * Vec(std::cos(50 * kPi / 180), 0, std::sin(50 * kPi / 180));
        spec.primitives.push_back(capsule(neck0, neck1, std::min(0.5 * rh, 0.6 * rb), 5));
        spec.primitives.push_back(sphere(neck1, rh, 5));
        const Vec tail0(-L / 2, 0, 0.2 * rb);
        const Vec tail1 = tail0 + lt * Vec(-std::cos(35 * kPi / 180), 0, std::sin(35 * kPi / 180));
        spec.primitives.push_back(capsule(tail0, tail1, rt, 6));
        return spec;
    }
};

template <>
struct Def<BentLimbShape> {
    using S = BentLimbShape;
    static constexpr const char* kName = "bent-limb";
    static constexpr const char* kDescription =
        "a body with one limb of constant radius bent at a right angle: body, upper and lower limb (the bend does "
        "not narrow)";
    static const OptionKeys<S>& keys() {
        static const auto k =
            common_keys<S>()
                .number("body_radius", &S::body_radius, 0.05, 1000.0, "radius of the body")
                .number("limb_radius", &S::limb_radius, 0.01, 1000.0, "radius of the limb, the same along its length")
                .number("upper_length", &S::upper_length, 0.05, 1000.0,
                        "length of the upper limb outside the body, to the bend")
                .number("lower_length", &S::lower_length, 0.05, 1000.0, "length of the lower limb beyond the bend")
                .number("turn", &S::turn, 0.0, 150.0, "how far the limb turns at the bend, degrees (90: a right angle)")
                .number("blend", &S::blend, 0.0, 100.0, "radius of a smooth fillet at every join (0: sharp creases)");
        return k;
    }
    static ShapeSpec build(const S& s) {
        const double rb = s.body_radius, rl = s.limb_radius, lu = s.upper_length, ll = s.lower_length;
        const double turn = s.turn * kPi / 180;
        if (rl >= 0.7 * rb) invalid(kName, "limb_radius must be below 0.7 body_radius so the limb protrudes");
        if (lu <= 2 * rl || ll <= 2 * rl) invalid(kName, "each limb must be longer than its diameter");
        const Vec elbow(rb + lu, 0, 0);
        const Vec hand = elbow + ll * Vec(std::cos(turn), 0, -std::sin(turn));
        ShapeSpec spec{{sphere({0, 0, 0}, rb, 0), capsule({0.5 * rb, 0, 0}, elbow, rl, 1), capsule(elbow, hand, rl, 2)},
                       {"body", "upper", "lower"},
                       0};
        spec.blend = s.blend;
        return spec;
    }
};

template <>
struct Def<FinShape> {
    using S = FinShape;
    static constexpr const char* kName = "fin";
    static constexpr const char* kDescription =
        "a thin flat fin standing on an elongated body (a dorsal fin): body "
        "and fin";
    static const OptionKeys<S>& keys() {
        static const auto k =
            common_keys<S>()
                .number("body_length", &S::body_length, 0.1, 1000.0, "length of the body axis")
                .number("body_radius", &S::body_radius, 0.05, 1000.0, "radius of the body")
                .number("fin_height", &S::fin_height, 0.05, 1000.0, "how far the fin stands above the body")
                .number("fin_length", &S::fin_length, 0.05, 1000.0, "length of the fin along the body")
                .number("fin_thickness", &S::fin_thickness, 0.005, 100.0, "thickness of the fin");
        return k;
    }
    static ShapeSpec build(const S& s) {
        const double L = s.body_length, rb = s.body_radius, h = s.fin_height, l = s.fin_length, t = s.fin_thickness;
        if (t >= rb) invalid(kName, "fin_thickness must be below body_radius");
        if (l >= L) invalid(kName, "fin_length must be below body_length");
        const double base = 0.5 * rb;  // the fin starts inside the body so the join is closed
        return ShapeSpec{{capsule({-L / 2, 0, 0}, {L / 2, 0, 0}, rb, 0),
                          box({-l / 2, -t / 2, base}, {l / 2, t / 2, rb + h}, 0.45 * t, 1)},
                         {"body", "fin"},
                         0};
    }
};

template <>
struct Def<GlassesShape> {
    using S = GlassesShape;
    static constexpr const char* kName = "glasses";
    static constexpr const char* kDescription =
        "a thin frame: two rings joined by a bridge (glasses without temples): rings and bridge";
    static const OptionKeys<S>& keys() {
        static const auto k =
            common_keys<S>()
                .number("ring", &S::ring, 0.05, 1000.0, "radius of each ring (its centre line)")
                .number("frame", &S::frame, 0.005, 100.0, "radius of the rings' tube")
                .number("gap", &S::gap, 0.01, 1000.0, "distance between the two rings' tubes (the bridge's span)")
                .number("bridge", &S::bridge, 0.005, 100.0, "radius of the bridge");
        return k;
    }
    static ShapeSpec build(const S& s) {
        if (s.frame >= s.ring) invalid(kName, "frame must be below ring");
        if (s.bridge > s.frame) invalid(kName, "bridge must be at most frame (it joins the two tubes)");
        const double centre = s.ring + s.frame + s.gap / 2;  // each ring's centre, on the x axis
        return ShapeSpec{{torus({-centre, 0, 0}, s.ring, s.frame, 0), torus({centre, 0, 0}, s.ring, s.frame, 1),
                          capsule({-centre + s.ring, 0, 0}, {centre - s.ring, 0, 0}, s.bridge, 2)},
                         {"left ring", "right ring", "bridge"},
                         2};
    }
};

template <>
struct Def<PlaneShape> {
    using S = PlaneShape;
    static constexpr const char* kName = "plane";
    static constexpr const char* kDescription =
        "an elongated body with two thin wings across its middle (an aeroplane without a tail): body, left and right "
        "wing (the body does not narrow where the wings join)";
    static const OptionKeys<S>& keys() {
        static const auto k =
            common_keys<S>()
                .number("body_length", &S::body_length, 0.1, 1000.0, "length of the body axis")
                .number("body_radius", &S::body_radius, 0.05, 1000.0, "radius of the body")
                .number("span", &S::span, 0.05, 1000.0, "how far each wing reaches beyond the body")
                .number("chord", &S::chord, 0.05, 1000.0, "width of the wings along the body")
                .number("wing_thickness", &S::wing_thickness, 0.005, 100.0,
                        "thickness of the wings (at 0.24 on a body of radius 0.35 the skeleton has a branch in each "
                        "wing at 96 voxels)");
        return k;
    }
    static ShapeSpec build(const S& s) {
        const double L = s.body_length, rb = s.body_radius, t = s.wing_thickness;
        if (t >= rb) invalid(kName, "wing_thickness must be below body_radius");
        if (s.chord >= 0.5 * L) invalid(kName, "chord must be below half the body_length");
        const double root = 0.5 * rb;  // the wings start inside the body so the joins are closed
        const double c = s.chord / 2, tip = rb + s.span;
        return ShapeSpec{
            {capsule({-L / 2, 0, 0}, {L / 2, 0, 0}, rb, 0), box({-c, root, -t / 2}, {c, tip, t / 2}, 0.45 * t, 1),
             box({-c, -tip, -t / 2}, {c, -root, t / 2}, 0.45 * t, 2)},
            {"body", "left wing", "right wing"},
            0};
    }
};

// One entry per alternative of ShapeParams, in its order: the name, what it is, its schema
// and the conversions between a config and the typed parameters.
struct ShapeEntry {
    std::string name;
    std::string description;
    ConfigSchema schema;
    std::function<ShapeParams(const Config&)> read;
};

template <std::size_t... I>
std::vector<ShapeEntry> make_registry(std::index_sequence<I...> /*alternatives*/) {
    std::vector<ShapeEntry> entries;
    (
        [&] {
            using S = std::variant_alternative_t<I, ShapeParams>;
            entries.push_back({Def<S>::kName, Def<S>::kDescription, Def<S>::keys().schema(),
                               [](const Config& c) { return ShapeParams(Def<S>::keys().read(c)); }});
        }(),
        ...);
    return entries;
}

const std::vector<ShapeEntry>& registry() {
    static const std::vector<ShapeEntry> entries =
        make_registry(std::make_index_sequence<std::variant_size_v<ShapeParams>>());
    return entries;
}

const ShapeEntry& entry_of(const std::string& name) {
    for (const auto& e : registry())
        if (e.name == name) return e;
    std::string known;
    for (const auto& e : registry()) known += (known.empty() ? "" : ", ") + e.name;
    throw InputError(fmt::format("unknown shape '{}' (known shapes: {})", name, known));
}

void perturb(ShapeSpec& spec, double amount, std::uint64_t seed) {
    if (amount <= 0) return;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-amount, amount);
    // Rigid primitives (a cup and its handle) change together: one scale about the origin.
    const double whole = 1.0 + u(rng);
    for (auto& p : spec.primitives) {
        if (p.rigid()) {
            p.a *= whole;
            p.b *= whole;
            p.r *= whole;
            p.big_r *= whole;
            continue;
        }
        Vec lo, hi;
        p.bounds(lo, hi);
        const double size = (hi - lo).maxCoeff();
        const Vec shift = Vec(u(rng), u(rng), u(rng)) * size * 0.25;
        const double scale = 1.0 + u(rng);
        p.a += shift;
        if (p.kind == Primitive::Kind::Capsule) p.b += shift;
        if (p.kind == Primitive::Kind::Box) p.b *= scale;
        p.r *= scale;
        p.big_r *= scale;
    }
}

// ------------------------------------------------------------------------------ level sets
constexpr double kHalfBand = 3.0;  // narrow-band half width in voxels

openvdb::FloatGrid::Ptr sample(const std::function<double(const Vec&)>& sdf, Vec lo, Vec hi, double dx) {
    const float background = static_cast<float>(kHalfBand * dx);
    auto grid = openvdb::FloatGrid::create(background);
    grid->setTransform(openvdb::math::Transform::createLinearTransform(dx));
    grid->setGridClass(openvdb::GRID_LEVEL_SET);
    const int pad = static_cast<int>(kHalfBand) + 2;
    const openvdb::Coord c0(static_cast<int>(std::floor(lo.x() / dx)) - pad,
                            static_cast<int>(std::floor(lo.y() / dx)) - pad,
                            static_cast<int>(std::floor(lo.z() / dx)) - pad);
    const openvdb::Coord c1(static_cast<int>(std::ceil(hi.x() / dx)) + pad,
                            static_cast<int>(std::ceil(hi.y() / dx)) + pad,
                            static_cast<int>(std::ceil(hi.z() / dx)) + pad);
    const openvdb::Coord dim = c1 - c0 + openvdb::Coord(1);
    const std::size_t nyz = static_cast<std::size_t>(dim.y()) * static_cast<std::size_t>(dim.z());
    std::vector<float> values(static_cast<std::size_t>(dim.x()) * nyz);
    tbb::parallel_for(0, dim.x(), [&](int i) {
        for (int j = 0; j < dim.y(); ++j)
            for (int k = 0; k < dim.z(); ++k) {
                const Vec p(static_cast<double>(c0.x() + i) * dx, static_cast<double>(c0.y() + j) * dx,
                            static_cast<double>(c0.z() + k) * dx);
                values[static_cast<std::size_t>(i) * nyz +
                       static_cast<std::size_t>(j) * static_cast<std::size_t>(dim.z()) + static_cast<std::size_t>(k)] =
                    static_cast<float>(sdf(p));
            }
    });
    auto acc = grid->getAccessor();
    for (int i = 0; i < dim.x(); ++i)
        for (int j = 0; j < dim.y(); ++j)
            for (int k = 0; k < dim.z(); ++k) {
                const float v = values[static_cast<std::size_t>(i) * nyz +
                                       static_cast<std::size_t>(j) * static_cast<std::size_t>(dim.z()) +
                                       static_cast<std::size_t>(k)];
                if (std::fabs(v) < background) acc.setValue(c0.offsetBy(i, j, k), v);
            }
    openvdb::tools::signedFloodFill(grid->tree());
    return grid;
}

}  // namespace

const std::vector<std::string>& shape_names() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> n;
        for (const auto& d : registry()) n.push_back(d.name);
        return n;
    }();
    return names;
}

const std::string& shape_name(const ShapeParams& shape) {
    return registry()[shape.index()].name;
}

const std::string& shape_description(const std::string& name) {
    return entry_of(name).description;
}

const ConfigSchema& shape_schema(const std::string& name) {
    return entry_of(name).schema;
}

ShapeParams shape_defaults(const std::string& name) {
    return entry_of(name).read(Config(entry_of(name).schema));
}

ShapeParams shape_params(const std::string& name, const Config& params) {
    return entry_of(name).read(params);
}

Config shape_config(const ShapeParams& shape) {
    Config config(registry()[shape.index()].schema);
    std::visit([&](const auto& s) { Def<std::decay_t<decltype(s)>>::keys().write(s, config); }, shape);
    return config;
}

double duo_spheres_distance(double r1, double r2, double overlap) {
    return r1 + r2 - overlap * 2 * std::min(r1, r2);
}

ShapeResult make_shape(const std::string& name) {
    return make_shape(shape_defaults(name));
}

ShapeResult make_shape(const std::string& name, const Config& params) {
    return make_shape(shape_params(name, params));
}

namespace {

// The voxel size: the spec's bounding box over `resolution`; a primitive thinner than 1.5 voxels
// is refused.
double shape_voxel_size(const std::string& name, const ShapeSpec& spec, int resolution, Vec& lo, Vec& hi) {
    lo = Vec::Constant(std::numeric_limits<double>::infinity());
    hi = -lo;
    for (const auto& p : spec.primitives) {
        Vec a, b;
        p.bounds(a, b);
        lo = lo.cwiseMin(a);
        hi = hi.cwiseMax(b);
    }
    const double dx = (hi - lo).maxCoeff() / static_cast<double>(resolution);
    for (const auto& p : spec.primitives)
        if (p.r < 1.5 * dx && p.kind != Primitive::Kind::Box)
            invalid(name,
                    fmt::format("a primitive of radius {:.4g} is thinner than 1.5 voxels ({:.4g}) at resolution {}: "
                                "raise resolution",
                                p.r, 1.5 * dx, resolution));
    return dx;
}

// The union of the primitives as one level set: the smoothly blended union sampled over the whole
// bounding box, or OpenVDB's sharp CSG union of one level set per primitive.
openvdb::FloatGrid::Ptr union_level_set(const ShapeSpec& spec, const Vec& lo, const Vec& hi, double dx,
                                        Progress& progress) {
    if (spec.blend > 0) {
        const double k = spec.blend;
        auto uni = sample(
            [&](const Vec& p) {
                double dist = spec.primitives.front().sdf(p);
                for (std::size_t i = 1; i < spec.primitives.size(); ++i)
                    dist = smooth_min(dist, spec.primitives[i].sdf(p), k);
                return dist;
            },
            lo, hi, dx);
        progress.advance(spec.primitives.size());
        return uni;
    }
    openvdb::FloatGrid::Ptr uni;
    for (const auto& p : spec.primitives) {
        Vec a, b;
        p.bounds(a, b);
        auto g = sample([&](const Vec& x) { return p.sdf(x); }, a, b, dx);
        if (!uni)
            uni = g;
        else
            openvdb::tools::csgUnion(*uni, *g);
        progress.advance();
    }
    return uni;
}

// The zero surface as an outward-oriented triangle soup, quads split along the shorter diagonal.
TriangleSoup zero_surface(const openvdb::FloatGrid& uni) {
    std::vector<openvdb::Vec3s> points;
    std::vector<openvdb::Vec3I> tris;
    std::vector<openvdb::Vec4I> quads;
    openvdb::tools::volumeToMesh(uni, points, tris, quads, 0.0, 0.0);
    TriangleSoup soup;
    soup.points.reserve(points.size());
    for (const auto& p : points) soup.points.emplace_back(p.x(), p.y(), p.z());
    auto P = [&](unsigned i) -> const Vec& { return soup.points[i]; };
    auto add = [&](unsigned a, unsigned b, unsigned c) {
        soup.triangles.push_back({static_cast<int>(a), static_cast<int>(b), static_cast<int>(c)});
    };
    for (const auto& t : tris) add(t[0], t[1], t[2]);
    for (const auto& q : quads) {
        if ((P(q[0]) - P(q[2])).squaredNorm() <= (P(q[1]) - P(q[3])).squaredNorm()) {
            add(q[0], q[1], q[2]);
            add(q[0], q[2], q[3]);
        } else {
            add(q[0], q[1], q[3]);
            add(q[1], q[2], q[3]);
        }
    }
    // Orient outward whatever winding volumeToMesh uses.
    if (signed_volume(soup) < 0)
        for (auto& t : soup.triangles) std::swap(t[1], t[2]);
    soup.faces_in_file = soup.triangles.size();
    soup.source_face.resize(soup.triangles.size());
    std::iota(soup.source_face.begin(), soup.source_face.end(), std::size_t{0});
    return soup;
}

// Each face's part: that of the first primitive whose distance at the centroid is within `tie`
// of the nearest.
std::vector<int> primitive_labels(const TriangleSoup& soup, const ShapeSpec& spec, double tie) {
    std::vector<int> labels(soup.triangles.size());
    tbb::parallel_for(std::size_t{0}, soup.triangles.size(), [&](std::size_t f) {
        const auto& t = soup.triangles[f];
        const Vec c = (soup.points[static_cast<std::size_t>(t[0])] + soup.points[static_cast<std::size_t>(t[1])] +
                       soup.points[static_cast<std::size_t>(t[2])]) /
                      3.0;
        double best = std::numeric_limits<double>::infinity();
        std::vector<double> dist(spec.primitives.size());
        for (std::size_t i = 0; i < dist.size(); ++i) best = std::min(best, dist[i] = spec.primitives[i].sdf(c));
        for (std::size_t i = 0; i < dist.size(); ++i)
            if (dist[i] <= best + tie) {
                labels[f] = spec.primitives[i].part;
                break;
            }
    });
    return labels;
}

}  // namespace

ShapeResult make_shape(const ShapeParams& shape) {
    init_openvdb();
    const std::string& name = shape_name(shape);
    ShapeSpec spec;
    int resolution = 0;
    std::visit(
        [&](const auto& s) {
            using D = Def<std::decay_t<decltype(s)>>;
            D::keys().validate(s);
            spec = D::build(s);
            perturb(spec, s.perturb, static_cast<std::uint64_t>(s.seed));
            resolution = s.resolution;
        },
        shape);
    Vec lo, hi;
    const double dx = shape_voxel_size(name, spec, resolution, lo, hi);
    Progress progress(fmt::format("shape {}", name), spec.primitives.size() + 2);
    const auto uni = union_level_set(spec, lo, hi, dx, progress);
    const TriangleSoup soup = zero_surface(*uni);
    progress.advance();

    ShapeResult result;
    result.mesh = build_mesh(soup).tri;
    result.part_names = spec.parts;
    result.expected_genus = spec.genus;
    result.voxel_size = dx;
    result.labels = primitive_labels(soup, spec, 0.05 * dx);
    progress.advance();
    return result;
}

}  // namespace skelseg
