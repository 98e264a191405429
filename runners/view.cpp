#include "runners/view.hpp"

#include "core/atomic_file.hpp"
#include "core/decimate.hpp"
#include "core/errors.hpp"
#include "core/labels.hpp"
#include "core/mesh_io.hpp"
#include "runners/run_support.hpp"
#include "runners/view_assets.hpp"

#include <fmt/format.h>
#include <png.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <vector>

namespace skelseg {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// ---------------------------------------------------------------- small readers

std::string base64(const void* data, std::size_t n) {
    static constexpr char kDigits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    const auto* b = static_cast<const unsigned char*>(data);
    std::string out;
    out.reserve((n + 2) / 3 * 4);
    for (std::size_t i = 0; i < n; i += 3) {
        const unsigned v =
            (unsigned{b[i]} << 16) | (i + 1 < n ? unsigned{b[i + 1]} << 8 : 0u) | (i + 2 < n ? unsigned{b[i + 2]} : 0u);
        out += kDigits[(v >> 18) & 63];
        out += kDigits[(v >> 12) & 63];
        out += i + 1 < n ? kDigits[(v >> 6) & 63] : '=';
        out += i + 2 < n ? kDigits[v & 63] : '=';
    }
    return out;
}

template <class T>
std::string base64(const std::vector<T>& v) {
    return base64(v.data(), v.size() * sizeof(T));
}

// RFC 4180 rows: quoted fields may hold commas, quotes ("") and newlines.
std::vector<std::vector<std::string>> read_csv_rows(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw FileError(fmt::format("cannot read {}", path.string()));
    std::ostringstream whole;
    whole << in.rdbuf();
    const std::string text = whole.str();
    std::vector<std::vector<std::string>> rows(1);
    std::string field;
    bool quoted = false;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (quoted) {
            if (c == '"' && i + 1 < text.size() && text[i + 1] == '"')
                field += '"', ++i;
            else if (c == '"')
                quoted = false;
            else
                field += c;
        } else if (c == '"') {
            quoted = true;
        } else if (c == ',') {
            rows.back().push_back(std::move(field));
            field.clear();
        } else if (c == '\n') {
            rows.back().push_back(std::move(field));
            field.clear();
            rows.emplace_back();
        } else if (c != '\r') {
            field += c;
        }
    }
    if (!field.empty() || !rows.back().empty()) rows.back().push_back(std::move(field));
    if (rows.back().empty()) rows.pop_back();
    return rows;
}

// A CSV file as a header and rows of name → value.
struct Table {
    std::vector<std::string> columns;
    std::vector<std::map<std::string, std::string>> rows;
};

Table read_table(const fs::path& path) {
    auto rows = read_csv_rows(path);
    Table t;
    if (rows.empty()) return t;
    t.columns = rows.front();
    for (std::size_t r = 1; r < rows.size(); ++r) {
        std::map<std::string, std::string> m;
        for (std::size_t c = 0; c < t.columns.size(); ++c) m[t.columns[c]] = c < rows[r].size() ? rows[r][c] : "";
        t.rows.push_back(std::move(m));
    }
    return t;
}

double number(const std::map<std::string, std::string>& row, const std::string& key, double fallback = 0.0) {
    const auto it = row.find(key);
    if (it == row.end() || it->second.empty()) return fallback;
    try {
        return std::stod(it->second);
    } catch (const std::exception&) {
        return fallback;
    }
}

// An OBJ of points and line elements: the points, and each `l` element's point indices.
struct ObjLines {
    std::vector<double> points;  // x y z per point
    std::vector<std::vector<std::size_t>> lines;
};

ObjLines read_obj_lines(const fs::path& path) {
    ObjLines o;
    std::ifstream in(path);
    for (std::string line; std::getline(in, line);) {
        std::istringstream s(line);
        std::string tag;
        s >> tag;
        if (tag == "v") {
            double x = 0, y = 0, z = 0;
            s >> x >> y >> z;
            o.points.insert(o.points.end(), {x, y, z});
        } else if (tag == "l") {
            o.lines.emplace_back();
            for (long i = 0; s >> i;)
                if (i >= 1 && static_cast<std::size_t>(i) <= o.points.size() / 3)
                    o.lines.back().push_back(static_cast<std::size_t>(i - 1));
        }
    }
    return o;
}

