#include "core/mesh_io.hpp"

#include "core/atomic_file.hpp"
#include "core/errors.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <string_view>
#include <unordered_map>

namespace skelseg {
namespace fs = std::filesystem;
// Binary PLY and STL are written, and STL read, in the machine's byte order, which must be
// theirs (little-endian); binary PLY of either order is read.
static_assert(std::endian::native == std::endian::little, "skelseg assumes a little-endian machine");
namespace {

std::string read_file(const fs::path& path) {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw FileError(fmt::format("mesh file '{}' does not exist", path.string()));
    if (fs::is_directory(path, ec)) throw FileError(fmt::format("'{}' is a folder, not a mesh file", path.string()));
    std::ifstream in(path, std::ios::binary);
    if (!in) throw FileError(fmt::format("cannot open mesh file '{}'", path.string()));
    // Read in one piece into a string of the file's size (no stream buffer copied twice).
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    in.seekg(0, std::ios::beg);
    if (size < 0) throw FileError(fmt::format("cannot read mesh file '{}'", path.string()));
    std::string text(static_cast<std::size_t>(size), '\0');
    if (!in.read(text.data(), size)) throw FileError(fmt::format("cannot read mesh file '{}'", path.string()));
    return text;
}

// Line-oriented reading of text formats, with the line number kept for messages.
// Whitespace as the C locale has it, inline (std::isspace is a call through the locale).
constexpr bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

class Lines {
public:
    explicit Lines(std::string_view text) : text_(text) {}
    //! Next line with comments ('#' on) removed and blanks skipped; nullopt at the end.
    std::optional<std::string_view> next() {
        while (pos_ < text_.size()) {
            std::size_t end = text_.find('\n', pos_);
            if (end == std::string_view::npos) end = text_.size();
            std::string_view line = text_.substr(pos_, end - pos_);
            pos_ = end + 1;
            ++number_;
            if (auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
            while (!line.empty() && is_space(line.back())) line.remove_suffix(1);
            while (!line.empty() && is_space(line.front())) line.remove_prefix(1);
            if (!line.empty()) return line;
        }
        return std::nullopt;
    }
    std::size_t number() const { return number_; }
    std::size_t offset() const { return pos_; }

private:
    std::string_view text_;
    std::size_t pos_ = 0;
    std::size_t number_ = 0;
};

// The line's whitespace-separated tokens into `out` (cleared first; a reused buffer).
void split(std::string_view line, std::vector<std::string_view>& out) {
    out.clear();
    std::size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && is_space(line[i])) ++i;
        std::size_t j = i;
        while (j < line.size() && !is_space(line[j])) ++j;
        if (j > i) out.push_back(line.substr(i, j - i));
        i = j;
    }
}

std::vector<std::string_view> split(std::string_view line) {
    std::vector<std::string_view> out;
    split(line, out);
    return out;
}

template <class T>
std::optional<T> parse_number(std::string_view s) {
    T value{};
    const char* first = s.data();
    if (!s.empty() && s.front() == '+') ++first;
    auto [ptr, ec] = std::from_chars(first, s.data() + s.size(), value);
    if (ec != std::errc() || ptr != s.data() + s.size()) return std::nullopt;
    return value;
}

struct Context {
    const fs::path& path;
    [[noreturn]] void fail(const std::string& what) const {
        throw MeshError(fmt::format("{}: {}", path.string(), what));
    }
    [[noreturn]] void fail_at(std::size_t line, const std::string& what) const {
        throw MeshError(fmt::format("{}:{}: {}", path.string(), line, what));
    }
};

Eigen::Vector3d checked_point(const Context& ctx, double x, double y, double z, std::size_t index) {
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
        ctx.fail(fmt::format("vertex {} has a non-finite coordinate ({}, {}, {})", index, x, y, z));
    return {x, y, z};
}

// Fans a polygon into triangles, in corner order, appending to the soup.
void add_polygon(TriangleSoup& soup, const std::vector<int>& corners) {
    const std::size_t face = soup.faces_in_file++;
    if (corners.size() > 3) ++soup.polygons_triangulated;
    for (std::size_t i = 1; i + 1 < corners.size(); ++i) {
        soup.triangles.push_back({corners[0], corners[i], corners[i + 1]});
        soup.source_face.push_back(face);
    }
}

void check_face(const Context& ctx, const std::vector<int>& corners, std::size_t n_points, std::size_t face,
                std::optional<std::size_t> line) {
    auto fail = [&](const std::string& msg) {
        if (line) ctx.fail_at(*line, msg);
        ctx.fail(msg);
    };
    if (corners.size() < 3) fail(fmt::format("face {} has {} corners (at least 3 needed)", face, corners.size()));
    for (int v : corners)
        if (v < 0 || static_cast<std::size_t>(v) >= n_points)
            fail(fmt::format("face {} refers to vertex {}, but there are {} vertices", face, v, n_points));
}

// Parses three coordinates from tokens[first..first+2]; what() names the entity in messages (made
// only for a message: formatting it per vertex cost a third of a large file's parse).
template <class What>
std::array<double, 3> parse_coordinates(const Context& ctx, const std::vector<std::string_view>& t, std::size_t first,
                                        std::size_t line, const What& what) {
    if (t.size() < first + 3) ctx.fail_at(line, fmt::format("{} has fewer than 3 coordinates", what()));
    std::array<double, 3> c{};
    for (std::size_t k = 0; k < 3; ++k) {
        auto value = parse_number<double>(t[first + k]);
        if (!value) ctx.fail_at(line, fmt::format("{}: '{}' is not a number", what(), t[first + k]));
        c[k] = *value;
    }
    return c;
}

// ---------------------------------------------------------------------------------------- OFF
struct OffCounts {
    std::size_t vertices = 0;
    std::size_t faces = 0;
};

// The magic line and the vertex and face counts (on the magic line or the next one).
OffCounts read_off_header(const Context& ctx, Lines& lines, std::size_t text_size) {
    auto first = lines.next();
    if (!first) ctx.fail("empty file");
    auto tokens = split(*first);
    const std::string_view magic = tokens.front();
    if (magic.size() < 3 || magic.substr(magic.size() - 3) != "OFF")
        ctx.fail_at(lines.number(), fmt::format("not an OFF file (header '{}')", magic));
    if (magic.find('n') != std::string_view::npos || magic.find('4') != std::string_view::npos)
        ctx.fail_at(lines.number(), fmt::format("OFF variant '{}' is not supported", magic));
    tokens.erase(tokens.begin());
    if (tokens.empty()) {
        auto counts = lines.next();
        if (!counts) ctx.fail("file ends before the vertex and face counts");
        tokens = split(*counts);
    }
    if (tokens.size() < 2) ctx.fail_at(lines.number(), "expected vertex and face counts");
    auto nv = parse_number<std::size_t>(tokens[0]);
    auto nf = parse_number<std::size_t>(tokens[1]);
    if (!nv || !nf) ctx.fail_at(lines.number(), "vertex and face counts are not integers");
    if (text_size < *nv * 6 + *nf * 8)  // at least "x y z\n" / "3 a b c\n" per entry
        ctx.fail(fmt::format("file too short for {} vertices and {} faces", *nv, *nf));
    return {*nv, *nf};
}

// One face line, "n v0 ... v(n-1)", into corners; indices beyond int become -1 (rejected later).
void read_off_face(const Context& ctx, const Lines& lines, std::string_view line, std::size_t f, std::size_t n_points,
                   std::vector<std::string_view>& t, std::vector<int>& corners) {
    split(line, t);
    auto n = parse_number<std::size_t>(t.front());
    if (!n) ctx.fail_at(lines.number(), fmt::format("face {}: '{}' is not a corner count", f, t.front()));
    if (t.size() < *n + 1)
        ctx.fail_at(lines.number(), fmt::format("face {} lists {} of its {} corners", f, t.size() - 1, *n));
    corners.clear();
    for (std::size_t k = 0; k < *n; ++k) {
        auto v = parse_number<long long>(t[k + 1]);
        if (!v) ctx.fail_at(lines.number(), fmt::format("face {}: '{}' is not a vertex index", f, t[k + 1]));
        if (*v < 0 || *v > INT32_MAX)
            ctx.fail_at(lines.number(),
                        fmt::format("face {} refers to vertex {}, but there are {} vertices", f, *v, n_points));
        corners.push_back(static_cast<int>(*v));
    }
}

TriangleSoup read_off(const Context& ctx, std::string_view text) {
    Lines lines(text);
    const OffCounts counts = read_off_header(ctx, lines, text.size());
    TriangleSoup soup;
    soup.points.reserve(counts.vertices);
    std::vector<std::string_view> tokens;
    for (std::size_t i = 0; i < counts.vertices; ++i) {
        auto line = lines.next();
        if (!line) ctx.fail(fmt::format("file ends after {} of {} vertices", i, counts.vertices));
        split(*line, tokens);
        const auto c = parse_coordinates(ctx, tokens, 0, lines.number(), [&] { return fmt::format("vertex {}", i); });
        soup.points.push_back(checked_point(ctx, c[0], c[1], c[2], i));
    }
    std::vector<int> corners;
    soup.triangles.reserve(counts.faces);
    for (std::size_t f = 0; f < counts.faces; ++f) {
        auto line = lines.next();
        if (!line) ctx.fail(fmt::format("file ends after {} of {} faces", f, counts.faces));
        read_off_face(ctx, lines, *line, f, soup.points.size(), tokens, corners);
        check_face(ctx, corners, soup.points.size(), f, lines.number());
        add_polygon(soup, corners);
    }
    return soup;
}

// ---------------------------------------------------------------------------------------- OBJ
struct ObjFace {
    std::vector<long long> corners;  // 0-based after resolving negative indices
    std::size_t line;
};

// "f a/b/c d e/f ...": the vertex part of each reference, negative ones relative to the
// vertices read so far.
ObjFace parse_obj_face(const Context& ctx, const std::vector<std::string_view>& t, std::size_t line,
                       std::size_t n_points) {
    ObjFace face{{}, line};
    for (std::size_t k = 1; k < t.size(); ++k) {
        const std::string_view ref = t[k].substr(0, t[k].find('/'));
        auto v = parse_number<long long>(ref);
        if (!v || *v == 0) ctx.fail_at(line, fmt::format("'{}' is not a vertex reference", t[k]));
        face.corners.push_back(*v > 0 ? *v - 1 : static_cast<long long>(n_points) + *v);
    }
    return face;
}

// Faces may refer to vertices defined after them, so they are resolved once all are read.
void add_obj_faces(const Context& ctx, const std::vector<ObjFace>& faces, TriangleSoup& soup) {
    std::vector<int> corners;
    for (std::size_t f = 0; f < faces.size(); ++f) {
        corners.clear();
        for (long long v : faces[f].corners) {
            if (v < 0 || static_cast<std::size_t>(v) >= soup.points.size())
                ctx.fail_at(faces[f].line, fmt::format("face {} refers to vertex {}, but there are {} vertices", f,
                                                       v + 1, soup.points.size()));
            corners.push_back(static_cast<int>(v));
        }
        check_face(ctx, corners, soup.points.size(), f, faces[f].line);
        add_polygon(soup, corners);
    }
}

TriangleSoup read_obj(const Context& ctx, std::string_view text) {
    TriangleSoup soup;
    std::vector<ObjFace> faces;
    Lines lines(text);
    std::vector<std::string_view> t;
    while (auto line = lines.next()) {
        split(*line, t);
        if (t[0] == "v") {
            const auto what = [&] { return fmt::format("vertex {}", soup.points.size()); };
            const auto c = parse_coordinates(ctx, t, 1, lines.number(), what);
            if (!std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2]))
                ctx.fail_at(lines.number(), fmt::format("{} has a non-finite coordinate", what()));
            soup.points.emplace_back(c[0], c[1], c[2]);
        } else if (t[0] == "f") {
            faces.push_back(parse_obj_face(ctx, t, lines.number(), soup.points.size()));
        }
        // vt, vn, g, o, s, usemtl, mtllib, l, p: not geometry we use.
    }
    add_obj_faces(ctx, faces, soup);
    return soup;
}

