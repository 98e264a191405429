#pragma once
//! Interruption: SIGINT and SIGTERM end the program at once, with one line on stderr and no
//! partial output. Files are written atomically (core/atomic_file); the temporary files in
//! flight are registered here and removed by the handler, so only finished files remain, and
//! `run` and `sweep`, which keep finished runs, resume where they stopped.

#include <atomic>
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <type_traits>

namespace skelseg {

//! Installs the SIGINT/SIGTERM handler: it removes every registered temporary file, writes
//! "skelseg: interrupted by SIG…" to stderr and exits with 128 + the signal number.
void install_interrupt_handler();

//! A temporary file the handler removes if the program is interrupted while it exists.
//! Registration is lock-free; with every slot taken (more than 256 files in flight at once) the
//! file is not registered and an interruption may leave it behind.
class InterruptCleanup {
public:
    //! Registers `path` for removal on an interruption, until this object is destroyed.
    explicit InterruptCleanup(const std::filesystem::path& path);
    ~InterruptCleanup();
    InterruptCleanup(const InterruptCleanup&) = delete;
    InterruptCleanup& operator=(const InterruptCleanup&) = delete;

private:
    int slot_ = -1;
};

//! Thrown by the next progress step (core/progress) of any computation once a cancel is requested.
class Cancelled : public std::runtime_error {
public:
    Cancelled() : std::runtime_error("cancelled") {}
};

//! One computation's cancellation, for callers that cannot end the process as the handler does
//! (the Python module on Ctrl-C, a library caller running two computations): a computation run
//! by run_interruptible() throws Cancelled at its next progress step, on whichever thread it
//! takes, once request() is called; other computations run on.
class Interrupter {
public:
    //! Asks the computations this watches to stop.
    void request() noexcept { requested_.store(true, std::memory_order_relaxed); }
    //! Withdraws the request.
    void clear() noexcept { requested_.store(false, std::memory_order_relaxed); }
    //! Whether a stop is asked for.
    bool requested() const noexcept { return requested_.load(std::memory_order_relaxed); }

private:
    std::atomic<bool> requested_{false};
};

//! Runs f() watched by `interrupter`, in a TBB arena of its own (of the calling arena's
//! concurrency): every thread that works for f sees the interrupter, so every progress step of
//! f throws Cancelled once it is requested. Returns f's result; throws what f throws.
template <class F>
auto run_interruptible(Interrupter& interrupter, F&& f) -> decltype(f());

//! Throws Cancelled when the calling thread works for a computation whose interrupter is
//! requested (core/progress calls it at every step).
void throw_if_cancelled();

namespace detail {
//! Runs `body` in an arena whose threads see `interrupter` (run_interruptible's work).
void run_in_interruptible_arena(Interrupter& interrupter, const std::function<void()>& body);
}  // namespace detail

template <class F>
auto run_interruptible(Interrupter& interrupter, F&& f) -> decltype(f()) {
    using R = decltype(f());
    if constexpr (std::is_void_v<R>) {
        detail::run_in_interruptible_arena(interrupter, [&] { f(); });
    } else {
        std::optional<R> out;
        detail::run_in_interruptible_arena(interrupter, [&] { out.emplace(f()); });
        return std::move(*out);
    }
}

}  // namespace skelseg