// Each polyline of an OBJ as its segments, flattened (x0 y0 z0 x1 y1 z1 ...), rounded for size.
std::vector<float> segments_of(const ObjLines& o) {
    std::vector<float> flat;
    for (const auto& l : o.lines)
        for (std::size_t i = 0; i + 1 < l.size(); ++i)
            for (const std::size_t p : {l[i], l[i + 1]})
                for (int a = 0; a < 3; ++a)
                    flat.push_back(static_cast<float>(o.points[3 * p + static_cast<std::size_t>(a)]));
    return flat;
}

// ---------------------------------------------------------------- one run's data

// A segment output folder: its labels and coloured mesh.
bool is_segment_folder(const fs::path& dir) {
    return fs::exists(dir / "labels.seg") && fs::exists(dir / "segmented.ply");
}

struct RunMesh {
    std::vector<Eigen::Vector3d> points;
    std::vector<std::array<int, 3>> faces;
    Labels labels;                          // empty: no parts (a skeleton folder)
    std::size_t full_faces = 0;             // the mesh's faces before any decimation
    std::map<int, std::size_t> part_faces;  // per label, its faces in the whole mesh
};

// Per label, its faces (label 0 holding all where there are no labels).
std::map<int, std::size_t> count_faces(const Labels& labels, std::size_t faces) {
    std::map<int, std::size_t> count;
    for (int x : labels) ++count[x];
    if (labels.empty()) count[0] = faces;
    return count;
}

// The mesh decimated to about `max_faces` faces, each face keeping its label (full_faces and
// part_faces stay the whole mesh's).
void decimate_for_display(RunMesh& m, std::size_t max_faces) {
    if (max_faces == 0 || m.faces.size() <= max_faces) return;
    TriangleSoup soup;
    soup.points = std::move(m.points);
    soup.triangles = std::move(m.faces);
    const Mesh mesh = build_mesh(soup);  // one face per soup face, in order
    const Labels labels = m.labels.empty() ? Labels(soup.triangles.size(), 0) : m.labels;
    LabelledMesh coarse = decimate_labelled(mesh.tri, labels, max_faces);
    TriangleSoup shown = soup_of(coarse.mesh);
    m.points = std::move(shown.points);
    m.faces = std::move(shown.triangles);
    if (!m.labels.empty()) m.labels = std::move(coarse.labels);
}

std::optional<RunMesh> run_mesh(const fs::path& dir, ViewFolder kind, const ViewOptions& options) {
    fs::path mesh_path;
    if (kind == ViewFolder::Segment) {
        mesh_path = dir / "segmented.ply";
    } else {
        const json report = read_json(dir / "report.json");
        if (!report.contains("mesh") || !report["mesh"].is_string()) return std::nullopt;
        mesh_path = report["mesh"].get<std::string>();
        if (!fs::exists(mesh_path)) return std::nullopt;
    }
    TriangleSoup soup = read_soup(mesh_path);
    RunMesh m{std::move(soup.points), std::move(soup.triangles), {}, 0, {}};
    if (kind == ViewFolder::Segment) m.labels = read_seg(dir / "labels.seg", m.faces.size());
    m.full_faces = m.faces.size();
    m.part_faces = count_faces(m.labels, m.faces.size());
    decimate_for_display(m, options.max_faces);
    return m;
}

// Cutting points: where, what became of them, and the profile they were found on.
json cuts_json(const fs::path& dir) {
    json cuts = json::array();
    if (!fs::exists(dir / "cutting_points.csv")) return cuts;
    for (const auto& r : read_table(dir / "cutting_points.csv").rows)
        cuts.push_back({{"level", static_cast<int>(number(r, "level"))},
                        {"run", static_cast<int>(number(r, "run", -1))},
                        {"profile", static_cast<int>(number(r, "profile"))},
                        {"sample", static_cast<int>(number(r, "sample"))},
                        {"kind", r.at("kind")},
                        {"position", {number(r, "x"), number(r, "y"), number(r, "z")}},
                        {"accepted", number(r, "accepted") != 0.0},
                        {"label", static_cast<int>(number(r, "label", -1))},
                        {"reason", r.count("reason") ? r.at("reason") : ""}});
    return cuts;
}

