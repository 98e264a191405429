#include "voxel/voxelize.hpp"

#include "core/clock.hpp"
#include "core/errors.hpp"
#include "core/fill_holes.hpp"
#include "core/mesh_info.hpp"
#include "core/progress.hpp"
#include "voxel/topology.hpp"
#include "voxel/vdb_common.hpp"

#include <fmt/format.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetRebuild.h>
#include <openvdb/tools/MeshToVolume.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>

namespace skelseg {
namespace {

struct VdbMesh {
    std::vector<openvdb::Vec3s> points;
    std::vector<openvdb::Vec3I> triangles;
};

// The soup as OpenVDB takes it: float points relative to the grid's origin (so that their
// rounding does not depend on where the mesh lies), triangles in Morton order.
VdbMesh to_vdb(const TriangleSoup& soup, const GridGeometry& g) {
    VdbMesh m;
    m.points.reserve(soup.points.size());
    const Eigen::Vector3d origin(g.origin[0], g.origin[1], g.origin[2]);
    for (const auto& p : soup.points) {
        const Eigen::Vector3d q = p - origin;
        m.points.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()));
    }
    // Triangles in Morton order of their centroids: OpenVDB voxelizes them in chunks, each into
    // its own tree, and neighbours in a chunk share tree nodes.
    const BoundingBox box = bounding_box(soup.points);
    const Eigen::Vector3d lo = box.min, extent = box.extent();
    const double scale = 1023.0 / std::max(extent.maxCoeff(), 1e-300);
    auto spread = [](std::uint64_t x) {
        x &= 0x3ff;
        x = (x | x << 16) & 0x30000ff;
        x = (x | x << 8) & 0x300f00f;
        x = (x | x << 4) & 0x30c30c3;
        x = (x | x << 2) & 0x9249249;
        return x;
    };
    std::vector<std::pair<std::uint64_t, std::uint32_t>> order(soup.triangles.size());
    for (std::size_t f = 0; f < soup.triangles.size(); ++f) {
        const auto& t = soup.triangles[f];
        const Eigen::Vector3d c =
            (soup.points[static_cast<std::size_t>(t[0])] + soup.points[static_cast<std::size_t>(t[1])] +
             soup.points[static_cast<std::size_t>(t[2])]) /
            3.0;
        const Eigen::Vector3d q = ((c - lo) * scale).cwiseMax(0.0).cwiseMin(1023.0);
        order[f] = {spread(static_cast<std::uint64_t>(q.x())) | spread(static_cast<std::uint64_t>(q.y())) << 1 |
                        spread(static_cast<std::uint64_t>(q.z())) << 2,
                    static_cast<std::uint32_t>(f)};
    }
    std::sort(order.begin(), order.end());
    m.triangles.reserve(soup.triangles.size());
    for (const auto& [key, f] : order) {
        const auto& t = soup.triangles[f];
        m.triangles.emplace_back(static_cast<unsigned>(t[0]), static_cast<unsigned>(t[1]), static_cast<unsigned>(t[2]));
    }
    return m;
}

}  // namespace

