#include "runners/serve.hpp"

#include "core/config.hpp"
#include "core/errors.hpp"
#include "core/interrupt.hpp"
#include "core/labels.hpp"
#include "core/mesh_io.hpp"
#include "core/progress.hpp"
#include "graphcut/binary_cut.hpp"
#include "pipeline/segment.hpp"
#include "runners/view_assets.hpp"

#include <fmt/format.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <random>
#include <thread>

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

// Applies a request's {"key": value} object with the command line's validation.
void apply_sets(Config& config, const nlohmann::json& sets) {
    if (sets.is_null()) return;
    if (!sets.is_object()) throw ConfigError("\"set\" must be an object of key: value");
    for (const auto& [key, value] : sets.items()) {
        if (config.schema().find(key) == nullptr) throw ConfigError(fmt::format("unknown parameter `{}`", key));
        config.set_from_string(key, as_text(key, value));
    }
}

// Vertex ids from a JSON array (checked against the mesh by the cut).
std::vector<int> vertex_list(const nlohmann::json& body, const char* name) {
    const auto it = body.find(name);
    if (it == body.end() || !it->is_array() || it->empty())
        throw InputError(fmt::format("\"{}\" must be a non-empty array of vertex ids", name));
    std::vector<int> out;
    out.reserve(it->size());
    for (const auto& v : *it) {
        if (!v.is_number_integer()) throw InputError(fmt::format("\"{}\" holds a value that is not a vertex id", name));
        const auto id = v.get<std::int64_t>();
        if (id < 0 || id > std::numeric_limits<int>::max())
            throw InputError(fmt::format("vertex {} is out of range", id));
        out.push_back(static_cast<int>(id));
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

}  // namespace

struct SegmentServer::Impl {
    ServeOptions options;
    LoadedMesh loaded;
    std::string name;
    std::optional<Labels> labels;
    Config base{serve_schema()};
    std::string token;
    fs::path cache_dir;  // the upstream stages of /api/segment, removed with the server
    std::string mesh_json;
    std::string page;
    httplib::Server http;
    int port = -1;
    Interrupter stopping;  // the computations in flight, asked to stop by stop()

    std::mutex compute;                                  // one computation at a time
    std::mutex weights_mutex;                            // the cache below
    std::map<std::string, std::vector<double>> weights;  // by weight and weights.* values
    std::atomic<bool> busy{false};

    Impl(const fs::path& input, ServeOptions o) : options(std::move(o)) {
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
        if (token.empty()) throw InputError("the token must not be empty");
        mesh_json = mesh_payload();
        page = page_html();
        routes();
    }

    ~Impl() {
        std::error_code ec;
        if (!cache_dir.empty()) fs::remove_all(cache_dir, ec);
    }

    std::string mesh_payload() const {
        const TriMesh& m = loaded.mesh.tri;
        nlohmann::json j;
        j["name"] = name;
        std::vector<double> v;
        v.reserve(3 * m.n_vertices());
        for (auto vh : m.vertices())
            for (int c = 0; c < 3; ++c) v.push_back(m.point(vh)[c]);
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
        return j.dump();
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

    static void send_error(httplib::Response& res, int status, const std::string& message) {
        std::string line = message.substr(0, message.find('\n'));
        res.status = status;
        res.set_content(nlohmann::json{{"error", line}}.dump(), "application/json");
    }

    bool authorised(const httplib::Request& req) const {
        if (req.has_param("token") && same_token(req.get_param_value("token"), token)) return true;
        const std::string auth = req.get_header_value("Authorization");
        const std::string bearer = "Bearer ";
        return auth.rfind(bearer, 0) == 0 && same_token(auth.substr(bearer.size()), token);
    }

    // A handler with the token check, the JSON errors and (`computes`) the one-at-a-time rule.
    httplib::Server::Handler guarded(bool computes,
                                     std::function<void(const httplib::Request&, httplib::Response&)> handle) {
        return [this, computes, handle = std::move(handle)](const httplib::Request& req, httplib::Response& res) {
            if (!authorised(req))
                return send_error(res, 403, "a missing or wrong token (?token= or Authorization: Bearer)");
            std::unique_lock<std::mutex> lock(compute, std::defer_lock);
            if (computes && !lock.try_lock()) return send_error(res, 503, "busy: another computation is running");
            if (computes) busy = true;
            try {
                handle(req, res);
            } catch (const nlohmann::json::exception& e) {
                send_error(res, 400, std::string("malformed JSON: ") + e.what());
            } catch (const InputError& e) {
                send_error(res, 400, e.what());
            } catch (const std::exception& e) {
                send_error(res, 500, e.what());
            }
            if (computes) busy = false;
        };
    }

    static nlohmann::json body_of(const httplib::Request& req) {
        nlohmann::json body = nlohmann::json::parse(req.body);  // throws on malformed JSON
        if (!body.is_object()) throw InputError("the request body must be a JSON object");
        return body;
    }

    void routes() {
        http.set_payload_max_length(options.max_body);
        http.set_error_handler([this](const httplib::Request&, httplib::Response& res) {
            if (!res.body.empty()) return;
            const std::string what =
                res.status == 413   ? fmt::format("the request body is over the limit of {} bytes", options.max_body)
                : res.status == 404 ? std::string("no such page (the API is under /api/)")
                                    : fmt::format("HTTP status {}", res.status);
            send_error(res, res.status, what);
        });
        http.set_exception_handler([](const httplib::Request&, httplib::Response& res, const std::exception_ptr&) {
            send_error(res, 500, "internal error");
        });
        http.Get("/", guarded(false, [this](const httplib::Request&, httplib::Response& res) {
                     res.set_content(page, "text/html; charset=utf-8");
                 }));
        http.Get("/api/mesh", guarded(false, [this](const httplib::Request&, httplib::Response& res) {
                     res.set_content(mesh_json, "application/json");
                 }));
        http.Get("/api/progress", guarded(false, [this](const httplib::Request&, httplib::Response& res) {
                     const ProgressSnapshot p = progress_snapshot();
                     res.set_content(
                         nlohmann::json{{"busy", busy.load()}, {"stage", p.stage}, {"done", p.done}, {"total", p.total}}
                             .dump(),
                         "application/json");
                 }));
        http.Post("/api/cut", guarded(true, [this](const httplib::Request& req, httplib::Response& res) {
                      res.set_content(cut(body_of(req)).dump(), "application/json");
                  }));
        http.Post("/api/segment", guarded(true, [this](const httplib::Request& req, httplib::Response& res) {
                      res.set_content(segment(body_of(req)).dump(), "application/json");
                  }));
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
        const std::vector<int> sources = vertex_list(body, "source"), sinks = vertex_list(body, "sink");
        Config config = narrowed(base, cut_schema());
        if (body.contains("weight")) config.set_from_string("cut.weight", as_text("weight", body["weight"]));
        if (body.contains("graph")) config.set_from_string("cut.graph", as_text("graph", body["graph"]));
        if (body.contains("set")) apply_sets(config, body["set"]);
        const BinaryCutOptions o = cut_options(config);
        const TriMesh& mesh = loaded.mesh.tri;
        const auto t = std::chrono::steady_clock::now();
        const BinaryCut c =
            run_interruptible(stopping, [&] { return binary_cut(mesh, sources, sinks, o, weights_for(o, config)); });
        std::vector<int> boundary;
        for (int e : c.cut_edges) {
            const auto h = mesh.halfedge_handle(OpenMesh::EdgeHandle(e), 0);
            boundary.push_back(mesh.from_vertex_handle(h).idx());
            boundary.push_back(mesh.to_vertex_handle(h).idx());
        }
        return {{"labels", c.labels},
                {"value", c.value},
                {"cut_edges", c.cut_edges.size()},
                {"boundary", boundary},
                {"faces", c.faces},
                {"area", c.area},
                {"weight", to_string(o.weight)},
                {"graph", config.get_string("cut.graph")},
                {"seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count()}};
    }

    nlohmann::json segment(const nlohmann::json& body) {
        Config config = narrowed(base, segment_schema());
        if (body.contains("set")) apply_sets(config, body["set"]);
        if (config.get_string("cache.dir").empty() && config.get_bool("cache.enable")) {
            if (cache_dir.empty()) {
                cache_dir = fs::temp_directory_path() / fmt::format("skelseg-serve-{}", random_token().substr(0, 12));
                fs::create_directories(cache_dir);
            }
            config.set_from_string("cache.dir", cache_dir.string());
        }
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
    i.port = i.options.port == 0 ? i.http.bind_to_any_port(i.options.host)
                                 : (i.http.bind_to_port(i.options.host, i.options.port) ? i.options.port : -1);
    if (i.port < 0)
        throw InputError(fmt::format("cannot listen on {}:{} (in use, or not an address of this machine)",
                                     i.options.host, i.options.port));
    return i.port;
}

void SegmentServer::run() {
    impl_->http.listen_after_bind();
}

void SegmentServer::stop() {
    impl_->stopping.request();
    impl_->http.stop();
}

const std::string& SegmentServer::token() const {
    return impl_->token;
}

std::string SegmentServer::url() const {
    const std::string& host = impl_->options.host;
    const std::string shown = host.find(':') != std::string::npos ? "[" + host + "]" : host;
    return fmt::format("http://{}:{}/?token={}", shown, impl_->port, impl_->token);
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
