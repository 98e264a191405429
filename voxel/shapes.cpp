#include "voxel/shapes.hpp"

#include "core/errors.hpp"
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
struct ShapeDef {
    std::string name;
    std::string description;
    ParamSchema schema;
    std::function<ShapeSpec(const Config&)> build;
};

void add_common(ParamSchema& s, std::int64_t resolution) {
    s.add_int("resolution", resolution, 16, 512, "voxels along the longest side of the grid it is meshed at")
        .add_int("seed", 0, 0, std::numeric_limits<std::int32_t>::max(), "seed of the random perturbation")
        .add_double("perturb", 0.0, 0.0, 0.2,
                    "random relative change of every primitive's sizes and position (0: none)");
}

[[noreturn]] void invalid(const std::string& shape, const std::string& why) {
    throw InputError(fmt::format("shape '{}': {}", shape, why));
}

ShapeDef duo_spheres_shape() {
    ShapeDef d{"duo-spheres", "two overlapping spheres (the duo-spheres paper's test object)", {}, {}};
    add_common(d.schema, 64);
    d.schema.add_double("radius", 1.0, 0.05, 100.0, "radius of the first sphere")
        .add_double("radius2", 1.0, 0.05, 100.0, "radius of the second sphere")
        .add_double("overlap", 0.25, 0.02, 0.9, "depth of the overlap as a fraction of the smaller diameter")
        .add_double("blend", 0.0, 0.0, 100.0, "radius of a smooth fillet at the join (0: the sharp crease)");
    d.build = [](const Config& c) {
        const double r1 = c.get_double("radius"), r2 = c.get_double("radius2");
        const double dist = duo_spheres_distance(r1, r2, c.get_double("overlap"));
        ShapeSpec spec{{sphere({0, 0, 0}, r1, 0), sphere({dist, 0, 0}, r2, 1)}, {"sphere-1", "sphere-2"}, 0};
        spec.blend = c.get_double("blend");
        return spec;
    };
    return d;
}

ShapeDef dumbbell_shape() {
    ShapeDef d{"dumbbell", "two spheres joined by a bar", {}, {}};
    add_common(d.schema, 64);
    d.schema.add_double("radius", 1.0, 0.05, 100.0, "radius of the end spheres")
        .add_double("bar_radius", 0.35, 0.01, 100.0, "radius of the bar")
        .add_double("length", 4.0, 0.1, 1000.0, "distance between the sphere centres");
    d.build = [](const Config& c) {
        const double r = c.get_double("radius"), br = c.get_double("bar_radius"), len = c.get_double("length");
        if (br >= r) invalid("dumbbell", "bar_radius must be smaller than radius");
        if (len <= 2 * r) invalid("dumbbell", "length must exceed twice the radius so the bar shows");
        return ShapeSpec{{sphere({0, 0, 0}, r, 0), capsule({0, 0, 0}, {len, 0, 0}, br, 1), sphere({len, 0, 0}, r, 2)},
                         {"end-1", "bar", "end-2"},
                         0};
    };
    return d;
}

ShapeDef l_shape() {
    ShapeDef d{"L", "the L-shaped object of the short-cut-rule paper: an upright bar on a foot", {}, {}};
    add_common(d.schema, 64);
    d.schema.add_double("height", 3.0, 0.1, 1000.0, "height of the upright bar")
        .add_double("length", 2.5, 0.1, 1000.0, "length of the foot")
        .add_double("thickness", 1.0, 0.05, 1000.0, "thickness of both bars")
        .add_double("rounding", 0.1, 0.0, 100.0, "radius of the rounded box edges");
    d.build = [](const Config& c) {
        const double h = c.get_double("height"), l = c.get_double("length"), t = c.get_double("thickness");
        const double rr = c.get_double("rounding");
        if (h <= t || l <= t) invalid("L", "height and length must exceed the thickness");
        if (2 * rr >= t) invalid("L", "rounding must be less than half the thickness");
        return ShapeSpec{{box({0, 0, 0}, {t, h, t}, rr, 0), box({0, 0, 0}, {l, t, t}, rr, 1)}, {"upright", "foot"}, 0};
    };
    return d;
}