GridGeometry voxel_grid(const TriangleSoup& soup, const VoxelizeOptions& o) {
    const BoundingBox box = bounding_box(soup.points);
    const double longest = box.extent().maxCoeff();
    if (!(longest > 0)) throw InputError("cannot voxelize a mesh whose bounding box is a point");
    const Eigen::Vector3d extent = box.extent();
    const char* axis = "xyz";
    for (int a = 0; a < 3; ++a)
        if (!(extent[a] > 1e-9 * longest))
            throw InputError(
                fmt::format("the mesh is flat (no extent along {}): it encloses no volume to voxelize", axis[a]));
    GridGeometry g;
    g.voxel_size = o.size > 0 ? o.size : longest / o.resolution;
    // The voxel transform needs a normal, non-tiny scale, every index must fit an int, and a
    // voxel must be large against the coordinates' rounding.
    const double reach = std::max(box.min.cwiseAbs().maxCoeff(), box.max.cwiseAbs().maxCoeff());
    const double span = o.anchor == LatticeAnchor::World ? reach : longest;  // what an index counts from
    if (!std::isnormal(g.voxel_size) || g.voxel_size < 1e-20 || span / g.voxel_size > 1e8 ||
        reach / g.voxel_size > 1e12)
        throw InputError(
            fmt::format("the mesh's coordinates (extent {:.3g}, up to {:.3g} from the origin) are out of "
                        "the range a voxel grid can hold: scale or centre the mesh",
                        longest, reach));
    // OpenVDB refuses a transform whose scale's determinant is below 3e-15 (voxels under 1.44e-5).
    if (g.voxel_size * g.voxel_size * g.voxel_size < 3e-15)
        throw InputError(
            fmt::format("the mesh is too small to voxelize: at voxel.resolution {} its voxels would be {:.3g} "
                        "across, below OpenVDB's smallest (1.44e-5); scale the mesh up (its longest side is {:.3g})",
                        o.resolution, g.voxel_size, longest));
    for (int a = 0; a < 3; ++a) {
        const auto ua = static_cast<std::size_t>(a);
        if (o.anchor == LatticeAnchor::World) {
            const int lo = static_cast<int>(std::floor(box.min[a] / g.voxel_size)) - o.padding;
            const int hi = static_cast<int>(std::ceil(box.max[a] / g.voxel_size)) + o.padding;
            g.offset[ua] = lo;
            g.dims[ua] = hi - lo + 1;
        } else {
            // At the bounding box: its lowest corner lies `phase` of a voxel past index 0 on each
            // axis, so a moved mesh is sampled at the same places (up to the rounding of its
            // coordinates) and gives the same voxels.
            g.origin[ua] = box.min[a] - o.phase * g.voxel_size;
            const int hi = static_cast<int>(std::ceil(o.phase + extent[a] / g.voxel_size)) + o.padding;
            g.offset[ua] = -o.padding;
            g.dims[ua] = hi + o.padding + 1;
        }
    }
    return g;
}

namespace {

// Samples a predicate on a float grid at every voxel of geom, in parallel over z-slices.
template <class Pred>
std::vector<std::uint8_t> sample(const openvdb::FloatGrid& grid, const GridGeometry& g, Pred pred) {
    std::vector<std::uint8_t> out(g.size(), 0);
    tbb::parallel_for(0, g.dims[2], [&](int k) {
        auto acc = grid.getConstAccessor();
        for (int j = 0; j < g.dims[1]; ++j)
            for (int i = 0; i < g.dims[0]; ++i) {
                const openvdb::Coord c(g.offset[0] + i, g.offset[1] + j, g.offset[2] + k);
                out[g.index(i, j, k)] = pred(acc.getValue(c)) ? 1 : 0;
            }
    });
    return out;
}

// Voxels reachable from the grid border through voxels where `open` is set (6-connected).
std::vector<std::uint8_t> flood_from_border(const GridGeometry& g, const std::vector<std::uint8_t>& open) {
    std::vector<std::uint8_t> reached(g.size(), 0);
    std::vector<std::size_t> stack;
    auto push = [&](int i, int j, int k) {
        if (!g.contains(i, j, k)) return;
        const std::size_t v = g.index(i, j, k);
        if (reached[v] || !open[v]) return;
        reached[v] = 1;
        stack.push_back(v);
    };
    for (int k = 0; k < g.dims[2]; ++k)
        for (int j = 0; j < g.dims[1]; ++j)
            for (int i = 0; i < g.dims[0]; ++i)
                if (i == 0 || j == 0 || k == 0 || i == g.dims[0] - 1 || j == g.dims[1] - 1 || k == g.dims[2] - 1)
                    push(i, j, k);
    while (!stack.empty()) {
        const std::size_t v = stack.back();
        stack.pop_back();
        const auto [i, j, k] = g.coords(v);
        for (const auto& d : kFaceNeighbours) push(i + d[0], j + d[1], k + d[2]);
    }
    return reached;
}

}  // namespace