json profiles_json(const fs::path& dir) {
    json out = json::array();
    if (!fs::exists(dir / "profiles.csv")) return out;
    std::map<std::pair<int, int>, std::size_t> index;  // (run, profile) → entry
    for (const auto& r : read_table(dir / "profiles.csv").rows) {
        const std::pair key{static_cast<int>(number(r, "run", -1)), static_cast<int>(number(r, "profile"))};
        auto it = index.find(key);
        if (it == index.end()) {
            it = index.emplace(key, out.size()).first;
            out.push_back({{"run", key.first},
                           {"profile", key.second},
                           {"level", static_cast<int>(number(r, "level"))},
                           {"branch", static_cast<int>(number(r, "branch"))},
                           {"samples", json::array()},
                           {"g", json::array()}});
        }
        json& p = out[it->second];
        for (const char* a : {"x", "y", "z"}) p["samples"].push_back(static_cast<float>(number(r, a)));
        p["g"].push_back(static_cast<float>(number(r, "g")));
    }
    return out;
}

json skeleton_json(const fs::path& dir) {
    const ObjLines o = read_obj_lines(dir / "skeleton.obj");
    if (o.points.empty()) return nullptr;
    std::vector<int> degree(o.points.size() / 3, 0);
    json edges = json::array();
    for (const auto& l : o.lines)
        for (std::size_t i = 0; i + 1 < l.size(); ++i) {
            edges.push_back({l[i], l[i + 1]});
            ++degree[l[i]];
            ++degree[l[i + 1]];
        }
    json nodes = json::array();
    for (std::size_t p = 0; p < degree.size(); ++p)
        if (degree[p] == 1 || degree[p] >= 3)
            nodes.push_back({{"type", degree[p] == 1 ? "terminal" : "branch"},
                             {"position", {o.points[3 * p], o.points[3 * p + 1], o.points[3 * p + 2]}}});
    json critical = json::array();
    if (fs::exists(dir / "critical_points.csv"))
        for (const auto& r : read_table(dir / "critical_points.csv").rows)
            critical.push_back(
                {{"type", r.at("type")}, {"position", {number(r, "x"), number(r, "y"), number(r, "z")}}});
    std::vector<float> pts(o.points.begin(), o.points.end());
    return {{"points", pts}, {"edges", edges}, {"nodes", nodes}, {"critical", critical}};
}

// The box of the mesh and the skeleton's points.
std::pair<Eigen::Vector3d, Eigen::Vector3d> bounds_of(const std::optional<RunMesh>& mesh, const json& skeleton) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    if (mesh)
        for (const auto& p : mesh->points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    if (!skeleton.is_null()) {
        const auto& s = skeleton["points"];
        for (std::size_t i = 0; i + 2 < s.size(); i += 3) {
            const Eigen::Vector3d p(s[i].get<double>(), s[i + 1].get<double>(), s[i + 2].get<double>());
            lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
        }
    }
    return {lo, hi};
}

// The mesh quantised to uint16 per axis of the box [lo, hi], faces as uint32, labels as uint16
// (base64), whether it is shown decimated; and its parts (label, faces in the whole mesh, colour).
std::pair<json, json> mesh_json(const RunMesh& mesh, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    const Eigen::Vector3d extent = (hi - lo).cwiseMax(Eigen::Vector3d::Constant(1e-300));
    std::vector<std::uint16_t> q;
    q.reserve(mesh.points.size() * 3);
    for (const auto& p : mesh.points)
        for (int a = 0; a < 3; ++a)
            q.push_back(static_cast<std::uint16_t>(std::lround((p[a] - lo[a]) / extent[a] * 65535.0)));
    std::vector<std::uint32_t> f;
    f.reserve(mesh.faces.size() * 3);
    for (const auto& t : mesh.faces)
        for (int c : t) f.push_back(static_cast<std::uint32_t>(c));
    json m = {{"positions", base64(q)}, {"faces", base64(f)}, {"labels", nullptr}};
    // Shown decimated: the faces shown and the whole mesh's.
    m["decimated"] = mesh.faces.size() < mesh.full_faces
                         ? json{{"shown", mesh.faces.size()}, {"faces", mesh.full_faces}}
                         : json(nullptr);
    if (!mesh.labels.empty()) {
        const std::vector<std::uint16_t> l(mesh.labels.begin(), mesh.labels.end());
        m["labels"] = base64(l);
    }
    json parts = json::array();
    for (const auto& [label, n] : mesh.part_faces) {
        const auto c = mesh.labels.empty() ? std::array<unsigned char, 3>{190, 190, 185} : label_colour(label);
        parts.push_back({{"label", label}, {"faces", n}, {"color", {c[0], c[1], c[2]}}});
    }
    return {m, parts};
}