ShapeDef t_shape() {
    ShapeDef d{"T", "a crossbar on an upright stem", {}, {}};
    add_common(d.schema, 64);
    d.schema.add_double("width", 3.0, 0.1, 1000.0, "length of the crossbar")
        .add_double("height", 3.0, 0.1, 1000.0, "total height")
        .add_double("thickness", 1.0, 0.05, 1000.0, "thickness of crossbar and stem")
        .add_double("rounding", 0.1, 0.0, 100.0, "radius of the rounded box edges");
    d.build = [](const Config& c) {
        const double w = c.get_double("width"), h = c.get_double("height"), t = c.get_double("thickness");
        const double rr = c.get_double("rounding");
        if (w <= t || h <= t) invalid("T", "width and height must exceed the thickness");
        if (2 * rr >= t) invalid("T", "rounding must be less than half the thickness");
        return ShapeSpec{{box({-w / 2, h - t, 0}, {w / 2, h, t}, rr, 0), box({-t / 2, 0, 0}, {t / 2, h, t}, rr, 1)},
                         {"crossbar", "stem"},
                         0};
    };
    return d;
}

ShapeDef torus_shape() {
    ShapeDef d{"torus", "a ring torus (genus 1)", {}, {}};
    add_common(d.schema, 64);
    d.schema.add_double("major", 1.0, 0.05, 1000.0, "radius of the ring")
        .add_double("minor", 0.35, 0.01, 1000.0, "radius of the tube");
    d.build = [](const Config& c) {
        if (c.get_double("minor") >= c.get_double("major")) invalid("torus", "minor must be smaller than major");
        return ShapeSpec{{torus({0, 0, 0}, c.get_double("major"), c.get_double("minor"), 0)}, {"torus"}, 1};
    };
    return d;
}

ShapeDef double_torus_shape() {
    ShapeDef d{"double-torus", "two ring tori fused side by side (genus 2)", {}, {}};
    add_common(d.schema, 64);
    d.schema.add_double("major", 1.0, 0.05, 1000.0, "radius of each ring")
        .add_double("minor", 0.35, 0.01, 1000.0, "radius of each tube")
        .add_double("separation", 1.8, 0.01, 1000.0, "distance between the ring centres");
    d.build = [](const Config& c) {
        const double big = c.get_double("major"), r = c.get_double("minor"), s = c.get_double("separation");
        if (r >= big) invalid("double-torus", "minor must be smaller than major");
        if (s >= 2 * (big + r) || s - big <= r)
            invalid("double-torus", fmt::format("separation must lie in ({}, {}) = (major + minor, 2 (major + minor)) "
                                                "so the tori fuse and both holes stay open",
                                                big + r, 2 * (big + r)));
        return ShapeSpec{
            {torus({-s / 2, 0, 0}, big, r, 0), torus({s / 2, 0, 0}, big, r, 1)}, {"torus-1", "torus-2"}, 2};
    };
    return d;
}

ShapeDef cup_shape() {
    ShapeDef d{"cup",
               "a thin-walled open cylinder with a bottom and a handle (genus 1; perturb scales it as a whole)",
               {},
               {}};
    add_common(d.schema, 96);
    d.schema.add_double("radius", 1.0, 0.05, 1000.0, "outer radius of the body")
        .add_double("height", 2.0, 0.05, 1000.0, "height of the body")
        .add_double("wall", 0.12, 0.005, 100.0, "thickness of the wall and the bottom")
        .add_double("handle_radius", 0.5, 0.01, 1000.0, "radius of the handle's arc (its centre line)")
        .add_double("handle_thickness", 0.12, 0.005, 100.0, "radius of the handle's tube")
        .add_double("handle_offset", 0.25, 0.0, 1000.0, "how far outside the wall the arc's centre lies");
    d.build = [](const Config& c) {
        const double r = c.get_double("radius"), h = c.get_double("height"), w = c.get_double("wall");
        const double hr = c.get_double("handle_radius"), ht = c.get_double("handle_thickness"),
                     off = c.get_double("handle_offset");
        if (w >= r / 2 || 2 * w >= h) invalid("cup", "wall must be thinner than half the radius and half the height");
        if (off + ht >= hr)
            invalid("cup", "handle_offset + handle_thickness must be below handle_radius so the handle meets the wall");
        if (hr + ht >= h / 2)
            invalid("cup", "the handle (handle_radius + handle_thickness) must fit in half the height");
        // The handle's arc dips into the wall and stops at its middle, so it joins the wall
        // without entering the cup.
        return ShapeSpec{{cup({0, 0, 0}, r, h, w, 0), handle({r + off, 0, h / 2}, hr, ht, r - w / 2, 0.0, 0.0, 1)},
                         {"body", "handle"},
                         1};
    };
    return d;
}