namespace {

// Removes interior components (6-connected, as voxel_topology counts them) smaller than
// min_voxels; returns how many went. `topology`: the mask's, where already counted.
std::size_t remove_specks(InteriorMask& mask, std::size_t min_voxels, const std::optional<VoxelTopology>& topology) {
    if (min_voxels <= 1) return 0;
    const VoxelTopology counted = topology ? VoxelTopology{} : voxel_topology(mask);
    const VoxelTopology& t = topology ? *topology : counted;
    std::size_t removed = 0;
    for (const auto& c : t.components) removed += c.voxels < min_voxels;
    if (removed == 0) return 0;
    for (std::size_t v = 0; v < mask.inside.size(); ++v)
        if (t.label[v] >= 0 && t.components[static_cast<std::size_t>(t.label[v])].voxels < min_voxels) {
            mask.inside[v] = 0;
            --mask.count;
        }
    return removed;
}

}  // namespace

std::vector<std::size_t> interior_components(const InteriorMask& mask) {
    std::vector<std::size_t> sizes;
    for (const auto& c : voxel_topology(mask).components) sizes.push_back(c.voxels);
    std::sort(sizes.begin(), sizes.end(), std::greater<>());
    return sizes;
}

const char* to_string(VoxelizeMethod method) {
    switch (method) {
        case VoxelizeMethod::Auto:
            return "auto";
        case VoxelizeMethod::LevelSet:
            return "level-set";
        case VoxelizeMethod::Shell:
            return "shell";
        case VoxelizeMethod::Crossings:
            return "crossings";
    }
    return "?";
}

const OptionKeys<VoxelizeOptions>& voxel_keys() {
    using O = VoxelizeOptions;
    static const auto keys =
        OptionKeys<O>()
            .number("voxel.resolution", &O::resolution, 8, 1024, "voxels along the longest side of the bounding box")
            .number("voxel.size", &O::size, 0.0, 1e12,
                    "voxel edge in the mesh's units, in place of voxel.resolution (0: the longest side / "
                    "voxel.resolution); the grid's lattice is anchored at the origin, so two meshes voxelized at one "
                    "size share their voxels")
            .choice("voxel.method", &O::method,
                    {{"auto", VoxelizeMethod::Auto},
                     {"level-set", VoxelizeMethod::LevelSet},
                     {"shell", VoxelizeMethod::Shell},
                     {"crossings", VoxelizeMethod::Crossings}},
                    "auto: level-set for closed, manifold, one-component meshes, shell otherwise; crossings: a closed "
                    "surface's exact winding number at each voxel centre from its crossings with the grid lines (no "
                    "level set)")
            .number(
                "voxel.shell", &O::shell, 0.5, 16.0,
                "shell method: half thickness, in voxels, of the band that seals gaps before the exterior flood fill")
            .choice("voxel.anchor", &O::anchor, {{"world", LatticeAnchor::World}, {"box", LatticeAnchor::Box}},
                    "where the voxel lattice is anchored: world: voxel centres at multiples of the voxel size (a moved "
                    "mesh is sampled elsewhere); box: at the mesh's bounding box, by voxel.phase (a moved or scaled "
                    "mesh gives the same voxels)")
            .number("voxel.phase", &O::phase, 0.0, 1.0,
                    "with voxel.anchor = box: the bounding box's lowest corner lies this fraction of a voxel past a "
                    "plane of voxel centres on each axis (0.5: the box's faces midway between centre planes)")
            .number("voxel.min_component", &O::min_component, 1, 1000000,
                    "interior components with fewer voxels than this are removed as specks (1: keep all)")
            .flag("voxel.fill_holes", &O::fill_holes,
                  "close each boundary loop with a fan around its centroid before voxelizing")
            .flag(
                "voxel.correct_sign", &O::correct_sign,
                "level-set method: where the level set's sign and the surface's crossings with the grid lines disagree "
                "on a voxel centre (near walls a few voxels thin), the crossings decide")
            .flag("voxel.carve_gaps", &O::carve_gaps,
                  "level-set method: where the surface leaves and re-enters between two interior voxel centres (parts "
                  "closer than a voxel), remove the centre nearer the surface, so the parts do not join in the voxels")
            .flag("voxel.fill_perforations", &O::fill_perforations,
                  "level-set method on a closed surface: while the voxel genus exceeds the surface's, fill the "
                  "background "
                  "voxels that close a tunnel sampling made in a part thinner than a voxel, nearest the surface first");
    return keys;
}