// ---------------------------------------------------------------------------------------- PLY
enum class PlyType { I8, U8, I16, U16, I32, U32, F32, F64 };

std::optional<PlyType> ply_type(std::string_view s) {
    static const std::map<std::string_view, PlyType> names = {
        {"char", PlyType::I8},   {"int8", PlyType::I8},     {"uchar", PlyType::U8},   {"uint8", PlyType::U8},
        {"short", PlyType::I16}, {"int16", PlyType::I16},   {"ushort", PlyType::U16}, {"uint16", PlyType::U16},
        {"int", PlyType::I32},   {"int32", PlyType::I32},   {"uint", PlyType::U32},   {"uint32", PlyType::U32},
        {"float", PlyType::F32}, {"float32", PlyType::F32}, {"double", PlyType::F64}, {"float64", PlyType::F64}};
    auto it = names.find(s);
    if (it == names.end()) return std::nullopt;
    return it->second;
}

std::size_t ply_size(PlyType t) {
    switch (t) {
        case PlyType::I8:
        case PlyType::U8:
            return 1;
        case PlyType::I16:
        case PlyType::U16:
            return 2;
        case PlyType::I32:
        case PlyType::U32:
        case PlyType::F32:
            return 4;
        case PlyType::F64:
            return 8;
    }
    return 0;
}