ShapeDef bowl_shape() {
    ShapeDef d{
        "bowl", "the lower half of a thin spherical shell (genus 0, one part; perturb scales it as a whole)", {}, {}};
    add_common(d.schema, 96);
    d.schema.add_double("radius", 1.0, 0.05, 1000.0, "outer radius")
        .add_double("wall", 0.08, 0.005, 100.0, "thickness of the shell");
    d.build = [](const Config& c) {
        const double r = c.get_double("radius"), w = c.get_double("wall");
        if (w >= r / 2) invalid("bowl", "wall must be thinner than half the radius");
        return ShapeSpec{{bowl({0, 0, 0}, r, w, 0)}, {"bowl"}, 0};
    };
    return d;
}

ShapeDef star_shape() {
    ShapeDef d{"star", "a spherical body with k arms in a plane", {}, {}};
    add_common(d.schema, 64);
    d.schema.add_int("arms", 5, 1, 16, "number of arms")
        .add_double("body_radius", 1.0, 0.05, 1000.0, "radius of the body")
        .add_double("arm_length", 2.0, 0.05, 1000.0, "how far each arm reaches beyond the body")
        .add_double("arm_radius", 0.3, 0.01, 1000.0, "radius of each arm");
    d.build = [](const Config& c) {
        const auto k = c.get_int("arms");
        const double rb = c.get_double("body_radius"), la = c.get_double("arm_length"), ra = c.get_double("arm_radius");
        if (ra >= rb) invalid("star", "arm_radius must be smaller than body_radius");
        if (k > 1 && ra >= rb * std::sin(kPi / static_cast<double>(k)))
            invalid("star", "arms are too thick for their number: they would fuse at the body");
        ShapeSpec spec;
        spec.primitives.push_back(sphere({0, 0, 0}, rb, 0));
        spec.parts.push_back("body");
        for (std::int64_t i = 0; i < k; ++i) {
            const double angle = 2 * kPi * static_cast<double>(i) / static_cast<double>(k);
            const Vec dir(std::cos(angle), std::sin(angle), 0);
            spec.primitives.push_back(capsule({0, 0, 0}, dir * (rb + la - ra), ra, static_cast<int>(i) + 1));
            spec.parts.push_back(fmt::format("arm-{}", i + 1));
        }
        return spec;
    };
    return d;
}

ShapeDef quadruped_shape() {
    ShapeDef d{"quadruped", "a four-legged animal: body, four legs, neck with head, tail", {}, {}};
    add_common(d.schema, 64);
    d.schema.add_double("body_length", 2.4, 0.1, 1000.0, "length of the body axis")
        .add_double("body_radius", 0.6, 0.05, 1000.0, "radius of the body")
        .add_double("leg_length", 1.6, 0.05, 1000.0, "how far the legs reach below the body")
        .add_double("leg_radius", 0.22, 0.01, 1000.0, "radius of the legs")
        .add_double("neck_length", 1.0, 0.05, 1000.0, "length of the neck")
        .add_double("head_radius", 0.45, 0.01, 1000.0, "radius of the head")
        .add_double("tail_length", 1.2, 0.05, 1000.0, "length of the tail")
        .add_double("tail_radius", 0.2, 0.01, 1000.0, "radius of the tail");
    d.build = [](const Config& c) {
        const double L = c.get_double("body_length"), rb = c.get_double("body_radius");
        const double ll = c.get_double("leg_length"), rl = c.get_double("leg_radius");
        const double ln = c.get_double("neck_length"), rh = c.get_double("head_radius");
        const double lt = c.get_double("tail_length"), rt = c.get_double("tail_radius");
        if (rl >= 0.6 * rb) invalid("quadruped", "leg_radius must be below 0.6 body_radius so the legs stay apart");
        if (rt >= rb || rh >= 2 * rb) invalid("quadruped", "tail or head too thick for the body");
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
    };
    return d;
}

