#include "runners/http.hpp"

#include "core/errors.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <list>
#include <mutex>
#include <thread>
#include <variant>

namespace skelseg::http {

namespace {

using Clock = std::chrono::steady_clock;

char lower(char c) {
    return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c;
}

bool is_token_char(char c) {
    if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9')) return true;
    return std::string_view("!#$%&'*+-.^_`|~").find(c) != std::string_view::npos;
}

int hex_value(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

// %XX decoded, '+' as a space; nullopt for a malformed escape.
std::optional<std::string> percent_decode(std::string_view s) {
    std::string out;
    out.reserve(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '+') {
            out += ' ';
        } else if (s[i] == '%') {
            if (i + 2 >= s.size()) return std::nullopt;
            const int hi = hex_value(s[i + 1]), lo = hex_value(s[i + 2]);
            if (hi < 0 || lo < 0) return std::nullopt;
            out += static_cast<char>(hi * 16 + lo);
            i += 2;
        } else {
            out += s[i];
        }
    }
    return out;
}

std::string_view trim(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
    return s;
}

// Whether the comma-separated header value holds `token` (case-insensitive).
bool has_token(std::string_view value, std::string_view token) {
    while (!value.empty()) {
        const auto comma = value.find(',');
        std::string_view item = trim(value.substr(0, comma));
        if (item.size() == token.size() &&
            std::equal(item.begin(), item.end(), token.begin(), [](char a, char b) { return lower(a) == lower(b); }))
            return true;
        if (comma == std::string_view::npos) break;
        value.remove_prefix(comma + 1);
    }
    return false;
}

// A refusal of the head: the status and its one line.
struct Refusal {
    int status;
    std::string why;
};

// The head's lines (`head` without its closing blank line), split at CRLF.
std::vector<std::string_view> head_lines(std::string_view head) {
    std::vector<std::string_view> lines;
    while (true) {
        const auto at = head.find("\r\n");
        lines.push_back(head.substr(0, at));
        if (at == std::string_view::npos) return lines;
        head.remove_prefix(at + 2);
    }
}

bool is_control(char c) {
    return (static_cast<unsigned char>(c) < 0x20 && c != '\t') || c == 0x7f;
}

// The request line: method, target, version; the target's path and decoded query.
std::optional<Refusal> parse_request_line(std::string_view start, Request& r) {
    const auto sp1 = start.find(' '), sp2 = start.rfind(' ');
    if (sp1 == std::string_view::npos || sp1 == sp2 || start.find(' ', sp1 + 1) != sp2)
        return Refusal{400, "a malformed request line"};
    r.method = std::string(start.substr(0, sp1));
    r.target = std::string(start.substr(sp1 + 1, sp2 - sp1 - 1));
    r.version = std::string(start.substr(sp2 + 1));
    if (r.method.empty() || r.method.size() > 16 ||
        !std::all_of(r.method.begin(), r.method.end(), [](char c) { return c >= 'A' && c <= 'Z'; }))
        return Refusal{400, "a malformed request method"};
    if (r.target.empty() || r.target.front() != '/') return Refusal{400, "the request target is not a path"};
    if (r.version != "HTTP/1.1" && r.version != "HTTP/1.0")
        return Refusal{505, "only HTTP/1.1 and HTTP/1.0 are spoken"};
    const auto q = r.target.find('?');
    r.path = r.target.substr(0, q);
    if (q == std::string::npos) return std::nullopt;
    std::string_view query = std::string_view(r.target).substr(q + 1);
    while (!query.empty()) {
        const auto amp = query.find('&');
        const std::string_view item = query.substr(0, amp);
        const auto eq = item.find('=');
        auto key = percent_decode(item.substr(0, eq));
        auto value = percent_decode(eq == std::string_view::npos ? std::string_view() : item.substr(eq + 1));
        if (!key || !value) return Refusal{400, "a malformed %-escape in the query"};
        if (!key->empty()) r.query.emplace_back(std::move(*key), std::move(*value));
        if (amp == std::string_view::npos) break;
        query.remove_prefix(amp + 1);
    }
    return std::nullopt;
}

// The headers a request may hold once.
constexpr std::array<std::string_view, 8> kSingleHeaders = {"host",          "content-length", "content-type",
                                                            "authorization", "origin",         "transfer-encoding",
                                                            "expect",        "sec-fetch-site"};

// One header line, added to `r`.
std::optional<Refusal> parse_header_line(std::string_view line, Request& r) {
    if (line.empty() || line.front() == ' ' || line.front() == '\t')
        return Refusal{400, "a folded or empty header line"};
    const auto colon = line.find(':');
    if (colon == std::string_view::npos || colon == 0 ||
        !std::all_of(line.begin(), line.begin() + static_cast<std::ptrdiff_t>(colon), is_token_char))
        return Refusal{400, "a malformed header line"};
    std::string name(line.substr(0, colon));
    std::transform(name.begin(), name.end(), name.begin(), lower);
    const bool single = std::find(kSingleHeaders.begin(), kSingleHeaders.end(), name) != kSingleHeaders.end();
    if (single && r.header(name) != nullptr) return Refusal{400, fmt::format("two {} headers", name)};
    r.headers.emplace_back(std::move(name), std::string(trim(line.substr(colon + 1))));
    return std::nullopt;
}

// Parses the request line and header lines (`head` without its closing blank line).
std::optional<Refusal> parse_head(std::string_view head, const Limits& limits, Request& r) {
    const std::vector<std::string_view> lines = head_lines(head);
    if (lines.size() - 1 > limits.max_header_lines)
        return Refusal{431, fmt::format("more than {} header lines", limits.max_header_lines)};
    if (std::any_of(head.begin(), head.end(), [](char c) { return is_control(c) && c != '\r' && c != '\n'; }) ||
        std::any_of(lines.begin(), lines.end(),
                    [](std::string_view l) { return l.find_first_of("\r\n") != std::string_view::npos; }))
        return Refusal{400, "a control byte in the request head"};
    if (auto bad = parse_request_line(lines.front(), r)) return bad;
    for (std::size_t i = 1; i < lines.size(); ++i)
        if (auto bad = parse_header_line(lines[i], r)) return bad;
    if (r.version == "HTTP/1.1" && r.header("host") == nullptr) return Refusal{400, "no Host header"};
    return std::nullopt;
}

// The framing of a checked head: the body's length, or a refusal.
std::variant<std::size_t, Refusal> body_length(const Request& r, const Limits& limits) {
    if (r.header("transfer-encoding") != nullptr)
        return Refusal{411, "a body must come with Content-Length (Transfer-Encoding is not read)"};
    const std::string* length = r.header("content-length");
    if (length == nullptr) return std::size_t{0};
    if (length->empty() || length->size() > 19 ||
        !std::all_of(length->begin(), length->end(), [](char c) { return c >= '0' && c <= '9'; }))
        return Refusal{400, "a malformed Content-Length"};
    const auto n = std::stoull(*length);
    if (n > limits.max_body)
        return Refusal{413,
                       fmt::format("the request body, {} bytes, is over the limit of {} bytes", n, limits.max_body)};
    return static_cast<std::size_t>(n);
}

std::string status_and_headers(const Response& r, const std::vector<std::pair<std::string, std::string>>& common,
                               bool close) {
    std::string h = fmt::format("HTTP/1.1 {} {}\r\nContent-Type: {}\r\nContent-Length: {}\r\n", r.status,
                                reason(r.status), r.content_type, r.body->size());
    for (const auto* list : {&common, &r.headers})
        for (const auto& [name, value] : *list) {
            SKELSEG_ASSERT(value.find_first_of("\r\n") == std::string::npos, "a header value holds a line break");
            h.append(name).append(": ").append(value).append("\r\n");
        }
    h += close ? "Connection: close\r\n\r\n" : "Connection: keep-alive\r\n\r\n";
    return h;
}

enum class Phase { Head, Body, Handling, Writing, Closing };

struct Connection {
    int fd = -1;
    std::uint64_t id = 0;
    Phase phase = Phase::Head;
    Clock::time_point since;     // when the current head began to be awaited
    Clock::time_point deadline;  // of the current phase (none while Handling)
    std::string in;              // read and not yet consumed
    Request request;             // the head being completed by its body
    std::size_t body = 0;        // the body's length
    bool keep_alive = false;
    std::string out;                              // status line and headers
    std::shared_ptr<const std::string> out_body;  // the answer's body
    std::size_t written = 0;                      // of out + *out_body
    bool close_after = false;
    std::size_t drained = 0;  // Closing: bytes read and dropped
};

struct Job {
    std::uint64_t id = 0;
    Request request;
};

struct Done {
    std::uint64_t id = 0;
    Response response;
};

}  // namespace

const std::string* Request::header(std::string_view name) const {
    for (const auto& [k, v] : headers)
        if (k == name) return &v;
    return nullptr;
}

const std::string* Request::param(std::string_view key) const {
    for (const auto& [k, v] : query)
        if (k == key) return &v;
    return nullptr;
}

Response error(int status, std::string_view message) {
    Response r;
    r.status = status;
    const std::string line = one_line(message.substr(0, message.find('\n')));
    r.body = std::make_shared<const std::string>(
        nlohmann::json{{"error", line}}.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
    return r;
}

std::string_view reason(int status) {
    switch (status) {
        case 100:
            return "Continue";
        case 200:
            return "OK";
        case 400:
            return "Bad Request";
        case 403:
            return "Forbidden";
        case 404:
            return "Not Found";
        case 405:
            return "Method Not Allowed";
        case 408:
            return "Request Timeout";
        case 411:
            return "Length Required";
        case 413:
            return "Content Too Large";
        case 415:
            return "Unsupported Media Type";
        case 417:
            return "Expectation Failed";
        case 431:
            return "Request Header Fields Too Large";
        case 500:
            return "Internal Server Error";
        case 503:
            return "Service Unavailable";
        case 505:
            return "HTTP Version Not Supported";
        default:
            return "Unknown";
    }
}

std::string percent_encode(std::string_view text) {
    std::string out;
    for (const char c : text) {
        const bool plain = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
                           c == '.' || c == '_' || c == '~';
        out += plain ? std::string(1, c) : fmt::format("%{:02X}", static_cast<unsigned char>(c));
    }
    return out;
}

struct Server::Impl {
    Limits limits;
    Check check;
    Handler handler;
    std::vector<std::pair<std::string, std::string>> common;

    int listener = -1;
    int wake = -1;  // an eventfd: stop() and finished handlers wake the loop
    std::atomic<bool> stopping{false};
    std::list<Connection> connections;
    std::uint64_t next_id = 1;

    std::mutex mutex;  // jobs, done, quit
    std::condition_variable ready;
    std::deque<Job> jobs;
    std::vector<Done> done;
    bool quit = false;
    std::vector<std::thread> threads;

    Impl(Limits l, Check c, Handler h, std::vector<std::pair<std::string, std::string>> headers)
        : limits(l), check(std::move(c)), handler(std::move(h)), common(std::move(headers)) {
        wake = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
        if (wake < 0) throw InputError(fmt::format("cannot make an eventfd: {}", std::strerror(errno)));
    }

    ~Impl() {
        for (auto& c : connections) ::close(c.fd);
        if (listener >= 0) ::close(listener);
        ::close(wake);
    }

    void poke() const {
        const std::uint64_t one = 1;
        [[maybe_unused]] const auto n = ::write(wake, &one, sizeof one);
    }

    void work() {
        while (true) {
            Job job;
            {
                std::unique_lock<std::mutex> lock(mutex);
                ready.wait(lock, [&] { return quit || !jobs.empty(); });
                if (jobs.empty()) return;
                job = std::move(jobs.front());
                jobs.pop_front();
            }
            Response r;
            try {
                r = handler(job.request);
            } catch (const std::exception& e) {
                r = error(500, e.what());
            } catch (...) {
                r = error(500, "internal error");
            }
            {
                const std::lock_guard<std::mutex> lock(mutex);
                done.push_back({job.id, std::move(r)});
            }
            poke();
        }
    }

    // Queues an answer on `c` (and, with `close`, the connection's end after it).
    void answer(Connection& c, const Response& r, bool close) {
        c.close_after = close || !c.keep_alive || stopping;
        c.out = status_and_headers(r, common, c.close_after);
        c.out_body = r.body;
        c.written = 0;
        c.phase = Phase::Writing;
        c.deadline = Clock::now() + limits.write_timeout;
        flush(c);
    }

    void refuse(Connection& c, int status, const std::string& why) { answer(c, error(status, why), true); }

    void close_now(Connection& c) {
        if (c.fd >= 0) ::close(c.fd);
        c.fd = -1;
    }

    // Writes what the socket takes now.
    void flush(Connection& c) {
        const std::size_t total = c.out.size() + c.out_body->size();
        while (c.written < total) {
            const bool in_head = c.written < c.out.size();
            const char* p = in_head ? c.out.data() + c.written : c.out_body->data() + (c.written - c.out.size());
            const std::size_t n = in_head ? c.out.size() - c.written : total - c.written;
            const ssize_t k = ::send(c.fd, p, n, MSG_NOSIGNAL | MSG_DONTWAIT);
            if (k < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return;
            if (k < 0 && errno == EINTR) continue;
            if (k <= 0) return close_now(c);
            c.written += static_cast<std::size_t>(k);
        }
        if (c.close_after) {
            // The peer may still be sending what we will not read: stop writing, drop its bytes for
            // a moment, so that it reads the answer before the connection closes.
            ::shutdown(c.fd, SHUT_WR);
            c.phase = Phase::Closing;
            c.deadline = Clock::now() + std::chrono::milliseconds(1000);
            return;
        }
        c.phase = Phase::Head;
        c.request = Request{};
        c.since = Clock::now();
        c.deadline = c.since + limits.head_timeout;
        advance(c);  // a pipelined request may be read already
    }

    // Reads what the socket has, up to `cap` bytes in `c.in`; false when the peer closed or failed.
    bool fill(Connection& c, std::size_t cap) {
        char buffer[16384];
        while (c.in.size() < cap) {
            const ssize_t k = ::recv(c.fd, buffer, std::min(sizeof buffer, cap - c.in.size()), MSG_DONTWAIT);
            if (k < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return true;
            if (k < 0 && errno == EINTR) continue;
            if (k <= 0) return false;
            c.in.append(buffer, static_cast<std::size_t>(k));
        }
        return true;
    }

    void dispatch(Connection& c) {
        c.phase = Phase::Handling;
        {
            const std::lock_guard<std::mutex> lock(mutex);
            jobs.push_back({c.id, std::move(c.request)});
        }
        c.request = Request{};
        ready.notify_one();
    }

    // Parses and checks a whole head in `c.in` (none yet: waits; over its limit: 431), then
    // awaits its body.
    void take_head(Connection& c) {
        const auto end = c.in.find("\r\n\r\n");
        if (end == std::string::npos || end + 4 > limits.max_head) {
            if (c.in.size() > limits.max_head)
                refuse(c, 431, fmt::format("the request head is over the limit of {} bytes", limits.max_head));
            return;
        }
        Request r;
        if (const auto bad = parse_head(std::string_view(c.in).substr(0, end), limits, r))
            return refuse(c, bad->status, bad->why);
        c.in.erase(0, end + 4);
        const std::string* connection = r.header("connection");
        c.keep_alive = r.version == "HTTP/1.1" && !(connection != nullptr && has_token(*connection, "close"));
        std::optional<Response> refused;
        try {
            refused = check(r);
        } catch (const std::exception& e) {
            refused = error(500, e.what());
        }
        if (refused) return answer(c, *refused, true);
        const auto framing = body_length(r, limits);
        if (const auto* bad = std::get_if<Refusal>(&framing)) return refuse(c, bad->status, bad->why);
        c.body = std::get<std::size_t>(framing);
        if (const std::string* expect = r.header("expect")) {
            if (!has_token(*expect, "100-continue")) return refuse(c, 417, "only Expect: 100-continue is met");
            static constexpr std::string_view kContinue = "HTTP/1.1 100 Continue\r\n\r\n";
            if (c.body > c.in.size() && ::send(c.fd, kContinue.data(), kContinue.size(), MSG_NOSIGNAL | MSG_DONTWAIT) !=
                                            static_cast<ssize_t>(kContinue.size()))
                return close_now(c);
        }
        c.request = std::move(r);
        c.phase = Phase::Body;
        c.deadline = Clock::now() + limits.body_timeout;
    }

    // Moves `c` on with the bytes it holds: a head parsed and checked, a body completed.
    void advance(Connection& c) {
        if (c.phase == Phase::Head) take_head(c);
        if (c.phase == Phase::Body && c.in.size() >= c.body) {
            c.request.body = c.in.substr(0, c.body);
            c.in.erase(0, c.body);
            dispatch(c);
        }
    }

    void on_readable(Connection& c) {
        switch (c.phase) {
            case Phase::Head:
                // Beyond the head's limit by one byte is enough to refuse it.
                if (!fill(c, limits.max_head + 1)) return close_now(c);
                return advance(c);
            case Phase::Body:
                if (!fill(c, c.body)) return close_now(c);
                return advance(c);
            case Phase::Closing: {
                const std::size_t before = c.in.size();
                const bool open = fill(c, before + 65536);
                c.drained += c.in.size() - before;
                c.in.clear();
                // Up to a whole allowed request: a client that sends its body before it reads reads the answer.
                if (!open || c.drained > limits.max_body + limits.max_head) close_now(c);
                return;
            }
            default:
                return;
        }
    }

    void on_deadline(Connection& c) {
        if (c.phase == Phase::Head && !c.in.empty())
            return refuse(c, 408,
                          fmt::format("the request head did not arrive within {} ms", limits.head_timeout.count()));
        if (c.phase == Phase::Body)
            return refuse(c, 408,
                          fmt::format("the request body did not arrive within {} ms", limits.body_timeout.count()));
        close_now(c);  // an idle connection, an answer not read in time, or a closing one
    }

    void accept_all() {
        while (true) {
            const int fd = ::accept4(listener, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
            if (fd < 0) return;  // EAGAIN, or a connection that went away before it was taken
            const int one = 1;
            ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
            if (connections.size() >= limits.max_connections) {
                // The head awaited longest gives its slot; with none, the newcomer is turned away.
                auto slowest = connections.end();
                for (auto it = connections.begin(); it != connections.end(); ++it)
                    if (it->phase == Phase::Head && (slowest == connections.end() || it->since < slowest->since))
                        slowest = it;
                if (slowest == connections.end()) {
                    const Response refusal = error(503, "too many connections");
                    const std::string busy = status_and_headers(refusal, common, true) + *refusal.body;
                    [[maybe_unused]] const auto n = ::send(fd, busy.data(), busy.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
                    ::close(fd);
                    continue;
                }
                ::close(slowest->fd);
                connections.erase(slowest);
            }
            Connection c;
            c.fd = fd;
            c.id = next_id++;
            c.since = Clock::now();
            c.deadline = c.since + limits.head_timeout;
            connections.push_back(std::move(c));
        }
    }

    void take_done() {
        std::vector<Done> finished;
        {
            const std::lock_guard<std::mutex> lock(mutex);
            finished.swap(done);
        }
        for (auto& d : finished)
            for (auto& c : connections)
                if (c.id == d.id && c.fd >= 0 && c.phase == Phase::Handling) answer(c, d.response, false);
    }

    // The sockets to wait on, each connection's for what its phase waits for; returns the wait
    // in milliseconds, to the nearest deadline.
    int watch(std::vector<pollfd>& fds, std::vector<Connection*>& of) {
        fds.assign({{wake, POLLIN, 0}, {listener, POLLIN, 0}});
        of.assign(2, nullptr);
        auto next = Clock::now() + std::chrono::milliseconds(500);
        for (auto& c : connections) {
            short events = 0;
            if (c.phase == Phase::Head || c.phase == Phase::Body || c.phase == Phase::Closing) events = POLLIN;
            if (c.phase == Phase::Writing) events = POLLOUT;
            fds.push_back({c.fd, events, 0});
            of.push_back(&c);
            if (c.phase != Phase::Handling) next = std::min(next, c.deadline);
        }
        const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(next - Clock::now()).count();
        return static_cast<int>(std::clamp<long long>(wait + 1, 0, 500));
    }

    void serve_ready(const std::vector<pollfd>& fds, const std::vector<Connection*>& of) {
        for (std::size_t i = 2; i < fds.size(); ++i) {
            Connection& c = *of[i];
            const short events = fds[i].revents;
            if (c.fd < 0 || events == 0) continue;
            if (events & POLLIN)
                on_readable(c);
            else if ((events & POLLOUT) && c.phase == Phase::Writing)
                flush(c);
            else if (events & (POLLERR | POLLHUP | POLLNVAL))
                close_now(c);
        }
        const auto now = Clock::now();
        for (auto& c : connections)
            if (c.fd >= 0 && c.phase != Phase::Handling && c.deadline <= now) on_deadline(c);
        connections.remove_if([](const Connection& c) { return c.fd < 0; });
    }

    void loop() {
        std::vector<pollfd> fds;
        std::vector<Connection*> of;
        while (!stopping) {
            const int wait = watch(fds, of);
            if (::poll(fds.data(), fds.size(), wait) < 0 && errno != EINTR)
                throw InputError(fmt::format("poll failed: {}", std::strerror(errno)));
            if (stopping) break;
            if (fds[0].revents & POLLIN) {
                std::uint64_t count = 0;
                [[maybe_unused]] const auto k = ::read(wake, &count, sizeof count);
            }
            take_done();
            serve_ready(fds, of);
            if (fds[1].revents & POLLIN) accept_all();
        }
    }
};

Server::Server(Limits limits, Check check, Handler handler,
               std::vector<std::pair<std::string, std::string>> common_headers)
    : impl_(std::make_unique<Impl>(limits, std::move(check), std::move(handler), std::move(common_headers))) {}

Server::~Server() = default;

int Server::bind(const std::string& host, int port) {
    auto& i = *impl_;
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
    addrinfo* found = nullptr;
    const std::string service = std::to_string(port);
    if (const int rc = ::getaddrinfo(host.c_str(), service.c_str(), &hints, &found); rc != 0)
        throw InputError(fmt::format("cannot listen on {}:{}: {}", host, port, ::gai_strerror(rc)));
    std::string why = "no address";
    for (const addrinfo* a = found; a != nullptr && i.listener < 0; a = a->ai_next) {
        const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
        if (fd < 0) {
            why = std::strerror(errno);
            continue;
        }
        // SO_REUSEADDR (a restart need not wait for TIME_WAIT) but not SO_REUSEPORT: on Linux a port
        // with a listening socket cannot be bound again, so a second server fails here.
        const int one = 1;
        ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
        if (::bind(fd, a->ai_addr, a->ai_addrlen) == 0 && ::listen(fd, 128) == 0) {
            i.listener = fd;
        } else {
            why = std::strerror(errno);
            ::close(fd);
        }
    }
    ::freeaddrinfo(found);
    if (i.listener < 0) throw InputError(fmt::format("cannot listen on {}:{}: {}", host, port, why));
    sockaddr_storage bound{};
    socklen_t length = sizeof bound;
    ::getsockname(i.listener, reinterpret_cast<sockaddr*>(&bound), &length);
    return bound.ss_family == AF_INET6 ? ntohs(reinterpret_cast<const sockaddr_in6*>(&bound)->sin6_port)
                                       : ntohs(reinterpret_cast<const sockaddr_in*>(&bound)->sin_port);
}

void Server::run() {
    auto& i = *impl_;
    SKELSEG_ASSERT(i.listener >= 0, "run() before bind()");
    for (int t = 0; t < std::max(1, i.limits.handler_threads); ++t) i.threads.emplace_back([&i] { i.work(); });
    std::exception_ptr failed;
    try {
        i.loop();
    } catch (...) {
        failed = std::current_exception();
    }
    {
        const std::lock_guard<std::mutex> lock(i.mutex);
        i.quit = true;
        i.jobs.clear();
    }
    i.ready.notify_all();
    for (auto& t : i.threads) t.join();  // the caller has asked their computations to stop
    i.threads.clear();
    i.take_done();  // their answers ("cancelled"), as far as the sockets take them now
    for (auto& c : i.connections) i.close_now(c);
    i.connections.clear();
    if (failed) std::rethrow_exception(failed);
}

void Server::stop() {
    impl_->stopping = true;
    impl_->poke();
}

}  // namespace skelseg::http