struct PlyProperty {
    std::string name;
    PlyType type = PlyType::F32;
    bool is_list = false;
    PlyType count_type = PlyType::U8;
};

struct PlyElement {
    std::string name;
    std::size_t count = 0;
    std::vector<PlyProperty> properties;
};

// Reads values of PLY bodies, text or binary, with bounds checks.
class PlySource {
public:
    PlySource(const Context& ctx, std::string_view body, int format)  // 0 ascii, 1 LE, 2 BE
        : ctx_(ctx), body_(body), format_(format) {}

    double read(PlyType t) {
        if (format_ == 0) {
            std::string_view token = next_token();
            auto v = parse_number<double>(token);
            if (!v) ctx_.fail(fmt::format("'{}' in the PLY body is not a number", token));
            return *v;
        }
        const std::size_t n = ply_size(t);
        if (pos_ + n > body_.size()) ctx_.fail("file ends inside the PLY body (truncated file)");
        unsigned char b[8];
        std::memcpy(b, body_.data() + pos_, n);
        pos_ += n;
        const bool native_le = std::endian::native == std::endian::little;
        if ((format_ == 1) != native_le) std::reverse(b, b + n);
        switch (t) {
            case PlyType::I8: {
                std::int8_t v;
                std::memcpy(&v, b, 1);
                return v;
            }
            case PlyType::U8: {
                std::uint8_t v;
                std::memcpy(&v, b, 1);
                return v;
            }
            case PlyType::I16: {
                std::int16_t v;
                std::memcpy(&v, b, 2);
                return v;
            }
            case PlyType::U16: {
                std::uint16_t v;
                std::memcpy(&v, b, 2);
                return v;
            }
            case PlyType::I32: {
                std::int32_t v;
                std::memcpy(&v, b, 4);
                return v;
            }
            case PlyType::U32: {
                std::uint32_t v;
                std::memcpy(&v, b, 4);
                return v;
            }
            case PlyType::F32: {
                float v;
                std::memcpy(&v, b, 4);
                return v;
            }
            case PlyType::F64: {
                double v;
                std::memcpy(&v, b, 8);
                return v;
            }
        }
        return 0.0;
    }

private:
    std::string_view next_token() {
        while (pos_ < body_.size() && is_space(body_[pos_])) ++pos_;
        if (pos_ >= body_.size()) ctx_.fail("file ends inside the PLY body (truncated file)");
        std::size_t end = pos_;
        while (end < body_.size() && !is_space(body_[end])) ++end;
        std::string_view token = body_.substr(pos_, end - pos_);
        pos_ = end;
        return token;
    }

