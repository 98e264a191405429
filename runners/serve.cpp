#include "runners/serve.hpp"

#include "core/config.hpp"
#include "core/errors.hpp"
#include "core/interrupt.hpp"
#include "core/labels.hpp"
#include "core/mesh_io.hpp"
#include "core/progress.hpp"
#include "graphcut/binary_cut.hpp"
#include "pipeline/segment.hpp"
#include "runners/http.hpp"
#include "runners/view_assets.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <thread>

#include <arpa/inet.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace skelseg {

namespace {

// Every key of the segmentation and of the binary cut (weights.* are in both).
ConfigSchema serve_schema() {
    ConfigSchema all = segment_schema();
    return all.merge(cut_schema());
}

// A config of `schema` holding the values `from` has for its keys.
Config narrowed(const Config& from, const ConfigSchema& schema) {
    Config c(schema);
    for (const auto& p : schema.params())
        if (from.schema().find(p.key) != nullptr) {
            const std::string text = from.get_text(p.key);  // strings come quoted, as TOML writes them
            c.set_from_string(p.key, !text.empty() && text.front() == '"' ? from.get_string(p.key) : text);
        }
    return c;
}

// A JSON value as the command line's `--set key=value` text.
std::string as_text(const std::string& key, const nlohmann::json& v) {
    if (v.is_string()) return v.get<std::string>();
    if (v.is_boolean() || v.is_number()) return v.dump();
    throw ConfigError(fmt::format("`{}`: the value must be a string, a number or a boolean", key));
}

// Applies a request's {"key": value} object with the command line's validation. A machine key
// (a path or a resource bound: ParamSpec::machine) is refused: the server's are its command line's.
void apply_sets(Config& config, const nlohmann::json& sets) {
    if (sets.is_null()) return;
    if (!sets.is_object()) throw ConfigError("\"set\" must be an object of key: value");
    for (const auto& [key, value] : sets.items()) {
        const ParamSpec* spec = config.schema().find(key);
        if (spec == nullptr) throw ConfigError(fmt::format("unknown parameter `{}`", key));
        if (spec->machine)
            throw ConfigError(
                fmt::format("`{}` is the server's own (a path or a limit): set it on serve's command "
                            "line, not in a request",
                            key));
        config.set_from_string(key, as_text(key, value));
    }
}

// Refuses a body field the request does not take (a misspelt one would be ignored otherwise).
void only_fields(const nlohmann::json& body, std::initializer_list<const char*> known, const char* what) {
    for (auto it = body.begin(); it != body.end(); ++it) {
        const std::string& key = it.key();
        if (std::any_of(known.begin(), known.end(), [&key](const char* k) { return key == k; })) continue;
        std::string list;
        for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
        throw InputError(fmt::format("unknown field `{}` ({} takes {})", key, what, list));
    }
}

// Vertex ids from a JSON array (checked against the mesh by the cut); an id out of range is
// reported as given, whatever its size.
std::vector<int> vertex_list(const nlohmann::json& body, const char* name) {
    const auto it = body.find(name);
    if (it == body.end() || !it->is_array() || it->empty())
        throw InputError(fmt::format("\"{}\" must be a non-empty array of vertex ids", name));
    std::vector<int> out;
    out.reserve(it->size());
    for (const auto& v : *it) {
        if (v.is_number_unsigned()) {
            const auto id = v.get<std::uint64_t>();
            if (id > static_cast<std::uint64_t>(std::numeric_limits<int>::max()))
                throw InputError(fmt::format("vertex {} is out of range", id));
            out.push_back(static_cast<int>(id));
        } else if (v.is_number_integer()) {
            throw InputError(fmt::format("vertex {} is out of range", v.get<std::int64_t>()));
        } else {
            throw InputError(fmt::format("\"{}\" holds a value that is not a vertex id", name));
        }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

std::string random_token() {
    std::random_device rd;
    std::string t;
    for (int i = 0; i < 4; ++i) t += fmt::format("{:08x}", rd());
    return t;
}

// Equal strings, in time independent of where they differ.
bool same_token(const std::string& a, const std::string& b) {
    if (a.size() != b.size()) return false;
    unsigned char diff = 0;
    for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
    return diff == 0;
}

// The page: the template with three.js, its controls and the page's script inlined.
std::string page_html() {
    std::string html(assets::kServeHtml);
    auto put = [&](const std::string& mark, std::string_view text) {
        const auto at = html.find(mark);
        if (at != std::string::npos) html.replace(at, mark.size(), text);
    };
    put("@THREE@", assets::kThreeJs);
    put("@ORBIT@", assets::kOrbitJs);
    put("@SERVE@", assets::kServeJs);
    return html;
}

// The input: a mesh file, or a segment folder (its report.json names the mesh).
struct Input {
    fs::path mesh;
    std::optional<fs::path> config;  // the folder's config.toml
    std::optional<fs::path> labels;  // the folder's labels.seg
};

Input find_input(const fs::path& input) {
    if (!fs::is_directory(input)) return {input, std::nullopt, std::nullopt};
    if (fs::exists(input / "summary.csv") && fs::is_directory(input / "runs"))
        throw InputError(fmt::format("{} is an experiment: serve one of its runs, {}", input.string(),
                                     (input / "runs" / "NAME").string()));
    const fs::path report = input / "report.json";
    if (!fs::exists(report) || !fs::exists(input / "labels.seg"))
        throw InputError(
            fmt::format("{}: not a segment folder (no report.json and labels.seg); serve takes a mesh or a "
                        "segment folder",
                        input.string()));
    std::ifstream in(report);
    const nlohmann::json r = nlohmann::json::parse(in, nullptr, false);
    if (r.is_discarded() || !r.contains("mesh") || !r["mesh"].is_string())
        throw InputError(fmt::format("{}: report.json names no mesh", report.string()));
    fs::path mesh = r["mesh"].get<std::string>();
    if (mesh.is_relative() && !fs::exists(mesh)) mesh = input / mesh;
    if (!fs::exists(mesh))
        throw InputError(fmt::format("{}: the mesh it was made from, {}, is not there", input.string(), mesh.string()));
    Input found{mesh, std::nullopt, input / "labels.seg"};
    if (fs::exists(input / "config.toml")) found.config = input / "config.toml";
    return found;
}

// The segmentation's progress as one fraction that only rises. A segmentation runs passes (the
// level-0 object, then each part at each level), each through the same stages; within a pass
// a stage counts by its usual share of the pass's time, and pass k of the run (from 0) spans
// [1 - 2^-k, 1 - 2^-(k+1)) of the bar: the object's pass, the longest, half of it. The bars are
// sampled (at each /api/progress), so a pass whose bars all came and went between two samples
// goes uncounted; the fraction never falls.
class OverallProgress {
public:
    //! Forgets the last computation's.
    void start() {
        const std::lock_guard<std::mutex> lock(mutex_);
        serial_ = 0;
        stage_ = -1;
        pass_ = 0;
        last_ = 0;
    }
    double sample(const ProgressSnapshot& p) {
        const std::lock_guard<std::mutex> lock(mutex_);
        const int stage = stage_index(p.stage);
        if (stage >= 0 && p.serial != serial_) {
            // A new bar: a stage at or before the last one seen begins the next pass.
            if (stage_ >= 0 && stage <= stage_) ++pass_;
            serial_ = p.serial;
            stage_ = stage;
        }
        if (stage_ >= 0) {
            double within = 0;
            for (int s = 0; s < stage_; ++s) within += kShare[s];
            if (p.serial == serial_ && p.total > 0)
                within += kShare[stage_] * static_cast<double>(p.done) / static_cast<double>(p.total);
            const double step = std::ldexp(1.0, -(pass_ + 1));  // pass k spans 2^-(k+1) of the bar
            last_ = std::max(last_, 1.0 - 2.0 * step + step * within);
        }
        return last_;
    }

private:
    // The stages of a pass in order, and their usual shares of its time.
    static int stage_index(const std::string& stage) {
        if (stage == "voxelize") return 0;
        if (stage.rfind("field", 0) == 0) return 1;
        if (stage == "skeleton (core)") return 2;
        if (stage == "skeleton (level 1)") return 3;
        return -1;
    }
    static constexpr double kShare[4] = {0.35, 0.3, 0.3, 0.05};

    std::mutex mutex_;
    std::uint64_t serial_ = 0;
    int stage_ = -1;
    int pass_ = 0;
    double last_ = 0;
};

bool is_ip_literal(const std::string& host) {
    in6_addr a6{};
    in_addr a4{};
    return ::inet_pton(AF_INET, host.c_str(), &a4) == 1 || ::inet_pton(AF_INET6, host.c_str(), &a6) == 1;
}

std::string lower_case(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
}

// A Content-Type's media type, lower case, without parameters or spaces.
std::string media_type(const std::string& value) {
    std::string m = lower_case(value.substr(0, value.find(';')));
    m.erase(std::remove_if(m.begin(), m.end(), [](char c) { return c == ' ' || c == '\t'; }), m.end());
    return m;
}

// Holds the busy flag for the life of one computation, whichever way it ends.
class BusyScope {
public:
    explicit BusyScope(std::atomic<bool>& busy) : busy_(busy) { busy_ = true; }
    ~BusyScope() { busy_ = false; }
    BusyScope(const BusyScope&) = delete;
    BusyScope& operator=(const BusyScope&) = delete;

private:
    std::atomic<bool>& busy_;
};

http::Response json_answer(const nlohmann::json& j) {
    http::Response r;
    r.body = std::make_shared<const std::string>(j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
    return r;
}

// What every answer carries: no sniffing, no referrer (the page's address holds the token), no
// caching, no framing, and the page's sources limited to itself and its inlined scripts.
std::vector<std::pair<std::string, std::string>> security_headers() {
    return {{"X-Content-Type-Options", "nosniff"},
            {"Referrer-Policy", "no-referrer"},
            {"Cache-Control", "no-store"},
            {"X-Frame-Options", "DENY"},
            {"Cross-Origin-Opener-Policy", "same-origin"},
            {"Cross-Origin-Resource-Policy", "same-origin"},
            {"Content-Security-Policy",
             "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; connect-src 'self'; "
             "img-src 'self' data: blob:; frame-ancestors 'none'; base-uri 'none'; form-action 'none'"}};
}

}  // namespace

struct SegmentServer::Impl {
    ServeOptions options;
    LoadedMesh loaded;
    std::string name;
    std::optional<Labels> labels;
    Config base{serve_schema()};
    std::string token;
    fs::path cache_dir;  // the upstream stages of /api/segment, removed with the server
    std::shared_ptr<const std::string> mesh_json, page;
    double longest_side = 0;  // of the mesh's bounding box, for a request's voxel.size
    std::unique_ptr<http::Server> http;
    int port = -1;
    std::set<std::string> hosts;  // the Host values this server answers to (name:port, lower case)
    bool any_ip = false;          // listening on every address: any IP literal with the port too
    Interrupter stopping;         // the computations in flight, asked to stop by stop()

    std::mutex compute;                                  // one computation at a time
    std::mutex weights_mutex;                            // the cache below
    std::map<std::string, std::vector<double>> weights;  // by weight and weights.* values
    std::atomic<bool> busy{false};
    OverallProgress overall;

    Impl(const fs::path& input, ServeOptions o) : options(std::move(o)) {
        if (options.token) check_token(*options.token);
        const Input in = find_input(input);
        loaded = load_mesh(in.mesh);
        name = in.mesh.filename().string();
        if (in.labels) labels = read_seg(*in.labels, loaded.mesh.n_faces());
        if (in.config) apply_config_file(base, *in.config, {});
        if (options.config) apply_config_file(base, *options.config, {});
        for (const auto& kv : options.sets) {
            const auto eq = kv.find('=');
            if (eq == std::string::npos || eq == 0)
                throw ConfigError(fmt::format("`{}`: a parameter is set as key=value", kv));
            base.set_from_string(kv.substr(0, eq), kv.substr(eq + 1));
        }
        narrowed(base, segment_schema());  // both halves check now, not at the first request
        cut_options(narrowed(base, cut_schema()));
        token = options.token.value_or(random_token());
        mesh_json = std::make_shared<const std::string>(mesh_payload());
        page = std::make_shared<const std::string>(page_html());
        http::Limits limits;
        limits.max_body = options.max_body;
        http = std::make_unique<http::Server>(
            limits, [this](const http::Request& r) { return check(r); },
            [this](const http::Request& r) { return handle(r); }, security_headers());
    }

    ~Impl() {
        std::error_code ec;
        if (!cache_dir.empty()) fs::remove_all(cache_dir, ec);
    }

    static void check_token(const std::string& t) {
        if (t.size() < kServeMinToken)
            throw InputError(
                fmt::format("--token must be at least {} characters (it is all that guards the server; "
                            "the default is 32 random hex digits)",
                            kServeMinToken));
        for (const char c : t)
            if (c <= 0x20 || c >= 0x7f) throw InputError("--token must be printable ASCII without spaces");
    }

    std::string mesh_payload() {
        const TriMesh& m = loaded.mesh.tri;
        nlohmann::json j;
        j["name"] = name;
        std::vector<double> v;
        v.reserve(3 * m.n_vertices());
        std::array<double, 3> lo{}, hi{};
        lo.fill(std::numeric_limits<double>::infinity());
        hi.fill(-std::numeric_limits<double>::infinity());
        for (auto vh : m.vertices())
            for (int c = 0; c < 3; ++c) {
                const double x = m.point(vh)[c];
                v.push_back(x);
                lo[c] = std::min(lo[c], x);
                hi[c] = std::max(hi[c], x);
            }
        for (int c = 0; c < 3; ++c) longest_side = std::max(longest_side, hi[c] - lo[c]);
        std::vector<int> f;
        f.reserve(3 * m.n_faces());
        for (auto fh : m.faces())
            for (auto vh : m.fv_range(fh)) f.push_back(vh.idx());
        j["vertices"] = std::move(v);
        j["faces"] = std::move(f);
        if (labels) {
            j["labels"] = *labels;
            j["palette"] = palette_of(*labels);
        }
        return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    }

    static nlohmann::json palette_of(const Labels& l) {
        nlohmann::json p = nlohmann::json::object();
        for (int label : l) {
            const auto key = std::to_string(label);
            if (!p.contains(key)) {
                const auto c = label_colour(label);
                p[key] = {c[0], c[1], c[2]};
            }
        }
        return p;
    }

    // The Host values this server answers to, once its port is known.
    void listen_names() {
        const std::string& h = options.host;
        const auto with_port = [&](const std::string& n) {
            return lower_case(n.find(':') != std::string::npos ? fmt::format("[{}]:{}", n, port)
                                                               : fmt::format("{}:{}", n, port));
        };
        for (const char* loop : {"127.0.0.1", "localhost", "::1"}) hosts.insert(with_port(loop));
        hosts.insert(with_port(h));
        any_ip = h == "0.0.0.0" || h == "::";
        if (any_ip) {
            char machine[256] = {};
            if (::gethostname(machine, sizeof machine - 1) == 0 && machine[0] != 0) hosts.insert(with_port(machine));
        }
    }

    bool host_allowed(const std::string& value) const {
        const std::string v = lower_case(value);
        if (hosts.count(v) != 0) return true;
        if (!any_ip) return false;
        // name:port, the name an IP literal ([v6] bracketed)
        const auto colon = v.rfind(':');
        if (colon == std::string::npos || v.substr(colon + 1) != std::to_string(port)) return false;
        std::string n = v.substr(0, colon);
        if (n.size() > 2 && n.front() == '[' && n.back() == ']') n = n.substr(1, n.size() - 2);
        return is_ip_literal(n);
    }

    bool authorised(const http::Request& req) const {
        if (const std::string* t = req.param("token"); t != nullptr && same_token(*t, token)) return true;
        const std::string* auth = req.header("authorization");
        const std::string bearer = "Bearer ";
        return auth != nullptr && auth->rfind(bearer, 0) == 0 && same_token(auth->substr(bearer.size()), token);
    }

    // Where the request comes from: a Host this server answers to (against DNS rebinding), no
    // other origin, no cross-site fetch.
    std::optional<http::Response> check_origin(const http::Request& req) const {
        const std::string* host = req.header("host");
        if (host == nullptr || !host_allowed(*host))
            return http::error(403, fmt::format("the Host header `{}` names another server (this one is {}:{})",
                                                host ? *host : "", options.host, port));
        if (const std::string* origin = req.header("origin");
            origin != nullptr && lower_case(*origin) != "http://" + lower_case(*host))
            return http::error(403, fmt::format("a request from another origin (`{}`) is refused", *origin));
        if (const std::string* site = req.header("sec-fetch-site");
            site != nullptr && *site != "same-origin" && *site != "none")
            return http::error(403, fmt::format("a {} request is refused", *site));
        return std::nullopt;
    }

    // A known route and method; a body only on POST, and JSON.
    static std::optional<http::Response> check_route(const http::Request& req) {
        const bool get = req.path == "/" || req.path == "/api/mesh" || req.path == "/api/progress";
        const bool post = req.path == "/api/cut" || req.path == "/api/segment";
        if (!get && !post) return http::error(404, "no such page (the API is under /api/)");
        if ((get && req.method != "GET") || (post && req.method != "POST")) {
            http::Response r = http::error(405, fmt::format("{} takes {} only", req.path, get ? "GET" : "POST"));
            r.headers.emplace_back("Allow", get ? "GET" : "POST");
            return r;
        }
        const std::string* length = req.header("content-length");
        if (get && (req.header("transfer-encoding") != nullptr || (length != nullptr && *length != "0")))
            return http::error(400, "a GET request carries no body");
        const std::string* type = req.header("content-type");
        if (post && (type == nullptr || media_type(*type) != "application/json"))
            return http::error(415, "a request body must be Content-Type: application/json");
        return std::nullopt;
    }

    // The head's checks, before any body byte is read.
    std::optional<http::Response> check(const http::Request& req) const {
        if (auto refused = check_origin(req)) return refused;
        if (!authorised(req)) return http::error(403, "a missing or wrong token (?token= or Authorization: Bearer)");
        return check_route(req);
    }

    http::Response handle(const http::Request& req) {
        if (req.path == "/") {
            http::Response r;
            r.content_type = "text/html; charset=utf-8";
            r.body = page;
            return r;
        }
        if (req.path == "/api/mesh") {
            http::Response r;
            r.body = mesh_json;
            return r;
        }
        if (req.path == "/api/progress") {
            // ?wait=1: answer after a fifth of a second (sooner when the computation ends), so that
            // a page polls by chaining requests, at most five a second, without timers.
            if (const std::string* wait = req.param("wait"); wait != nullptr && *wait == "1")
                for (int i = 0; i < 20 && busy.load() && !stopping.requested(); ++i)
                    std::this_thread::sleep_for(std::chrono::milliseconds(10));
            const ProgressSnapshot p = progress_snapshot();
            const bool running = busy.load();
            return json_answer({{"busy", running},
                                {"stage", p.stage},
                                {"done", p.done},
                                {"total", p.total},
                                {"fraction", running ? overall.sample(p) : 0.0}});
        }
        std::unique_lock<std::mutex> lock(compute, std::try_to_lock);
        if (!lock.owns_lock()) return http::error(503, "busy: another computation is running");
        const BusyScope scope(busy);
        try {
            nlohmann::json body = nlohmann::json::parse(req.body);  // throws on malformed JSON and bad UTF-8
            if (!body.is_object()) throw InputError("the request body must be a JSON object");
            return json_answer(req.path == "/api/cut" ? cut(body) : segment(body));
        } catch (const nlohmann::json::exception& e) {
            return http::error(400, std::string("malformed JSON: ") + e.what());
        } catch (const InputError& e) {
            return http::error(400, e.what());
        } catch (const std::exception& e) {
            return http::error(500, e.what());
        }
    }

    // The cut's weights, computed once per weight and weights.* values.
    std::vector<double> weights_for(const BinaryCutOptions& o, const Config& config) {
        std::string key = to_string(o.weight);
        for (const auto& p : config.schema().params())
            if (p.key.rfind("weights.", 0) == 0) key += ";" + p.key + "=" + config.get_text(p.key);
        const std::lock_guard<std::mutex> lock(weights_mutex);
        auto it = weights.find(key);
        if (it == weights.end()) it = weights.emplace(key, edge_weights(loaded.mesh.tri, o.weight, o.weights)).first;
        return it->second;
    }

    nlohmann::json cut(const nlohmann::json& body) {
        only_fields(body, {"source", "sink", "weight", "graph", "set"}, "/api/cut");
        const std::vector<int> sources = vertex_list(body, "source"), sinks = vertex_list(body, "sink");
        Config config = narrowed(base, cut_schema());
        if (body.contains("weight")) config.set_from_string("cut.weight", as_text("weight", body["weight"]));
        if (body.contains("graph")) config.set_from_string("cut.graph", as_text("graph", body["graph"]));
        if (body.contains("set")) apply_sets(config, body["set"]);
        const BinaryCutOptions o = cut_options(config);
        const TriMesh& mesh = loaded.mesh.tri;
        const auto t = std::chrono::steady_clock::now();
        const std::vector<double> w = weights_for(o, config);
        const BinaryCut c = run_interruptible(stopping, [&] { return binary_cut(mesh, sources, sinks, o, w); });
        std::vector<int> boundary;
        for (int e : c.cut_edges) {
            const auto h = mesh.halfedge_handle(OpenMesh::EdgeHandle(e), 0);
            boundary.push_back(mesh.from_vertex_handle(h).idx());
            boundary.push_back(mesh.to_vertex_handle(h).idx());
        }
        // The scale of the value: the median edge weight (the reciprocal weights' mean is ruled by
        // a few edges of near-infinite weight).
        std::vector<double> sorted = w;
        const auto mid = sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2);
        std::nth_element(sorted.begin(), mid, sorted.end());
        const double median_edge = sorted.empty() ? 0.0 : *mid;
        return {{"labels", c.labels},
                {"value", c.value},
                {"median_edge_weight", median_edge},
                {"cut_edges", c.cut_edges.size()},
                {"boundary", boundary},
                {"faces", c.faces},
                {"area", c.area},
                {"weight", to_string(o.weight)},
                {"graph", config.get_string("cut.graph")},
                {"seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count()}};
    }

    // A request's grid must be no finer than the server's voxel.max_resolution.
    void check_grid(const Config& config) const {
        const long bound = static_cast<long>(base.get_int("voxel.max_resolution"));
        const double size = config.get_double("voxel.size");
        if (size > 0) {
            const double cells = longest_side / size;
            if (!(cells <= static_cast<double>(bound)))
                throw ConfigError(
                    fmt::format("voxel.size = {} makes a grid of {:.0f} voxels along the longest side, "
                                "over the server's voxel.max_resolution = {}",
                                size, cells, bound));
        } else if (config.get_int("voxel.resolution") > bound) {
            throw ConfigError(
                fmt::format("voxel.resolution = {} is over the server's voxel.max_resolution = {} (set "
                            "on serve's command line)",
                            config.get_int("voxel.resolution"), bound));
        }
    }

    nlohmann::json segment(const nlohmann::json& body) {
        only_fields(body, {"set"}, "/api/segment");
        Config config = narrowed(base, segment_schema());
        if (body.contains("set")) apply_sets(config, body["set"]);
        check_grid(config);
        if (config.get_string("cache.dir").empty() && config.get_bool("cache.enable")) {
            if (cache_dir.empty()) {
                cache_dir = fs::temp_directory_path() / fmt::format("skelseg-serve-{}", random_token().substr(0, 12));
                fs::create_directories(cache_dir);
            }
            config.set_from_string("cache.dir", cache_dir.string());
        }
        overall.start();
        const SegmentResult r = run_interruptible(stopping, [&] { return segment_mesh(loaded.mesh.tri, config); });
        nlohmann::json report = segmentation_report(loaded.mesh.tri, r, config);
        report["mesh"] = name;
        return {{"labels", r.labels}, {"parts", r.parts}, {"palette", palette_of(r.labels)}, {"report", report}};
    }
};

SegmentServer::SegmentServer(const fs::path& input, ServeOptions options)
    : impl_(std::make_unique<Impl>(input, std::move(options))) {}

SegmentServer::~SegmentServer() = default;

int SegmentServer::bind() {
    auto& i = *impl_;
    i.port = i.http->bind(i.options.host, i.options.port);
    i.listen_names();
    return i.port;
}

void SegmentServer::run() {
    impl_->http->run();
}

void SegmentServer::stop() {
    impl_->stopping.request();
    impl_->http->stop();
}

const std::string& SegmentServer::token() const {
    return impl_->token;
}

std::string SegmentServer::url() const {
    const std::string& host = impl_->options.host;
    const std::string shown = host.find(':') != std::string::npos ? "[" + host + "]" : host;
    return fmt::format("http://{}:{}/?token={}", shown, impl_->port, http::percent_encode(impl_->token));
}

namespace {
std::atomic<int> g_stop_signal{0};
extern "C" void on_stop_signal(int sig) {
    g_stop_signal = sig;
}
}  // namespace

int run_serve(const fs::path& input, ServeOptions options) {
    const bool loopback = options.host == "127.0.0.1" || options.host == "localhost" || options.host == "::1";
    SegmentServer server(input, std::move(options));
    server.bind();
    if (!loopback)
        std::cerr << "skelseg serve: warning: listening beyond this machine; anyone who reaches the port and has the "
                     "token can run computations\n";
    std::cout << "skelseg serve: " << server.url() << "  (Ctrl-C stops)" << std::endl;
    std::signal(SIGINT, on_stop_signal);
    std::signal(SIGTERM, on_stop_signal);
    std::atomic<bool> done{false};
    std::thread watcher([&] {
        while (!done && g_stop_signal == 0) std::this_thread::sleep_for(std::chrono::milliseconds(100));
        server.stop();  // and a computation in flight stops at its next progress step
    });
    server.run();
    done = true;
    watcher.join();
    if (g_stop_signal != 0) std::cerr << "skelseg serve: stopped\n";
    return 0;
}

}  // namespace skelseg