ShapeDef bent_limb_shape() {
    ShapeDef d{"bent-limb",
               "a body with one limb of constant radius bent at a right angle: body, upper and lower limb (the bend "
               "does not narrow)",
               {},
               {}};
    add_common(d.schema, 64);
    d.schema.add_double("body_radius", 1.0, 0.05, 1000.0, "radius of the body")
        .add_double("limb_radius", 0.3, 0.01, 1000.0, "radius of the limb, the same along its length")
        .add_double("upper_length", 1.8, 0.05, 1000.0, "length of the upper limb outside the body, to the bend")
        .add_double("lower_length", 1.8, 0.05, 1000.0, "length of the lower limb beyond the bend")
        .add_double("turn", 90.0, 0.0, 150.0, "how far the limb turns at the bend, degrees (90: a right angle)")
        .add_double("blend", 0.1, 0.0, 100.0, "radius of a smooth fillet at every join (0: sharp creases)");
    d.build = [](const Config& c) {
        const double rb = c.get_double("body_radius"), rl = c.get_double("limb_radius");
        const double lu = c.get_double("upper_length"), ll = c.get_double("lower_length");
        const double turn = c.get_double("turn") * kPi / 180;
        if (rl >= 0.7 * rb) invalid("bent-limb", "limb_radius must be below 0.7 body_radius so the limb protrudes");
        if (lu <= 2 * rl || ll <= 2 * rl) invalid("bent-limb", "each limb must be longer than its diameter");
        const Vec elbow(rb + lu, 0, 0);
        const Vec hand = elbow + ll * Vec(std::cos(turn), 0, -std::sin(turn));
        ShapeSpec spec{{sphere({0, 0, 0}, rb, 0), capsule({0.5 * rb, 0, 0}, elbow, rl, 1), capsule(elbow, hand, rl, 2)},
                       {"body", "upper", "lower"},
                       0};
        spec.blend = c.get_double("blend");
        return spec;
    };
    return d;
}

ShapeDef fin_shape() {
    ShapeDef d{"fin", "a thin flat fin standing on an elongated body (a dorsal fin): body and fin", {}, {}};
    add_common(d.schema, 64);
    d.schema.add_double("body_length", 3.0, 0.1, 1000.0, "length of the body axis")
        .add_double("body_radius", 0.6, 0.05, 1000.0, "radius of the body")
        .add_double("fin_height", 1.0, 0.05, 1000.0, "how far the fin stands above the body")
        .add_double("fin_length", 1.4, 0.05, 1000.0, "length of the fin along the body")
        .add_double("fin_thickness", 0.1, 0.005, 100.0, "thickness of the fin");
    d.build = [](const Config& c) {
        const double L = c.get_double("body_length"), rb = c.get_double("body_radius");
        const double h = c.get_double("fin_height"), l = c.get_double("fin_length"), t = c.get_double("fin_thickness");
        if (t >= rb) invalid("fin", "fin_thickness must be below body_radius");
        if (l >= L) invalid("fin", "fin_length must be below body_length");
        const double base = 0.5 * rb;  // the fin starts inside the body so the join is closed
        ShapeSpec spec{{capsule({-L / 2, 0, 0}, {L / 2, 0, 0}, rb, 0),
                        box({-l / 2, -t / 2, base}, {l / 2, t / 2, rb + h}, 0.45 * t, 1)},
                       {"body", "fin"},
                       0};
        return spec;
    };
    return d;
}