// The page's data: title, box, mesh and parts, skeleton, cuts, profiles, boundaries and zones;
// `mesh` is the folder's run_mesh.
json run_data(const fs::path& dir, ViewFolder kind, const std::optional<RunMesh>& mesh) {
    json d;
    d["title"] = fmt::format("skelseg {}: {}", kind == ViewFolder::Segment ? "segment" : "skeleton",
                             fs::absolute(dir).lexically_normal().filename().string());
    d["skeleton"] = skeleton_json(kind == ViewFolder::Segment ? dir / "skeleton" : dir);
    const auto [lo, hi] = bounds_of(mesh, d["skeleton"]);
    if (!lo.allFinite()) throw InputError(fmt::format("{}: nothing to view (no mesh and no skeleton)", dir.string()));
    d["bounds"] = {{"min", {lo.x(), lo.y(), lo.z()}}, {"max", {hi.x(), hi.y(), hi.z()}}};
    d["mesh"] = nullptr;
    d["parts"] = json::array();
    if (mesh) std::tie(d["mesh"], d["parts"]) = mesh_json(*mesh, lo, hi);
    d["cuts"] = cuts_json(dir);
    d["profiles"] = profiles_json(dir);
    auto lines = [&](const char* name) {
        return fs::exists(dir / name) ? segments_of(read_obj_lines(dir / name)) : std::vector<float>{};
    };
    d["boundaries"] = lines("boundaries.obj");
    d["zones"] = lines("zones.obj");
    return d;
}

// ---------------------------------------------------------------- pages

// Text safe inside a <script> element: no "</" that could close it (valid in JS and JSON).
std::string script_safe(std::string_view s) {
    std::string out;
    out.reserve(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
        out += s[i];
        if (s[i] == '<' && i + 1 < s.size() && s[i + 1] == '/') out += '\\';
    }
    return out;
}

// The template with each @NAME@ replaced; the values are not scanned for placeholders.
std::string fill(std::string_view tpl, const std::map<std::string, std::string_view>& values) {
    std::string out;
    std::size_t at = 0;
    while (at < tpl.size()) {
        const std::size_t open = tpl.find('@', at);
        if (open == std::string_view::npos) break;
        const std::size_t close = tpl.find('@', open + 1);
        if (close == std::string_view::npos) break;
        const auto it = values.find(std::string(tpl.substr(open + 1, close - open - 1)));
        if (it == values.end()) {
            out += tpl.substr(at, close - at);
            at = close;
            continue;
        }
        out += tpl.substr(at, open - at);
        out += it->second;
        at = close + 1;
    }
    out += tpl.substr(at);
    return out;
}

// A run's page: the template with its data and the scripts inlined (made script-safe once).
std::string run_page(const json& data) {
    static const std::string three = script_safe(assets::kThreeJs), orbit = script_safe(assets::kOrbitJs),
                             viewer = script_safe(assets::kViewerJs);
    const std::string payload = script_safe(data.dump());
    return fill(assets::kRunHtml, {{"DATA", payload}, {"THREE", three}, {"ORBIT", orbit}, {"VIEWER", viewer}});
}

// ---------------------------------------------------------------- thumbnails

// An RGB image, row by row.
struct Image {
    int size = 0;
    std::vector<unsigned char> rgb;
};

// The mesh's vertices in screen coordinates (x right, y down, z towards the viewer), fitted to a
// square of `size` pixels, seen from the viewer's first camera direction.
std::vector<Eigen::Vector3d> screen_points(const RunMesh& m, int size, Eigen::Matrix3d& frame) {
    const Eigen::Vector3d view = Eigen::Vector3d(0.35, 0.25, 1.0).normalized();
    const Eigen::Vector3d right = Eigen::Vector3d::UnitY().cross(view).normalized(), up = view.cross(right);
    frame << right.transpose(), up.transpose(), view.transpose();
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    std::vector<Eigen::Vector3d> s(m.points.size());
    for (std::size_t i = 0; i < m.points.size(); ++i) {
        s[i] = frame * m.points[i];
        lo = lo.cwiseMin(s[i]), hi = hi.cwiseMax(s[i]);
    }
    const double scale = (size - 8) / std::max({hi.x() - lo.x(), hi.y() - lo.y(), 1e-300});
    const Eigen::Vector2d off((size - (hi.x() - lo.x()) * scale) / 2, (size - (hi.y() - lo.y()) * scale) / 2);
    for (auto& p : s) p = {off.x() + (p.x() - lo.x()) * scale, size - (off.y() + (p.y() - lo.y()) * scale), p.z()};
    return s;
}