    const Context& ctx_;
    std::string_view body_;
    int format_;
    std::size_t pos_ = 0;
};

struct PlyHeader {
    int format = -1;  // 0 ascii, 1 little-endian, 2 big-endian
    std::vector<PlyElement> elements;
};

int parse_ply_format(const Context& ctx, const std::vector<std::string_view>& t, std::size_t line) {
    if (t.size() < 2) ctx.fail_at(line, "PLY format line without a format");
    if (t[1] == "ascii") return 0;
    if (t[1] == "binary_little_endian") return 1;
    if (t[1] == "binary_big_endian") return 2;
    ctx.fail_at(line, fmt::format("unknown PLY format '{}'", t[1]));
}

PlyProperty parse_ply_property(const Context& ctx, const std::vector<std::string_view>& t, std::size_t line) {
    if (t.size() >= 5 && t[1] == "list") {
        auto ct = ply_type(t[2]);
        auto it = ply_type(t[3]);
        if (!ct || !it) ctx.fail_at(line, "unknown PLY list property type");
        return {std::string(t[4]), *it, true, *ct};
    }
    if (t.size() < 3) ctx.fail_at(line, "malformed PLY property line");
    auto ty = ply_type(t[1]);
    if (!ty) ctx.fail_at(line, fmt::format("unknown PLY property type '{}'", t[1]));
    return {std::string(t[2]), *ty, false, PlyType::U8};
}