ShapeDef plane_shape() {
    ShapeDef d{"plane",
               "an elongated body with two thin wings across its middle (an aeroplane without a tail): body, left and "
               "right wing (the body does not narrow where the wings join)",
               {},
               {}};
    add_common(d.schema, 96);
    d.schema.add_double("body_length", 4.0, 0.1, 1000.0, "length of the body axis")
        .add_double("body_radius", 0.35, 0.05, 1000.0, "radius of the body")
        .add_double("span", 1.8, 0.05, 1000.0, "how far each wing reaches beyond the body")
        .add_double("chord", 0.9, 0.05, 1000.0, "width of the wings along the body")
        .add_double("wing_thickness", 0.24, 0.005, 100.0,
                    "thickness of the wings (at 0.24 on a body of radius 0.35 the skeleton has a branch in each "
                    "wing at 96 voxels)");
    d.build = [](const Config& c) {
        const double L = c.get_double("body_length"), rb = c.get_double("body_radius");
        const double span = c.get_double("span"), chord = c.get_double("chord"), t = c.get_double("wing_thickness");
        if (t >= rb) invalid("plane", "wing_thickness must be below body_radius");
        if (chord >= 0.5 * L) invalid("plane", "chord must be below half the body_length");
        const double root = 0.5 * rb;  // the wings start inside the body so the joins are closed
        return ShapeSpec{{capsule({-L / 2, 0, 0}, {L / 2, 0, 0}, rb, 0),
                          box({-chord / 2, root, -t / 2}, {chord / 2, rb + span, t / 2}, 0.45 * t, 1),
                          box({-chord / 2, -rb - span, -t / 2}, {chord / 2, -root, t / 2}, 0.45 * t, 2)},
                         {"body", "left wing", "right wing"},
                         0};
    };
    return d;
}

ShapeDef glasses_shape() {
    ShapeDef d{
        "glasses", "a thin frame: two rings joined by a bridge (glasses without temples): rings and bridge", {}, {}};
    add_common(d.schema, 192);
    d.schema.add_double("ring", 1.0, 0.05, 1000.0, "radius of each ring (its centre line)")
        .add_double("frame", 0.06, 0.005, 100.0, "radius of the rings' tube")
        .add_double("gap", 0.5, 0.01, 1000.0, "distance between the two rings' tubes (the bridge's span)")
        .add_double("bridge", 0.05, 0.005, 100.0, "radius of the bridge");
    d.build = [](const Config& c) {
        const double ring = c.get_double("ring"), frame = c.get_double("frame"), gap = c.get_double("gap");
        const double bridge = c.get_double("bridge");
        if (frame >= ring) invalid("glasses", "frame must be below ring");
        if (bridge > frame) invalid("glasses", "bridge must be at most frame (it joins the two tubes)");
        const double centre = ring + frame + gap / 2;  // each ring's centre, on the x axis
        return ShapeSpec{{torus({-centre, 0, 0}, ring, frame, 0), torus({centre, 0, 0}, ring, frame, 1),
                          capsule({-centre + ring, 0, 0}, {centre - ring, 0, 0}, bridge, 2)},
                         {"left ring", "right ring", "bridge"},
                         2};
    };
    return d;
}

std::vector<ShapeDef> make_registry() {
    std::vector<ShapeDef> defs;
    defs.push_back(duo_spheres_shape());
    defs.push_back(dumbbell_shape());
    defs.push_back(l_shape());
    defs.push_back(t_shape());
    defs.push_back(torus_shape());
    defs.push_back(double_torus_shape());
    defs.push_back(cup_shape());
    defs.push_back(bowl_shape());
    defs.push_back(star_shape());
    defs.push_back(quadruped_shape());
    defs.push_back(bent_limb_shape());
    defs.push_back(fin_shape());
    defs.push_back(glasses_shape());
    defs.push_back(plane_shape());
    return defs;
}

const std::vector<ShapeDef>& registry() {
    static const std::vector<ShapeDef> defs = make_registry();
    return defs;
}

const ShapeDef& def_of(const std::string& name) {
    for (const auto& d : registry())
        if (d.name == name) return d;
    std::string known;
    for (const auto& d : registry()) known += (known.empty() ? "" : ", ") + d.name;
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

const std::string& shape_description(const std::string& name) {
    return def_of(name).description;
}

const ParamSchema& shape_schema(const std::string& name) {
    return def_of(name).schema;
}

double duo_spheres_distance(double r1, double r2, double overlap) {
    return r1 + r2 - overlap * 2 * std::min(r1, r2);
}

ShapeResult make_shape(const std::string& name) {
    const auto& d = def_of(name);
    return make_shape(name, Config(d.schema));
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

ShapeResult make_shape(const std::string& name, const Config& params) {
    init_openvdb();
    const auto& d = def_of(name);
    ShapeSpec spec = d.build(params);
    perturb(spec, params.get_double("perturb"), static_cast<std::uint64_t>(params.get_int("seed")));
    Vec lo, hi;
    const double dx = shape_voxel_size(name, spec, static_cast<int>(params.get_int("resolution")), lo, hi);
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
