#pragma once
//! `skelseg serve`: a local HTTP server for one mesh (or the mesh of a segment folder) with the
//! interactive page (brush source and sink on the surface, see the min cut; run the short-cut
//! segmentation) and the JSON API the page and scripts use (docs/serve.md):
//!   GET  /              the page (three.js inlined)
//!   GET  /api/mesh      {"name", "vertices": [x, y, z, ...], "faces": [a, b, c, ...], "labels"?}
//!   POST /api/cut       {"source": [v...], "sink": [v...], "weight": "RM", "graph": "vertices", "set"?: {}}
//!                       → {"labels", "value", "cut_edges", "boundary": [v0, v1, ...], "faces", "area", "seconds"}
//!   POST /api/segment   {"set": {"key": value}} → {"labels", "parts", "palette", "report"}
//!   GET  /api/progress  {"busy", "stage", "done", "total", "fraction"} (`?wait=1`: after 0.2 s)
//! Each head is checked before any body byte is read (runners/http.hpp): the Host this server
//! answers to, no other origin, the token (`?token=` or `Authorization: Bearer`), a known route,
//! `Content-Type: application/json` on POST, a Content-Length within kServeMaxBody. A request
//! sets only method keys (a machine key, ParamSpec::machine, is refused) and no grid finer than
//! the server's voxel.max_resolution. One computation runs at a time (another gets 503); errors
//! are JSON {"error": one line} with a 4xx (5xx: busy, or an internal failure) status.

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace skelseg {

//! The largest request body the server reads (bytes): 8 MiB, terminals for a few hundred
//! thousand vertices.
inline constexpr std::size_t kServeMaxBody = 8u << 20;

//! The shortest token `--token` may give (the default is 32 random hex digits).
inline constexpr std::size_t kServeMinToken = 16;

//! What `skelseg serve` listens on and starts from.
struct ServeOptions {
    std::string host = "127.0.0.1";               //!< the address to listen on (loopback unless told)
    int port = 8765;                              //!< 0: any free port
    std::optional<std::filesystem::path> config;  //!< a TOML file of segment and cut parameters
    std::vector<std::string> sets;                //!< key=value overrides, after the file
    std::optional<std::string> token;             //!< the token to require (default: a random one)
    std::size_t max_body = kServeMaxBody;         //!< request bodies beyond this get 413
};

//! The server of one mesh. The constructor loads the mesh (a mesh file, or a segment folder's
//! input as its report.json names it, with its labels and config) and checks the parameters;
//! bind() takes the port; run() serves until stop() (from any thread or a signal's watcher).
class SegmentServer {
public:
    //! Loads `input` (a mesh file or a segment folder) and checks `options`' parameters; throws
    //! InputError (ConfigError) with the command line's one-line message.
    SegmentServer(const std::filesystem::path& input, ServeOptions options);
    ~SegmentServer();
    SegmentServer(const SegmentServer&) = delete;
    SegmentServer& operator=(const SegmentServer&) = delete;

    //! Binds host:port (throws InputError when it cannot); returns the port bound.
    int bind();
    //! Serves until stop(); returns once the listening socket is closed.
    void run();
    //! Stops run() and the computation in flight (it throws Cancelled at its next progress
    //! step); safe from any thread.
    void stop();

    //! The token every request must carry.
    const std::string& token() const;
    //! The page's address with the token: http://HOST:PORT/?token=T.
    std::string url() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

//! `skelseg serve INPUT`: binds, prints the start line (and a warning line for a host other than
//! loopback), serves until SIGINT or SIGTERM, and returns 0.
int run_serve(const std::filesystem::path& input, ServeOptions options);

}  // namespace skelseg