// Header lines contain no '#', so Lines' comment stripping is harmless here; "comment" lines
// are skipped explicitly.
PlyHeader read_ply_header(const Context& ctx, Lines& lines) {
    auto magic = lines.next();
    if (!magic || *magic != "ply") ctx.fail("not a PLY file (no 'ply' magic line)");
    PlyHeader h;
    while (auto line = lines.next()) {
        auto t = split(*line);
        if (t[0] == "end_header") {
            if (h.format < 0) ctx.fail("PLY header has no format line");
            return h;
        }
        if (t[0] == "comment" || t[0] == "obj_info") continue;
        if (t[0] == "format") {
            h.format = parse_ply_format(ctx, t, lines.number());
        } else if (t[0] == "element") {
            if (t.size() < 3) ctx.fail_at(lines.number(), "PLY element line needs a name and a count");
            auto n = parse_number<std::size_t>(t[2]);
            if (!n) ctx.fail_at(lines.number(), fmt::format("PLY element count '{}' is not an integer", t[2]));
            h.elements.push_back({std::string(t[1]), *n, {}});
        } else if (t[0] == "property") {
            if (h.elements.empty()) ctx.fail_at(lines.number(), "PLY property before any element");
            h.elements.back().properties.push_back(parse_ply_property(ctx, t, lines.number()));
        } else {
            ctx.fail_at(lines.number(), fmt::format("unknown PLY header line '{}'", t[0]));
        }
    }
    ctx.fail("PLY header has no end_header");
}

// Which properties of an element carry what we read: -1 where absent, or for other elements.
struct PlyLayout {
    std::array<int, 3> xyz{-1, -1, -1};
    int faces = -1;
};

PlyLayout ply_layout(const PlyElement& e) {
    PlyLayout l;
    for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const auto& p = e.properties[k];
        const int ik = static_cast<int>(k);
        if (e.name == "vertex" && !p.is_list) {
            if (p.name == "x") l.xyz[0] = ik;
            if (p.name == "y") l.xyz[1] = ik;
            if (p.name == "z") l.xyz[2] = ik;
        }
        if (e.name == "face" && p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index")) l.faces = ik;
    }
    return l;
}

// Reads one list property, keeping its entries as corners when `keep` (indices beyond int
// become -1, rejected by check_face).
void read_ply_list(const Context& ctx, PlySource& src, const PlyProperty& p, bool keep, std::vector<int>& corners) {
    const double n = src.read(p.count_type);
    if (n < 0 || n > 1e6 || n != std::floor(n)) ctx.fail(fmt::format("bad PLY list length {}", n));
    for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) {
        const double v = src.read(p.type);
        if (keep) corners.push_back(v >= 0 && v <= INT32_MAX && v == std::floor(v) ? static_cast<int>(v) : -1);
    }
}

