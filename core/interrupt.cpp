#include "core/interrupt.hpp"

#include <unistd.h>
#include <array>
#include <atomic>
#include <csignal>
#include <cstring>

namespace skelseg {
namespace {

// A slot is free (0), being filled or emptied (1), or holds a path the handler removes (2).
// Only async-signal-safe calls (unlink, write, _exit) and lock-free atomics run in the handler.
constexpr std::size_t kSlots = 256, kPathBytes = 4096;
struct Slot {
    std::atomic<int> state{0};
    char path[kPathBytes] = {};
};
std::array<Slot, kSlots> slots;
static_assert(std::atomic<int>::is_always_lock_free);

void write_all(const char* s) {
    std::size_t n = std::strlen(s);
    while (n > 0) {
        const ssize_t w = ::write(STDERR_FILENO, s, n);
        if (w <= 0) return;
        s += w;
        n -= static_cast<std::size_t>(w);
    }
}

extern "C" void on_interrupt(int sig) {
    for (auto& s : slots)
        if (s.state.load(std::memory_order_acquire) == 2) ::unlink(s.path);
    write_all(sig == SIGINT ? "skelseg: interrupted by SIGINT; finished outputs are kept, partial ones removed\n"
                            : "skelseg: interrupted by SIGTERM; finished outputs are kept, partial ones removed\n");
    ::_exit(128 + sig);
}

}  // namespace

void install_interrupt_handler() {
    struct sigaction sa {};
    sa.sa_handler = on_interrupt;
    sigemptyset(&sa.sa_mask);
    sigaddset(&sa.sa_mask, SIGINT);
    sigaddset(&sa.sa_mask, SIGTERM);
    sa.sa_flags = 0;
    ::sigaction(SIGINT, &sa, nullptr);
    ::sigaction(SIGTERM, &sa, nullptr);
}

InterruptCleanup::InterruptCleanup(const std::filesystem::path& path) {
    const std::string p = std::filesystem::absolute(path).string();
    if (p.size() >= kPathBytes) return;
    for (std::size_t i = 0; i < kSlots; ++i) {
        int expected = 0;
        if (!slots[i].state.compare_exchange_strong(expected, 1, std::memory_order_acq_rel)) continue;
        std::memcpy(slots[i].path, p.c_str(), p.size() + 1);
        slots[i].state.store(2, std::memory_order_release);
        slot_ = static_cast<int>(i);
        return;
    }
}

InterruptCleanup::~InterruptCleanup() {
    if (slot_ >= 0) slots[static_cast<std::size_t>(slot_)].state.store(0, std::memory_order_release);
}

namespace {
std::atomic<bool> g_cancel{false};
}

void request_cancel(bool requested) {
    g_cancel = requested;
}

bool cancel_requested() {
    return g_cancel.load(std::memory_order_relaxed);
}

void throw_if_cancelled() {
    if (cancel_requested()) throw Cancelled();
}

}  // namespace skelseg