ConfigSchema voxel_schema() {
    return voxel_keys().schema();
}

int voxel_padding(int charge_layers, double shell) {
    return charge_layers + 2 + static_cast<int>(std::ceil(shell));
}

VoxelizeOptions voxelize_options(const Config& c, int charge_layers) {
    VoxelizeOptions o = voxel_keys().read(c);
    o.padding = voxel_padding(charge_layers, o.shell);
    return o;
}

void VoxelizeOptions::validate() const {
    voxel_keys().validate(*this);
    if (padding < 0 || padding > 1000)
        throw ConfigError(fmt::format("voxelize: padding {} must be in [0, 1000]", padding));
}

namespace {

// A closed surface that bounds no volume (a sheet doubled back on itself, a surface folded flat)
// would still get voxels from the band round it: refused before any work.
void check_encloses_volume(const TriangleSoup& soup, const GridGeometry& g, int resolution) {
    double volume = 0.0;
    const Eigen::Vector3d o0 = soup.points.front();  // about a point of the mesh: no cancellation far from the origin
    for (const auto& t : soup.triangles) {
        const Eigen::Vector3d a = soup.points[static_cast<std::size_t>(t[0])] - o0,
                              b = soup.points[static_cast<std::size_t>(t[1])] - o0,
                              c = soup.points[static_cast<std::size_t>(t[2])] - o0;
        volume += a.dot(b.cross(c)) / 6.0;
    }
    const double voxel = g.voxel_size * g.voxel_size * g.voxel_size;
    if (std::abs(volume) < 0.5 * voxel)
        throw InputError(
            fmt::format("the mesh encloses no volume: its closed surface bounds {:.3g}, less than half a voxel "
                        "({:.3g}) at voxel.resolution {} (a sheet doubled back on itself?)",
                        std::abs(volume), voxel, resolution));
}

// What the interior's two methods read.
struct VoxelizeInput {
    const TriangleSoup& soup;
    const MeshInfo& info;
    bool closed_manifold;
    const GridGeometry& g;
    openvdb::math::Transform::Ptr xform;
    VdbMesh vm;
};

// The interior of a closed surface and, per voxel, how far from the surface it lies (what the
// perforation fill orders its candidates by): the level set's negative centres (corrected by the
// crossings where asked) and its distance, or the crossings' winding numbers and the distance to
// the plane through the nearest crossing along each axis.
std::function<double(std::size_t)> closed_interior(const VoxelizeInput& in, const VoxelizeOptions& o,
                                                   VoxelizeResult& result) {
    const GridGeometry& g = in.g;
    InteriorMask& mask = result.mask;
    if (result.method == VoxelizeMethod::Crossings) {
        CrossingInterior ci = interior_by_crossings(in.soup, g, o.carve_gaps);
        mask.inside = std::move(ci.inside);
        result.gaps = ci.gaps;
        return [distance = std::move(ci.surface_distance)](std::size_t v) { return static_cast<double>(distance[v]); };
    }
    // A band of 2 voxels each side: what is read is the sign everywhere (OpenVDB floods it past
    // the band) and the distance of the perforation fill's candidates, background voxels next to
    // the surface. A band of 3 gave the same labels on all labels-check inputs and cost a fifth more.
    openvdb::FloatGrid::ConstPtr ls =
        openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(*in.xform, in.vm.points, in.vm.triangles, 2.0f);
    mask.inside = sample(*ls, g, [](float v) { return v < 0.0f; });
    if (o.correct_sign || o.carve_gaps)
        result.gaps = correct_by_crossings(in.soup, g, mask.inside, {o.correct_sign, o.carve_gaps});
    return [ls, acc = ls->getConstAccessor(), &g](std::size_t v) mutable {
        const auto [i, j, k] = g.coords(v);
        return static_cast<double>(acc.getValue(coord_of(g, i, j, k)));
    };
}

// The interior of a closed surface with the tunnels that sampling made filled.
void surface_interior(const VoxelizeInput& in, const VoxelizeOptions& o, Progress& progress, VoxelizeResult& result) {
    const GridGeometry& g = in.g;
    const std::function<double(std::size_t)> distance = closed_interior(in, o, result);
    progress.advance(2);
    InteriorMask& mask = result.mask;
    if (o.fill_perforations && in.closed_manifold) {
        long genus = 0;
        for (const auto& c : in.info.components) genus += c.genus.value_or(0);
        result.topology.emplace();
        result.perforations = fill_perforations(g, mask.inside, static_cast<int>(genus), distance, &*result.topology);
    }
    for (auto b : mask.inside) mask.count += b;
    if (mask.count == 0)
        throw InputError(
            "voxelization found no interior voxel: the mesh is too thin for voxel.resolution "
            "(raise it) or not closed (use voxel.method=shell)");
}

// The object thickened by the shell as a narrow-band level set: the udf less the shell, inside
// what the exterior does not reach.
openvdb::FloatGrid::Ptr thickened(const openvdb::FloatGrid& udf, const std::vector<std::uint8_t>& exterior,
                                  const GridGeometry& g, openvdb::math::Transform::Ptr xform, float shell_world,
                                  float band) {
    auto thick = openvdb::FloatGrid::create(band);
    thick->setTransform(std::move(xform));
    thick->setGridClass(openvdb::GRID_LEVEL_SET);
    auto ua = udf.getConstAccessor();
    auto ta = thick->getAccessor();
    for (std::size_t v = 0; v < g.size(); ++v) {
        const auto [i, j, k] = g.coords(v);
        const auto c = coord_of(g, i, j, k);
        const float d = ua.getValue(c) - shell_world;
        if (d < (exterior[v] ? band : 0.0f))
            ta.setValue(c, d);
        else if (!exterior[v])
            ta.setValueOff(c, -band);
    }
    thick->pruneGrid();
    return thick;
}

// The shell (udf < shell) seals gaps narrower than itself; the exterior is what the grid border
// reaches around it. T = not exterior is the object thickened by the shell; its outer surface is
// the offset surface udf = shell, which the udf gives to sub-voxel accuracy. Rebuilding T's
// signed distance from that surface and keeping what lies deeper than `shell` undoes the
// thickening (a morphological closing of the object).
void shell_interior(const VoxelizeInput& in, const VoxelizeOptions& o, Progress& progress, VoxelizeResult& result) {
    const GridGeometry& g = in.g;
    const auto shell_world = static_cast<float>(o.shell * g.voxel_size);
    const auto band = static_cast<float>((o.shell + 3.0) * g.voxel_size);
    auto udf = openvdb::tools::meshToUnsignedDistanceField<openvdb::FloatGrid>(
        *in.xform, in.vm.points, in.vm.triangles, std::vector<openvdb::Vec4I>{}, static_cast<float>(o.shell + 3.0));
    const auto open = sample(*udf, g, [&](float v) { return v >= shell_world; });
    progress.advance();
    const auto exterior = flood_from_border(g, open);
    const auto thick = thickened(*udf, exterior, g, in.xform, shell_world, band);
    auto rebuilt = openvdb::tools::levelSetRebuild(*thick, 0.0f, static_cast<float>(o.shell + 3.0));
    progress.advance();
    InteriorMask& mask = result.mask;
    mask.inside = sample(*rebuilt, g, [&](float v) { return v < -shell_world; });
    std::size_t not_exterior = 0;
    for (std::size_t v = 0; v < g.size(); ++v) {
        not_exterior += exterior[v] == 0;
        mask.count += mask.inside[v];
    }
    result.shell_voxels = not_exterior - std::min(not_exterior, mask.count);
    if (mask.count == 0 || static_cast<double>(mask.count) < 0.02 * static_cast<double>(not_exterior))
        throw InputError(fmt::format(
            "voxelization leaked: the exterior flood fill entered the mesh through holes wider than the shell "
            "({} interior voxels against {} shell voxels); raise voxel.shell (now {}) or repair the holes",
            mask.count, result.shell_voxels, o.shell));
}

}  // namespace

