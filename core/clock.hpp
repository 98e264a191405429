#pragma once
//! The stages' wall-clock timing: one clock and one way to read seconds off it.

#include <chrono>

namespace skelseg {

//! The clock every stage times itself with.
using Clock = std::chrono::steady_clock;

//! Seconds from `start` to now.
inline double seconds_since(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

//! Seconds from `start` to `end`.
inline double seconds_between(Clock::time_point start, Clock::time_point end) {
    return std::chrono::duration<double>(end - start).count();
}

//! Seconds since this process started (Linux: /proc/self/stat's start time, to the kernel's clock
//! tick, 10 ms; 0 where it cannot be read): what a command spends before its own first timer,
//! loading libraries and reading its command line.
double process_age();

}  // namespace skelseg
