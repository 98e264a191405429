// The outputs of a segmentation: report.json and the files write_segmentation writes.
#include "pipeline/segment.hpp"

#include "core/atomic_file.hpp"
#include "core/clock.hpp"
#include "core/mesh_info.hpp"
#include "core/mesh_io.hpp"
#include "core/program_id.hpp"
#include "voxel/field.hpp"
#include "voxel/voxelize.hpp"

#include <fmt/format.h>

#include <map>
#include <sstream>

namespace skelseg {
namespace {

// `closed`: per line, whether it is a loop (its last point joined to its first); empty: none is.
void write_obj_lines(const std::filesystem::path& path, const std::vector<std::vector<Eigen::Vector3d>>& lines,
                     const std::vector<bool>& closed, const std::string& header) {
    std::ostringstream o;
    o << "# " << header << "\n";
    std::size_t base = 1;
    for (std::size_t k = 0; k < lines.size(); ++k) {
        const auto& l = lines[k];
        for (const auto& p : l) o << fmt::format("v {:.9g} {:.9g} {:.9g}\n", p.x(), p.y(), p.z());
        if (l.size() >= 2) {
            o << "l";
            for (std::size_t i = 0; i < l.size(); ++i) o << ' ' << base + i;
            if (k < closed.size() && closed[k]) o << ' ' << base;
            o << "\n";
        }
        base += l.size();
    }
    write_text_atomically(path, o.str());
}

}  // namespace

nlohmann::json segmentation_report(const TriMesh& mesh, const SegmentResult& r, const Config& config) {
    using nlohmann::json;
    json parts = json::array();
    {
        std::vector<double> area(r.parts, 0.0);
        std::vector<std::size_t> faces(r.parts, 0);
        for (const auto f : mesh.faces()) {
            auto it = mesh.cfv_iter(f);
            const auto a = mesh.point(*it), b = mesh.point(*++it), c = mesh.point(*++it);
            const auto l = static_cast<std::size_t>(r.labels[static_cast<std::size_t>(f.idx())]);
            area[l] += 0.5 * OpenMesh::cross(b - a, c - a).norm();
            ++faces[l];
        }
        for (std::size_t l = 0; l < r.parts; ++l) {
            parts.push_back({{"label", l}, {"faces", faces[l]}, {"area", area[l]}});
            if (l < r.paths.size()) parts.back()["path"] = r.paths[l];
        }
    }
    json cuts = json::array();
    std::size_t accepted = 0;
    for (const auto& c : r.cuts) {
        accepted += c.accepted;
        const bool on_profile = c.kind != CutKind::Sheet;
        json j = {{"level", c.level},
                  {"run", c.run},
                  {"profile", on_profile ? json(c.profile) : json()},
                  {"sample", on_profile ? json(c.sample) : json()},
                  {"kind", to_string(c.kind)},
                  {"position", {c.position.x(), c.position.y(), c.position.z()}},
                  {"accepted", c.accepted},
                  {"part_area", c.part_area},
                  {"cut_length", c.cut_length},
                  {"strength", c.strength},
                  {"protrusion", c.protrusion}};
        if (!c.accepted) j["reason"] = c.reason;
        if (!c.paired_with.empty()) j["paired_with"] = c.paired_with;
        cuts.push_back(j);
    }
    json levels = json::array();
    double sv = 0, sf = 0, ss = 0, sw = 0, sb = 0, sg = 0, sh = 0;
    for (const auto& l : r.levels) {
        const auto& a = l.skeleton.analysis;
        levels.push_back({{"level", l.level},
                          {"parent_label", l.parent_label},
                          {"grid", {l.geom.dims[0], l.geom.dims[1], l.geom.dims[2]}},
                          {"voxel_size", l.geom.voxel_size},
                          {"skeleton_points", l.skeleton.graph.points.size()},
                          {"branches", a.branches.size()},
                          {"rings", a.rings},
                          {"components", a.components},
                          {"swept_branches", l.profiles.size()},
                          {"volume_pieces", l.volume_pieces},
                          {"upstream_cached", l.upstream_cached},
                          {"seconds",
                           {{"voxelize", l.seconds_voxelize},
                            {"field", l.seconds_field},
                            {"skeleton", l.seconds_skeleton},
                            {"sweep", l.seconds_sweep},
                            {"boundary", l.seconds_boundary},
                            {"graph", l.seconds_graph},
                            {"sheet", l.seconds_sheet}}},
                          {"topology", topology_json(l.skeleton)}});
        sv += l.seconds_voxelize;
        sf += l.seconds_field;
        ss += l.seconds_skeleton;
        sw += l.seconds_sweep;
        sb += l.seconds_boundary;
        sg += l.seconds_graph;
        sh += l.seconds_sheet;
    }
    // The object's topology at the first level: the voxel genus per component, the skeleton's
    // rings beside it, and the mesh's own genus per closed component (null where undefined).
    json topology = topology_json(r.levels.front().skeleton);
    {
        json mesh_genus = json::array();
        for (const auto& g : component_genus(mesh)) mesh_genus.push_back(g ? json(*g) : json(nullptr));
        topology["mesh_genus"] = mesh_genus;
    }
    json wall = json::array();
    for (const auto& [phase, seconds] : r.wall) {
        json p = json::object();
        p["phase"] = phase;
        p["seconds"] = seconds;
        wall.push_back(std::move(p));
    }
    json out = {{"faces", mesh.n_faces()},
                {"parts", r.parts},
                {"part_list", parts},
                {"topology", topology},
                {"cutting_points", r.cuts.size()},
                {"cuts_accepted", accepted},
                {"cuts", cuts},
                {"levels", levels},
                {"parameters", config.to_json()},
                {"program", program_id()},
                {"seconds",
                 {{"voxelize", sv},
                  {"field", sf},
                  {"skeleton", ss},
                  {"sweep", sw},
                  {"boundary", sb},
                  {"graph", sg},
                  {"sheet", sh},
                  {"grid", r.grid.seconds},
                  {"prepare", r.seconds_prepare},
                  {"total", r.seconds_total},
                  {"wall", wall}}},
                {"peak_rss_kb", r.peak_rss_kb},
                {"grid",
                 {{"resolution", r.grid.resolution},
                  {"median_medial_radius", r.grid.median_radius},
                  {"finer", r.grid.finer},
                  {"ring_refinements", r.grid.ring_refinements}}}};
    if (!r.part_failures.empty()) {
        json failures = json::array();
        for (const auto& f : r.part_failures)
            failures.push_back({{"level", f.level}, {"parent_label", f.parent_label}, {"error", f.error}});
        out["part_failures"] = failures;
    }
    if (r.crease_regions > 0) out["crease"] = {{"regions", r.crease_regions}, {"parts", r.crease_parts}};
    if (r.parts_requested > 0)
        out["part_count"] = {
            {"requested", r.parts_requested}, {"salience_relaxed", r.salience_relaxed}, {"merged", r.parts_merged}};
    return out;
}

namespace {

// cutting_points.csv, and the accepted cuts' boundary loops and the tried cuts' zone outlines.
std::string cutting_points_csv(const TriMesh& mesh, const SegmentResult& r,
                               std::vector<std::vector<Eigen::Vector3d>>& loops, std::vector<bool>& loop_closed,
                               std::vector<std::vector<Eigen::Vector3d>>& zones) {
    auto vpos = [&](int v) {
        const auto& p = mesh.point(mesh.vertex_handle(static_cast<unsigned>(v)));
        return Eigen::Vector3d(p[0], p[1], p[2]);
    };
    std::string cp =
        "level,profile,sample,kind,x,y,z,nx,ny,nz,accepted,label,part_area,cut_length,protrusion,strength,reason,"
        "run\n";
    for (const auto& c : r.cuts) {
        cp += fmt::format(
            "{},{},{},{},{:.9g},{:.9g},{:.9g},{:.6f},{:.6f},{:.6f},{},{},{:.9g},{:.9g},{:.6g},{:.6g},\"{}\",{}\n",
            c.level, c.kind == CutKind::Sheet ? std::string() : std::to_string(c.profile),
            c.kind == CutKind::Sheet ? std::string() : std::to_string(c.sample), to_string(c.kind), c.position.x(),
            c.position.y(), c.position.z(), c.to_part.x(), c.to_part.y(), c.to_part.z(), c.accepted ? 1 : 0, c.label,
            c.part_area, c.cut_length, c.protrusion, c.strength, c.reason, c.run);
        for (std::size_t k = 0; k < c.loops.size(); ++k) {
            loops.emplace_back();
            for (int v : c.loops[k]) loops.back().push_back(vpos(v));
            loop_closed.push_back(k >= c.loop_open.size() || !c.loop_open[k]);
        }
        for (const auto& e : c.zone_outline) zones.push_back({vpos(e[0]), vpos(e[1])});
    }
    return cp;
}

// zones.json: every cut's zone, half width, loops and feature contours.
nlohmann::json zones_json(const SegmentResult& r) {
    static const char* const state_name[] = {"dropped", "kept", "used"};
    nlohmann::json cuts = nlohmann::json::array();
    for (std::size_t i = 0; i < r.cuts.size(); ++i) {
        const CutRecord& c = r.cuts[i];
        nlohmann::json contours = nlohmann::json::array();
        for (std::size_t k = 0; k < c.contours.size(); ++k)
            contours.push_back({{"state", state_name[c.contour_state[k]]}, {"vertices", c.contours[k]}});
        cuts.push_back({{"row", i},
                        {"level", c.level},
                        {"accepted", c.accepted},
                        {"half_width", c.zone_half_width},
                        {"zone_faces", c.zone_faces},
                        {"loops", c.loops},
                        {"loop_open", c.loop_open},
                        {"contours", std::move(contours)}});
    }
    return {{"about",
             "every cut: row of cutting_points.csv, zone faces (segmented.ply's order), half width d "
             "(world), the boundary's vertex loops (accepted cuts; loop_open: 1 for a path ending on the part's "
             "border), feature contours (vertex sets) "
             "used by the boundary, kept by the angle test or dropped"},
            {"cuts", std::move(cuts)}};
}

// profiles.csv: every sample of every swept branch of every level.
std::string profiles_csv(const SegmentResult& r) {
    std::string pr =
        "level,profile,branch,sample,graph_point,x,y,z,nx,ny,nz,area,ahead,g,stride,swept,candidate,kept,run\n";
    for (std::size_t run = 0; run < r.levels.size(); ++run) {
        const SegmentLevel& l = r.levels[run];
        for (std::size_t p = 0; p < l.profiles.size(); ++p) {
            const auto& prof = l.profiles[p];
            std::map<std::size_t, const CuttingPoint*> cand;
            for (const auto& c : prof.candidates) cand[c.sample] = &c;
            for (std::size_t s = 0; s < prof.samples.size(); ++s) {
                const Eigen::Vector3d w = l.geom.world(prof.samples[s]);
                const auto it = cand.find(s);
                const Eigen::Vector3d& t = prof.tangents[s];
                const bool is_candidate = it != cand.end();
                pr += fmt::format(
                    "{},{},{},{},{},{:.9g},{:.9g},{:.9g},{:.6f},{:.6f},{:.6f},{:.6g},{:.6g},{:.6g},{},{},{},{},{}\n",
                    l.level, p, prof.branch, s, prof.graph_point[s], w.x(), w.y(), w.z(), t.x(), t.y(), t.z(),
                    prof.area[s], prof.ahead[s], prof.g[s], prof.stride[s], int(prof.swept[s]),
                    is_candidate ? to_string(it->second->kind) : "", is_candidate ? (it->second->kept ? "1" : "0") : "",
                    run);
            }
        }
    }
    return pr;
}

}  // namespace

nlohmann::json write_segmentation(const std::filesystem::path& dir, const TriMesh& mesh, const SegmentResult& r,
                                  const Config& config, const nlohmann::json& extra) {
    const auto t = Clock::now();
    std::filesystem::create_directories(dir);
    write_seg(dir / "labels.seg", r.labels);
    write_coloured_ply(dir / "segmented.ply", mesh, label_colours(r.labels));
    const SegmentLevel& top = r.levels.front();
    write_skeleton(dir / "skeleton", top.skeleton, top.geom, {{"level", 0}});
    if (top.mask) write_mask_vdb(dir / "interior.vdb", *top.mask);
    if (top.field) write_field_vdb(dir / "field.vdb", *top.field);

    std::vector<std::vector<Eigen::Vector3d>> loops, zones;
    std::vector<bool> loop_closed;
    write_text_atomically(dir / "cutting_points.csv", cutting_points_csv(mesh, r, loops, loop_closed, zones));
    write_obj_lines(dir / "boundaries.obj", loops, loop_closed,
                    "skelseg segment: accepted cut boundaries of every level (loops, and open paths that end on a "
                    "part's border)");
    write_obj_lines(dir / "zones.obj", zones, {},
                    "skelseg segment: restricting zone outlines of every tried cut, every level");
    if (segment_options(config).output.zones) write_text_atomically(dir / "zones.json", zones_json(r).dump() + "\n");
    write_text_atomically(dir / "profiles.csv", profiles_csv(r));
    const double seconds_write = seconds_since(t);
    nlohmann::json report = segmentation_report(mesh, r, config);
    report.update(extra);
    // Every second of the run, in order: the command's start, reading, the segmentation's phases,
    // scoring, writing (all but report.json itself, a few kB written last).
    auto phase = [](const char* name, double seconds) {
        nlohmann::json p = nlohmann::json::object();
        p["phase"] = name;
        p["seconds"] = seconds;
        return p;
    };
    auto& sec = report["seconds"];
    sec["wall"].insert(sec["wall"].begin(), phase("read", r.seconds_read));
    if (r.seconds_start > 0) sec["wall"].insert(sec["wall"].begin(), phase("start", r.seconds_start));
    if (r.seconds_score > 0) sec["wall"].push_back(phase("score", r.seconds_score));
    sec["wall"].push_back(phase("write", seconds_write));
    sec["run"] = r.seconds_start + r.seconds_read + r.seconds_total + r.seconds_score + seconds_write;
    write_text_atomically(dir / "report.json", report.dump(2) + "\n");
    return report;
}

}  // namespace skelseg
