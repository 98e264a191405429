#include "core/interrupt.hpp"

#include <tbb/task_arena.h>
#include <tbb/task_scheduler_observer.h>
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
// The interrupter of the computation the calling thread works for, if any.
thread_local const Interrupter* t_interrupter = nullptr;

// Gives each thread that joins the arena the arena's interrupter, and takes it back as it leaves.
class InterrupterObserver : public tbb::task_scheduler_observer {
public:
    InterrupterObserver(tbb::task_arena& arena, const Interrupter& interrupter)
        : tbb::task_scheduler_observer(arena), interrupter_(interrupter) {
        observe(true);
    }
    InterrupterObserver(const InterrupterObserver&) = delete;
    InterrupterObserver& operator=(const InterrupterObserver&) = delete;
    ~InterrupterObserver() override { observe(false); }
    void on_scheduler_entry(bool /*worker*/) override { t_interrupter = &interrupter_; }
    void on_scheduler_exit(bool /*worker*/) override { t_interrupter = nullptr; }

private:
    const Interrupter& interrupter_;
};
}  // namespace

void detail::run_in_interruptible_arena(Interrupter& interrupter, const std::function<void()>& body) {
    tbb::task_arena arena(tbb::this_task_arena::max_concurrency());
    arena.initialize();
    const InterrupterObserver observer(arena, interrupter);
    // The calling thread's own interrupter (an enclosing run_interruptible's) comes back once it
    // has left the arena, whose observer clears it on the way out.
    struct Restore {
        const Interrupter* outer;
        explicit Restore(const Interrupter* calling) : outer(calling) {}
        Restore(const Restore&) = delete;
        Restore& operator=(const Restore&) = delete;
        ~Restore() { t_interrupter = outer; }
    } const restore{t_interrupter};
    arena.execute([&] {
        t_interrupter = &interrupter;
        body();
    });
}

void throw_if_cancelled() {
    if (t_interrupter != nullptr && t_interrupter->requested()) throw Cancelled();
}

}  // namespace skelseg
