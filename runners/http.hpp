#pragma once
//! A small HTTP/1.1 server for `skelseg serve`, built so that no client can exhaust it.
//!
//! One thread owns every socket and never blocks on one: it accepts, reads each request's head
//! and body into bounded buffers, and writes answers, all non-blocking under deadlines. A request
//! reaches the handler threads only when it is whole. So a client that sends slowly, or not at
//! all, holds one connection slot until its deadline and no thread; at the slot limit the
//! longest-waiting unfinished head gives its slot to the newcomer. Before any body byte is read,
//! the head passes the size limits, the framing rules (a body has a Content-Length within
//! `max_body`; `Transfer-Encoding` is refused) and the caller's check (token, Host, Origin, route,
//! content type), so a refused request costs its head and nothing more.
//!
//! Every answer, errors included, carries the caller's common headers; every error this layer
//! makes is `{"error": "one line"}` (valid JSON whatever bytes the request held).

#include <chrono>
#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace skelseg::http {

//! The bounds on every client (defaults fit a loopback server of one user).
struct Limits {
    std::size_t max_head = 16u << 10;   //!< request line and headers, bytes (more: 431)
    std::size_t max_header_lines = 64;  //!< header lines (more: 431)
    std::size_t max_body = 8u << 20;    //!< a body's Content-Length (more: 413)
    std::size_t max_connections = 64;   //!< open connections; a newcomer beyond takes the slowest head's slot
    //! From a connection's start (or its previous answer) to the end of the head; then dropped.
    std::chrono::milliseconds head_timeout{3000};
    //! From the end of the head to the end of the body.
    std::chrono::milliseconds body_timeout{10000};
    //! To write one answer.
    std::chrono::milliseconds write_timeout{30000};
    int handler_threads = 4;  //!< requests handled at once (each whole before it is handled)
};

//! A request: the head as sent (header names in lower case), the decoded query, the body.
struct Request {
    std::string method;                                        //!< "GET", "POST", ...
    std::string target;                                        //!< as sent: path and query
    std::string path;                                          //!< the target before '?', as sent (not decoded)
    std::string version;                                       //!< "HTTP/1.1" or "HTTP/1.0"
    std::vector<std::pair<std::string, std::string>> headers;  //!< names lower case, values trimmed
    std::vector<std::pair<std::string, std::string>> query;    //!< percent-decoded key, value pairs
    std::string body;                                          //!< empty while the head is checked

    //! The value of the header `name` (lower case), or nullptr.
    const std::string* header(std::string_view name) const;
    //! The value of the query parameter `key`, or nullptr.
    const std::string* param(std::string_view key) const;
};

//! An answer. The body is shared so that a large one held by many slow readers is held once.
struct Response {
    int status = 200;                               //!< the status code
    std::string content_type = "application/json";  //!< the Content-Type header's value
    std::shared_ptr<const std::string> body = std::make_shared<const std::string>();  //!< the bytes sent
    std::vector<std::pair<std::string, std::string>> headers;                         //!< besides the common ones
};

//! `{"error": message}` with `status`; the message cut at its first newline, its bytes that are
//! not valid UTF-8 replaced, so the answer is valid JSON whatever the request held.
Response error(int status, std::string_view message);
//! The text of a status code ("Not Found"); "Unknown" for a code it does not know.
std::string_view reason(int status);
//! `text` with every byte outside [A-Za-z0-9-._~] as %XX.
std::string percent_encode(std::string_view text);

//! The server. The check sees each head (no body yet) and refuses it by returning an answer; the
//! handler answers whole requests, on one of `handler_threads` threads. Both may throw: an
//! exception becomes a 500 with its message.
class Server {
public:
    //! Sees a head (the body not read yet): an answer refuses the request, nullopt lets it on.
    using Check = std::function<std::optional<Response>(const Request& head)>;
    //! Answers a whole request.
    using Handler = std::function<Response(const Request& request)>;

    //! A server of these limits, check and handler; `common_headers` go on every answer.
    Server(Limits limits, Check check, Handler handler,
           std::vector<std::pair<std::string, std::string>> common_headers);
    ~Server();
    Server(const Server&) = delete;
    Server& operator=(const Server&) = delete;

    //! Listens on host:port (0: any free port), exclusively: a port another socket listens on is
    //! an InputError. Returns the port.
    int bind(const std::string& host, int port);
    //! Serves until stop(); then waits for the handlers running, writes what they answer as far
    //! as the sockets take it at once, and closes every connection.
    void run();
    //! Makes run() return within its next wake-up (milliseconds); safe from any thread.
    void stop();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace skelseg::http
