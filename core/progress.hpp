#pragma once
//! A progress indicator on stderr for stages that can take more than a second.
//!
//! Shown only when stderr is a terminal, or when forced (`--progress`); never with `--quiet`.
//! Thread-safe: parallel loops call advance() from any thread.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <string>

namespace skelseg {

//! When progress bars are drawn: on a terminal (Auto), always, or never.
enum class ProgressMode { Auto, Always, Never };

//! What the latest bar still running has done (`skelseg serve` reports it; counted whether or
//! not bars are drawn). An empty stage: no bar is running.
struct ProgressSnapshot {
    std::string stage;      //!< the stage's name
    std::size_t done = 0;   //!< steps done, at most the total
    std::size_t total = 0;  //!< the stage's steps
    //! The bar's number among those this process started (1 for the first; 0: no bar), so that a
    //! reader can tell a new bar of the same stage from the one it saw before.
    std::uint64_t serial = 0;
};
//! The latest started Progress still alive: its stage, steps done and total.
ProgressSnapshot progress_snapshot();

//! A progress bar of one stage on stderr; each step is also where a requested cancel is seen.
class Progress {
public:
    //! Sets the process-wide mode (the command line does this once).
    static void set_mode(ProgressMode mode);
    //! Whether bars are drawn in the current mode.
    static bool enabled();

    //! A bar for `stage` of `total` steps.
    Progress(std::string stage, std::size_t total);
    ~Progress();
    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;

    //! `n` more steps done; throws Cancelled when a cancel is requested.
    void advance(std::size_t n = 1);
    //! Its stage, steps done (at most the total) and total.
    ProgressSnapshot snapshot() const;

private:
    void draw(bool final);

    std::string stage_;
    std::size_t total_;
    std::uint64_t serial_;
    std::atomic<std::size_t> done_{0};
    std::chrono::steady_clock::time_point start_;
    std::atomic<long long> last_draw_ms_{-1000};
    std::mutex mutex_;
    bool active_;
    bool drawn_ = false;
};

}  // namespace skelseg
