#pragma once
//! A progress indicator on stderr for stages that can take more than a second.
//!
//! Shown only when stderr is a terminal, or when forced (`--progress`); never with `--quiet`.
//! Thread-safe: parallel loops call advance() from any thread.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>

namespace skelseg {

enum class ProgressMode { Auto, Always, Never };

class Progress {
public:
    //! Sets the process-wide mode (the command line does this once).
    static void set_mode(ProgressMode mode);
    static bool enabled();

    Progress(std::string stage, std::size_t total);
    ~Progress();
    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;

    void advance(std::size_t n = 1);

private:
    void draw(bool final);

    std::string stage_;
    std::size_t total_;
    std::atomic<std::size_t> done_{0};
    std::chrono::steady_clock::time_point start_;
    std::atomic<long long> last_draw_ms_{-1000};
    std::mutex mutex_;
    bool active_;
    bool drawn_ = false;
};

}  // namespace skelseg