// Reads every instance of one element; vertices and faces go into the soup, others are skipped.
void read_ply_element(const Context& ctx, PlySource& src, const PlyElement& e, TriangleSoup& soup) {
    const bool is_vertex = e.name == "vertex";
    const bool is_face = e.name == "face";
    const PlyLayout l = ply_layout(e);
    std::vector<int> corners;
    for (std::size_t i = 0; i < e.count; ++i) {
        std::array<double, 3> c{};
        corners.clear();
        for (std::size_t k = 0; k < e.properties.size(); ++k) {
            const auto& p = e.properties[k];
            const int ik = static_cast<int>(k);
            if (p.is_list) {
                read_ply_list(ctx, src, p, ik == l.faces, corners);
                continue;
            }
            const double v = src.read(p.type);
            for (int a = 0; a < 3; ++a)
                if (ik == l.xyz[a]) c[a] = v;
        }
        if (is_vertex) soup.points.push_back(checked_point(ctx, c[0], c[1], c[2], i));
        if (is_face) {
            check_face(ctx, corners, soup.points.size(), i, std::nullopt);
            add_polygon(soup, corners);
        }
    }
}

TriangleSoup read_ply(const Context& ctx, std::string_view text) {
    Lines lines(text);
    const PlyHeader header = read_ply_header(ctx, lines);
    // The body starts right after the newline of end_header.
    PlySource src(ctx, text.substr(std::min(lines.offset(), text.size())), header.format);
    TriangleSoup soup;
    bool have_vertices = false;
    for (const auto& e : header.elements) {
        const PlyLayout l = ply_layout(e);
        if (e.name == "vertex" && std::ranges::any_of(l.xyz, [](int i) { return i < 0; }))
            ctx.fail("PLY vertex element lacks x, y or z");
        if (e.name == "face" && l.faces < 0) ctx.fail("PLY face element lacks a vertex_indices list");
        if (e.name == "face" && !have_vertices) ctx.fail("PLY face element comes before the vertex element");
        if (e.name == "vertex") soup.points.reserve(std::min<std::size_t>(e.count, text.size()));
        read_ply_element(ctx, src, e, soup);
        if (e.name == "vertex") have_vertices = true;
    }
    return soup;
}

// ---------------------------------------------------------------------------------------- STL
// STL stores each triangle with its own three points; identical points become one vertex.
struct PointKey {
    std::array<std::uint64_t, 3> bits;
    bool operator==(const PointKey&) const = default;
};
struct PointKeyHash {
    std::size_t operator()(const PointKey& k) const {
        std::size_t h = 1469598103934665603ull;
        for (auto b : k.bits) h = (h ^ b) * 1099511628211ull;
        return h;
    }
};

class StlWelder {
public:
    explicit StlWelder(TriangleSoup& soup) : soup_(soup) {}
    int vertex(const Context& ctx, double x, double y, double z) {
        const Eigen::Vector3d p = checked_point(ctx, x, y, z, soup_.points.size());
        PointKey key{{std::bit_cast<std::uint64_t>(p.x() + 0.0), std::bit_cast<std::uint64_t>(p.y() + 0.0),
                      std::bit_cast<std::uint64_t>(p.z() + 0.0)}};
        auto [it, inserted] = index_.try_emplace(key, static_cast<int>(soup_.points.size()));
        if (inserted) soup_.points.push_back(p);
        return it->second;
    }

private:
    TriangleSoup& soup_;
    std::unordered_map<PointKey, int, PointKeyHash> index_;
};