// Fills triangle (a, b, c) of one colour into the image where it is nearest (z-buffer).
void fill_triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                   const std::array<unsigned char, 3>& colour, Image& img, std::vector<double>& depth) {
    const double area = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
    if (area == 0.0) return;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x(), b.x(), c.x()})))),
              x1 = std::min(img.size - 1, static_cast<int>(std::ceil(std::max({a.x(), b.x(), c.x()})))),
              y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y(), b.y(), c.y()})))),
              y1 = std::min(img.size - 1, static_cast<int>(std::ceil(std::max({a.y(), b.y(), c.y()}))));
    for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
            const double px = x + 0.5, py = y + 0.5;
            const double u = ((b.x() - px) * (c.y() - py) - (b.y() - py) * (c.x() - px)) / area;
            const double v = ((c.x() - px) * (a.y() - py) - (c.y() - py) * (a.x() - px)) / area;
            const double w = 1.0 - u - v;
            if (u < 0 || v < 0 || w < 0) continue;
            const double z = u * a.z() + v * b.z() + w * c.z();
            const std::size_t i =
                static_cast<std::size_t>(y) * static_cast<std::size_t>(img.size) + static_cast<std::size_t>(x);
            if (z <= depth[i]) continue;
            depth[i] = z;
            std::copy(colour.begin(), colour.end(), img.rgb.begin() + static_cast<std::ptrdiff_t>(3 * i));
        }
}

// The mesh coloured by part, flat shaded, on a light background.
Image render(const RunMesh& m, int size) {
    Eigen::Matrix3d frame;
    const std::vector<Eigen::Vector3d> s = screen_points(m, size, frame);
    const auto n = static_cast<std::size_t>(size) * static_cast<std::size_t>(size);
    Image img{size, std::vector<unsigned char>(3 * n, 244)};
    std::vector<double> depth(n, -std::numeric_limits<double>::infinity());
    const Eigen::Vector3d light = Eigen::Vector3d(0.3, 0.6, 1.0).normalized();
    for (std::size_t f = 0; f < m.faces.size(); ++f) {
        const auto& t = m.faces[f];
        const auto at = [&](int k) { return static_cast<std::size_t>(t[static_cast<std::size_t>(k)]); };
        const Eigen::Vector3d normal =
            frame * (m.points[at(1)] - m.points[at(0)]).cross(m.points[at(2)] - m.points[at(0)]);
        if (normal.norm() == 0.0) continue;
        const double shade = 0.45 + 0.55 * std::abs(normal.normalized().dot(light));
        auto colour = m.labels.empty() ? std::array<unsigned char, 3>{190, 190, 185} : label_colour(m.labels[f]);
        for (auto& ch : colour) ch = static_cast<unsigned char>(ch * shade);
        fill_triangle(s[at(0)], s[at(1)], s[at(2)], colour, img, depth);
    }
    return img;
}

