#include "runners/demo.hpp"

#include "core/atomic_file.hpp"
#include "core/clock.hpp"
#include "core/errors.hpp"
#include "core/labels.hpp"
#include "core/mesh_info.hpp"
#include "core/mesh_io.hpp"
#include "core/metrics.hpp"
#include "pipeline/segment.hpp"
#include "skeleton/skeleton.hpp"
#include "voxel/field.hpp"
#include "voxel/shapes.hpp"
#include "voxel/voxelize.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <sstream>

namespace skelseg {
namespace fs = std::filesystem;

const OptionKeys<DemoOptions>& demo_keys() {
    using O = DemoOptions;
    static const auto keys =
        OptionKeys<O>()
            .text("demo.shapes", &O::shapes, {}, "comma-separated built-in shapes to run, or 'all'")
            .number("demo.resolution", &O::resolution, 16, 512,
                    "grid resolution the shapes are meshed at (a thin shape whose own default is finer than 96: that "
                    "default)")
            .nest(&O::segment, segment_keys());
    return keys;
}

const ConfigSchema& demo_schema() {
    static const ConfigSchema schema = demo_keys().schema();
    return schema;
}

bool DemoResult::all_ok() const {
    for (const auto& s : shapes)
        if (!s.ok) return false;
    return true;
}

namespace {

std::vector<std::string> selected_shapes(const std::string& spec) {
    if (spec == "all") return shape_names();
    std::vector<std::string> out;
    std::stringstream ss(spec);
    for (std::string item; std::getline(ss, item, ',');) {
        if (item.empty()) continue;
        shape_defaults(item);  // throws InputError naming the known shapes
        out.push_back(item);
    }
    if (out.empty()) throw ConfigError("config key 'demo.shapes' names no shape");
    return out;
}

// The shape's parameters: its defaults at the demo's resolution; a shape thinner than that
// resolution can mesh (the glasses' frame) keeps its own, finer default.
ShapeParams demo_shape(const std::string& name, int resolution) {
    ShapeParams params = shape_defaults(name);
    std::visit([&](auto& s) { s.resolution = std::max(resolution, s.resolution > 96 ? s.resolution : 0); }, params);
    return params;
}

DemoShapeResult run_shape(const std::string& name, const fs::path& dir, const DemoOptions& options) {
    DemoShapeResult r;
    r.shape = name;
    const auto t0 = Clock::now();
    const ShapeParams params = demo_shape(name, options.resolution);
    ShapeResult shape = make_shape(params);
    const MeshInfo info = analyze_mesh(soup_of(shape.mesh));

    write_coloured_ply(dir / "mesh.ply", shape.mesh, label_colours(shape.labels));
    write_seg(dir / "labels.seg", shape.labels);
    write_text_atomically(dir / "info.json", to_json(info).dump(2) + "\n");
    write_config(dir / "shape.toml", shape_config(params), fmt::format("skelseg shape {}", name));

    // The segmentation, with the demo's segmentation options; its level 0 keeps the field
    // (output.grids), so the voxels, the field and the skeleton are computed once.
    SegmentOptions seg_options = options.segment;
    seg_options.output.grids = true;
    SegmentResult segmented = segment_mesh(shape.mesh, seg_options);
    SegmentLevel& top = segmented.levels.front();
    const ForceField& field = *top.field;
    write_field_vdb(dir / "field.vdb", field);
    write_skeleton(dir / "skeleton", top.skeleton, top.geom, {{"shape", name}});
    std::size_t terminals = 0;
    for (int d : top.skeleton.analysis.degree) terminals += d == 1;
    r.skeleton_terminals = terminals;
    r.skeleton_rings = top.skeleton.analysis.rings;
    r.skeleton_components = top.skeleton.analysis.components;
    r.interior_voxels = field.interior_voxels;
    r.charge_voxels = field.charge_voxels;
    r.field_seconds = field.seconds_charges + field.seconds_sum + field.seconds_post;
    top.mask.reset();  // the grids are the demo's own outputs, not the segment folder's
    top.field.reset();
    Config seg(segment_schema());
    segment_keys().write(options.segment, seg);
    write_segmentation(dir / "segment", shape.mesh, segmented, seg, {{"shape", name}});
    r.parts_segmented = segmented.parts;
    r.one_minus_rand = score_segmentation(shape.mesh, segmented.labels, shape.labels).rand_index;

    r.ok = true;
    r.vertices = info.vertices;
    r.faces = info.faces;
    r.parts_expected = shape.part_names.size();
    r.parts_labelled = count_labels(shape.labels);
    r.genus_expected = shape.expected_genus;
    r.genus = info.components.size() == 1 && info.components[0].genus ? *info.components[0].genus : -1;
    r.closed = info.closed;
    r.components = info.components.size();
    r.seconds = seconds_since(t0);
    return r;
}

}  // namespace

DemoResult run_demo(const fs::path& out_dir, const DemoOptions& options) {
    demo_keys().validate(options);
    DemoResult result;
    result.out_dir = out_dir;
    const auto shapes = selected_shapes(options.shapes);
    Config config(demo_schema());
    demo_keys().write(options, config);
    write_config(out_dir / "config.toml", config, "skelseg demo");
    for (const auto& name : shapes) {
        DemoShapeResult r;
        try {
            r = run_shape(name, out_dir / name, options);
        } catch (const std::exception& e) {
            r.shape = name;
            r.ok = false;
            r.error = e.what();
            spdlog::error("demo: shape '{}' failed: {}", name, e.what());
        }
        result.shapes.push_back(r);
    }
    nlohmann::json summary = nlohmann::json::array();
    for (const auto& s : result.shapes)
        summary.push_back({{"shape", s.shape},
                           {"ok", s.ok},
                           {"error", s.error},
                           {"vertices", s.vertices},
                           {"faces", s.faces},
                           {"parts_expected", s.parts_expected},
                           {"parts_labelled", s.parts_labelled},
                           {"genus_expected", s.genus_expected},
                           {"genus", s.genus},
                           {"closed", s.closed},
                           {"components", s.components},
                           {"interior_voxels", s.interior_voxels},
                           {"charge_voxels", s.charge_voxels},
                           {"field_seconds", s.field_seconds},
                           {"skeleton_terminals", s.skeleton_terminals},
                           {"skeleton_rings", s.skeleton_rings},
                           {"skeleton_components", s.skeleton_components},
                           {"parts_segmented", s.parts_segmented},
                           {"one_minus_rand_index", s.one_minus_rand},
                           {"seconds", s.seconds}});
    write_text_atomically(out_dir / "summary.json", nlohmann::json{{"shapes", summary}}.dump(2) + "\n");
    return result;
}

}  // namespace skelseg