void read_ascii_stl(const Context& ctx, std::string_view text, StlWelder& weld, TriangleSoup& soup) {
    Lines lines(text);
    std::vector<int> corners;
    std::vector<std::string_view> t;
    while (auto line = lines.next()) {
        split(*line, t);
        if (t[0] == "vertex") {
            const auto c = parse_coordinates(ctx, t, 1, lines.number(), [] { return std::string("STL vertex"); });
            corners.push_back(weld.vertex(ctx, c[0], c[1], c[2]));
        } else if (t[0] == "endfacet") {
            check_face(ctx, corners, soup.points.size(), soup.faces_in_file, lines.number());
            add_polygon(soup, corners);
            corners.clear();
        }
    }
}

void read_binary_stl(const Context& ctx, std::string_view text, StlWelder& weld, TriangleSoup& soup) {
    if (text.size() < 84) ctx.fail("not an STL file (too short for a binary header)");
    std::uint32_t n = 0;
    std::memcpy(&n, text.data() + 80, 4);
    const std::size_t expected = 84 + 50 * static_cast<std::size_t>(n);
    if (text.size() != expected)
        ctx.fail(fmt::format("binary STL declares {} triangles ({} bytes) but has {} bytes", n, expected, text.size()));
    for (std::size_t f = 0; f < n; ++f) {
        const char* rec = text.data() + 84 + 50 * f;
        std::vector<int> corners;
        for (int k = 0; k < 3; ++k) {
            float c[3];
            std::memcpy(c, rec + 12 + static_cast<std::ptrdiff_t>(12 * k), 12);
            corners.push_back(weld.vertex(ctx, c[0], c[1], c[2]));
        }
        add_polygon(soup, corners);
    }
}

TriangleSoup read_stl(const Context& ctx, std::string_view text) {
    TriangleSoup soup;
    StlWelder weld(soup);
    const bool looks_ascii = text.substr(0, 5) == "solid" && text.find("facet") != std::string_view::npos;
    if (looks_ascii)
        read_ascii_stl(ctx, text, weld, soup);
    else
        read_binary_stl(ctx, text, weld, soup);
    return soup;
}

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
}

}  // namespace

MeshFormat mesh_format_of(const fs::path& path) {
    const std::string ext = lower(path.extension().string());
    if (ext == ".off") return MeshFormat::Off;
    if (ext == ".obj") return MeshFormat::Obj;
    if (ext == ".ply") return MeshFormat::Ply;
    if (ext == ".stl") return MeshFormat::Stl;
    throw MeshError(fmt::format("unknown mesh format '{}' of '{}' (known: .off .obj .ply .stl)",
                                ext.empty() ? "(no extension)" : ext, path.string()));
}

TriangleSoup read_soup(const fs::path& path) {
    const MeshFormat format = mesh_format_of(path);
    const std::string text = read_file(path);
    const Context ctx{path};
    TriangleSoup soup;
    switch (format) {
        case MeshFormat::Off:
            soup = read_off(ctx, text);
            break;
        case MeshFormat::Obj:
            soup = read_obj(ctx, text);
            break;
        case MeshFormat::Ply:
            soup = read_ply(ctx, text);
            break;
        case MeshFormat::Stl:
            soup = read_stl(ctx, text);
            break;
    }
    if (soup.triangles.empty()) ctx.fail(fmt::format("empty mesh: {} vertices and no faces", soup.points.size()));
    return soup;
}

LoadedMesh load_mesh(const fs::path& path) {
    LoadedMesh loaded;
    loaded.soup = read_soup(path);
    loaded.mesh = build_mesh(loaded.soup);
    return loaded;
}