// The image as PNG bytes (libpng, in memory).
std::string encode_png(const Image& img) {
    std::string png;
    png_structp w = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = w ? png_create_info_struct(w) : nullptr;
    if (!w || !info) throw std::runtime_error("libpng: cannot create a writer");
    std::vector<png_bytep> rows(static_cast<std::size_t>(img.size));  // before setjmp: nothing is skipped
    for (std::size_t y = 0; y < rows.size(); ++y)
        rows[y] = const_cast<png_bytep>(img.rgb.data() + 3 * y * static_cast<std::size_t>(img.size));
    if (setjmp(png_jmpbuf(w))) {  // NOLINT(cert-err52-cpp): libpng reports errors by longjmp
        png_destroy_write_struct(&w, &info);
        throw std::runtime_error("libpng: the thumbnail could not be encoded");
    }
    png_set_write_fn(
        w, &png,
        [](png_structp p, png_bytep data, png_size_t len) {
            static_cast<std::string*>(png_get_io_ptr(p))->append(reinterpret_cast<const char*>(data), len);
        },
        nullptr);
    png_set_IHDR(w, info, static_cast<png_uint_32>(img.size), static_cast<png_uint_32>(img.size), 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_rows(w, info, rows.data());
    png_write_png(w, info, PNG_TRANSFORM_IDENTITY, nullptr);
    png_destroy_write_struct(&w, &info);
    return png;
}

// A software rendering of the mesh coloured by part, as a PNG data URI.
std::string thumbnail(const RunMesh& m, int size = 192) {
    const std::string png = encode_png(render(m, size));
    return "data:image/png;base64," + base64(png.data(), png.size());
}

// ---------------------------------------------------------------- experiment and sweep indexes

fs::path write_index(const fs::path& dir, ViewFolder kind, const fs::path& out, const ViewOptions& options) {
    const Table t = read_table(dir / (kind == ViewFolder::Experiment ? "summary.csv" : "sweep.csv"));
    json rows = json::array();
    for (const auto& r : t.rows) {
        const std::string name = r.count("name") ? r.at("name") : "";
        const fs::path run_dir =
            kind == ViewFolder::Experiment ? dir / "runs" / name : dir / r.at("setting") / "runs" / name;
        json row = {{"name", name}, {"values", r}, {"view", nullptr}, {"thumbnail", nullptr}};
        if (!name.empty() && is_segment_folder(run_dir)) {
            try {
                // The mesh read once, for the run's page and its thumbnail.
                const std::optional<RunMesh> mesh = run_mesh(run_dir, ViewFolder::Segment, options);
                const fs::path page = run_dir / "view.html";
                write_text_atomically(page, run_page(run_data(run_dir, ViewFolder::Segment, mesh)));
                row["view"] = fs::relative(page, fs::absolute(out).parent_path()).generic_string();
                row["thumbnail"] = thumbnail(*mesh);
            } catch (const InputError& e) {
                row["values"]["error"] = e.what();  // an unreadable run stays in the table, without a view
            }
        }
        rows.push_back(std::move(row));
    }
    const std::string title = fmt::format("skelseg {}: {}", kind == ViewFolder::Experiment ? "experiment" : "sweep",
                                          fs::absolute(dir).lexically_normal().filename().string());
    const json data = {{"title", title}, {"columns", t.columns}, {"rows", rows}};
    const std::string payload = script_safe(data.dump()), script = script_safe(assets::kIndexJs);
    write_text_atomically(out, fill(assets::kIndexHtml, {{"DATA", payload}, {"INDEX", script}}));
    return out;
}

}  // namespace

ViewFolder view_folder_kind(const fs::path& dir) {
    if (!fs::is_directory(dir)) throw InputError(fmt::format("{}: not a folder", dir.string()));
    if (is_segment_folder(dir)) return ViewFolder::Segment;
    if (fs::exists(dir / "skeleton.obj")) return ViewFolder::Skeleton;
    if (fs::exists(dir / "summary.csv") && fs::is_directory(dir / "runs")) return ViewFolder::Experiment;
    if (fs::exists(dir / "sweep.csv")) return ViewFolder::Sweep;
    throw InputError(
        fmt::format("{}: not a segment, skeleton, experiment or sweep output folder (no labels.seg + segmented.ply, "
                    "skeleton.obj, summary.csv + runs/ or sweep.csv)",
                    dir.string()));
}

std::string run_view_html(const fs::path& dir, const ViewOptions& options) {
    const ViewFolder kind = view_folder_kind(dir);
    if (kind != ViewFolder::Segment && kind != ViewFolder::Skeleton)
        throw InputError(fmt::format("{}: not a run folder", dir.string()));
    return run_page(run_data(dir, kind, run_mesh(dir, kind, options)));
}

fs::path write_view(const fs::path& dir, const std::optional<fs::path>& out, const ViewOptions& options) {
    const ViewFolder kind = view_folder_kind(dir);
    if (kind == ViewFolder::Experiment || kind == ViewFolder::Sweep)
        return write_index(dir, kind, out ? *out : dir / "index.html", options);
    fs::path page = out ? *out : dir / "view.html";
    write_text_atomically(page, run_view_html(dir, options));
    return page;
}

}  // namespace skelseg