VoxelizeResult voxelize(const TriangleSoup& input, const VoxelizeOptions& o) {
    o.validate();
    const auto t0 = Clock::now();
    init_openvdb();
    VoxelizeResult result;
    result.method = o.method;
    // The grid is fitted to the input; the fill only closes holes inside its bounding box.
    const GridGeometry g = voxel_grid(input, o);
    // A closed input is voxelized as it is, not copied.
    const HoleFill fill = o.fill_holes ? hole_fill(input) : HoleFill{};
    result.holes_filled = fill.holes;
    const TriangleSoup filled = fill.triangles.empty() ? TriangleSoup{} : with_fill(input, fill);
    const TriangleSoup& soup = fill.triangles.empty() ? input : filled;
    const MeshInfo info = analyze_mesh(soup);
    const bool closed_manifold = info.closed && info.non_manifold_edges == 0 && info.non_manifold_vertices == 0;
    if (o.method == VoxelizeMethod::Auto)
        result.method =
            closed_manifold && info.components.size() == 1 ? VoxelizeMethod::LevelSet : VoxelizeMethod::Shell;
    if (result.method == VoxelizeMethod::Crossings && !info.closed)
        throw InputError(
            "voxel.method=crossings needs a closed surface (every edge shared by two faces after hole filling); "
            "use voxel.method=auto or shell");
    if (closed_manifold) check_encloses_volume(soup, g, o.resolution);
    // The crossings read the soup itself; OpenVDB's methods its float copy.
    const VoxelizeInput in{soup, info, closed_manifold, g,
                           // the float points' frame: relative to the grid's origin
                           openvdb::math::Transform::createLinearTransform(g.voxel_size),
                           result.method == VoxelizeMethod::Crossings ? VdbMesh{} : to_vdb(soup, g)};
    Progress progress("voxelize", 3);
    result.mask.geom = g;
    if (result.method == VoxelizeMethod::LevelSet || result.method == VoxelizeMethod::Crossings)
        surface_interior(in, o, progress, result);
    else
        shell_interior(in, o, progress, result);
    result.specks_removed = remove_specks(result.mask, static_cast<std::size_t>(o.min_component), result.topology);
    if (result.specks_removed > 0) result.topology.reset();  // counted before the specks went
    progress.advance();
    result.seconds = seconds_since(t0);
    return result;
}

void write_mask_vdb(const std::filesystem::path& path, const InteriorMask& mask) {
    init_openvdb();
    auto grid = openvdb::BoolGrid::create(false);
    grid->setTransform(transform_of(mask.geom));
    grid->setName("interior");
    auto acc = grid->getAccessor();
    const auto& g = mask.geom;
    for (int k = 0; k < g.dims[2]; ++k)
        for (int j = 0; j < g.dims[1]; ++j)
            for (int i = 0; i < g.dims[0]; ++i)
                if (mask.inside[g.index(i, j, k)]) acc.setValue(coord_of(g, i, j, k), true);
    write_grids_atomically(path, {grid});
}

}  // namespace skelseg