namespace {

void write_off(std::ostream& out, const TriMesh& mesh) {
    out << "OFF\n" << mesh.n_vertices() << ' ' << mesh.n_faces() << " 0\n";
    for (auto v : mesh.vertices()) {
        const auto& p = mesh.point(v);
        out << fmt::format("{} {} {}\n", p[0], p[1], p[2]);
    }
    for (auto f : mesh.faces()) {
        out << '3';
        for (auto v : mesh.fv_range(f)) out << ' ' << v.idx();
        out << '\n';
    }
}

void write_obj(std::ostream& out, const TriMesh& mesh) {
    for (auto v : mesh.vertices()) {
        const auto& p = mesh.point(v);
        out << fmt::format("v {} {} {}\n", p[0], p[1], p[2]);
    }
    for (auto f : mesh.faces()) {
        out << 'f';
        for (auto v : mesh.fv_range(f)) out << ' ' << v.idx() + 1;
        out << '\n';
    }
}

void write_ply(std::ostream& out, const TriMesh& mesh, const std::vector<std::array<unsigned char, 3>>* colours) {
    out << "ply\nformat binary_little_endian 1.0\ncomment written by skelseg\n"
        << "element vertex " << mesh.n_vertices() << "\nproperty double x\nproperty double y\nproperty double z\n"
        << "element face " << mesh.n_faces() << "\nproperty list uchar int vertex_indices\n";
    if (colours) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    out << "end_header\n";
    auto put = [&](auto value) { out.write(reinterpret_cast<const char*>(&value), sizeof value); };
    for (auto v : mesh.vertices()) {
        const auto& p = mesh.point(v);
        for (int k = 0; k < 3; ++k) put(std::bit_cast<std::uint64_t>(p[k]));
    }
    for (auto f : mesh.faces()) {
        put(std::uint8_t{3});
        for (auto v : mesh.fv_range(f)) put(static_cast<std::int32_t>(v.idx()));
        if (colours)
            for (unsigned char c : (*colours)[static_cast<std::size_t>(f.idx())]) put(static_cast<std::uint8_t>(c));
    }
}

void write_stl(std::ostream& out, const TriMesh& mesh) {
    char header[80] = "binary STL written by skelseg";
    out.write(header, 80);
    const auto n = static_cast<std::uint32_t>(mesh.n_faces());
    out.write(reinterpret_cast<const char*>(&n), 4);
    for (auto f : mesh.faces()) {
        std::array<TriMesh::Point, 3> p;
        int i = 0;
        for (auto v : mesh.fv_range(f)) p[static_cast<std::size_t>(i++)] = mesh.point(v);
        TriMesh::Point nrm = OpenMesh::cross(p[1] - p[0], p[2] - p[0]);
        const double len = nrm.norm();
        if (len > 0) nrm /= len;
        float rec[12];
        for (int k = 0; k < 3; ++k) rec[k] = static_cast<float>(nrm[k]);
        for (int c = 0; c < 3; ++c)
            for (int k = 0; k < 3; ++k) rec[3 + 3 * c + k] = static_cast<float>(p[static_cast<std::size_t>(c)][k]);
        out.write(reinterpret_cast<const char*>(rec), sizeof rec);
        const std::uint16_t attr = 0;
        out.write(reinterpret_cast<const char*>(&attr), 2);
    }
}

void write_stream(const fs::path& final_path, const fs::path& tmp, const std::function<void(std::ostream&)>& body) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw FileError(fmt::format("cannot write '{}'", final_path.string()));
    body(out);
    out.flush();
    if (!out) throw FileError(fmt::format("cannot write '{}' (disk full?)", final_path.string()));
}

}  // namespace

void write_mesh(const fs::path& path, const TriMesh& mesh) {
    const MeshFormat format = mesh_format_of(path);
    write_atomically(path, [&](const fs::path& tmp) {
        write_stream(path, tmp, [&](std::ostream& out) {
            switch (format) {
                case MeshFormat::Off:
                    write_off(out, mesh);
                    break;
                case MeshFormat::Obj:
                    write_obj(out, mesh);
                    break;
                case MeshFormat::Ply:
                    write_ply(out, mesh, nullptr);
                    break;
                case MeshFormat::Stl:
                    write_stl(out, mesh);
                    break;
            }
        });
    });
}

void write_coloured_ply(const fs::path& path, const TriMesh& mesh,
                        const std::vector<std::array<unsigned char, 3>>& colours) {
    SKELSEG_ASSERT(colours.size() == mesh.n_faces(), "one colour per face");
    write_atomically(path, [&](const fs::path& tmp) {
        write_stream(path, tmp, [&](std::ostream& out) { write_ply(out, mesh, &colours); });
    });
}

}  // namespace skelseg
