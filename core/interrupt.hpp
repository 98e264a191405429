#pragma once
//! Interruption: SIGINT and SIGTERM end the program at once, with one line on stderr and no
//! partial output. Files are written atomically (core/atomic_file); the temporary files in
//! flight are registered here and removed by the handler, so only finished files remain, and
//! `run` and `sweep`, which keep finished runs, resume where they stopped.

#include <filesystem>
#include <stdexcept>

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

//! Cooperative cancellation, for callers that cannot end the process as the handler does (the
//! Python module on Ctrl-C): sets or clears the process-wide request, which every running
//! computation sees at its next progress step.
void request_cancel(bool requested = true);
//! Whether a cancel is requested.
bool cancel_requested();
//! Throws Cancelled when a cancel is requested.
void throw_if_cancelled();

}  // namespace skelseg
