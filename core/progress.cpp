#include "core/progress.hpp"

#include "core/interrupt.hpp"

#include <fmt/format.h>

#include <unistd.h>
#include <algorithm>
#include <cstdio>
#include <vector>

namespace skelseg {
namespace {
std::atomic<ProgressMode> g_mode{ProgressMode::Auto};
// The bars alive, latest last, for progress_snapshot().
std::mutex g_live_mutex;
std::vector<const Progress*> g_live;
std::atomic<std::uint64_t> g_started{0};
}  // namespace

ProgressSnapshot progress_snapshot() {
    const std::lock_guard lock(g_live_mutex);
    if (g_live.empty()) return {};
    return g_live.back()->snapshot();
}

ProgressSnapshot Progress::snapshot() const {
    return {stage_, std::min(done_.load(), total_), total_, serial_};
}

void Progress::set_mode(ProgressMode mode) {
    g_mode = mode;
}

bool Progress::enabled() {
    switch (g_mode.load()) {
        case ProgressMode::Always:
            return true;
        case ProgressMode::Never:
            return false;
        case ProgressMode::Auto:
            return ::isatty(STDERR_FILENO) == 1;
    }
    return false;
}

Progress::Progress(std::string stage, std::size_t total)
    : stage_(std::move(stage)),
      total_(total),
      serial_(++g_started),
      start_(std::chrono::steady_clock::now()),
      active_(enabled()) {
    throw_if_cancelled();
    const std::lock_guard lock(g_live_mutex);
    g_live.push_back(this);
}

Progress::~Progress() {
    {
        const std::lock_guard lock(g_live_mutex);
        g_live.erase(std::remove(g_live.begin(), g_live.end(), this), g_live.end());
    }
    if (active_ && drawn_) draw(true);
}

void Progress::advance(std::size_t n) {
    throw_if_cancelled();  // a computation's steps are where it can stop cleanly
    const std::size_t done = done_ += n;
    if (!active_) return;
    const auto ms =
        std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - start_).count();
    // Quiet for the first half second (fast stages print nothing), then ten updates a second.
    if (ms < 500 || ms - last_draw_ms_.load() < 100) return;
    std::unique_lock lock(mutex_, std::try_to_lock);
    if (!lock.owns_lock()) return;
    last_draw_ms_ = ms;
    (void)done;
    draw(false);
}

void Progress::draw(bool final) {
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const std::size_t done = std::min(done_.load(), total_);
    const double frac = total_ ? static_cast<double>(done) / static_cast<double>(total_) : 1.0;
    const int width = 30;
    const int filled = static_cast<int>(frac * width);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(width, '.');
    std::fputs(
        fmt::format("\r{:<18} [{}] {:5.1f}%  {:.1f}s{}", stage_, bar, 100.0 * frac, secs, final ? "\n" : "").c_str(),
        stderr);
    std::fflush(stderr);
    drawn_ = true;
}

}  // namespace skelseg
