#include "core/interrupt.hpp"
#include "core/progress.hpp"

#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <thread>

using namespace skelseg;

namespace {

// A computation of `steps` progress steps in a parallel loop, each waiting until `go` is set
// (so that the other computation's request lands while this one is running); returns the steps
// done.
std::size_t steps_in_parallel(std::size_t steps, const std::atomic<bool>& go) {
    Progress progress("test", steps);
    std::atomic<std::size_t> done{0};
    tbb::parallel_for(std::size_t{0}, steps, [&](std::size_t) {
        while (!go) std::this_thread::yield();
        progress.advance();
        ++done;
    });
    return done;
}

}  // namespace

// Two computations at once, each with its interrupter: the one asked to stop throws Cancelled
// from its parallel loop's steps (on the worker threads as on its own), the other finishes.
TEST(Interrupter, StopsItsOwnComputationAndNotAnother) {
    Interrupter first, second;
    std::atomic<bool> go{false};
    std::atomic<int> first_outcome{0};  // 1 finished, 2 cancelled
    std::size_t second_done = 0;
    std::thread a([&] {
        try {
            run_interruptible(first, [&] { return steps_in_parallel(1000, go); });
            first_outcome = 1;
        } catch (const Cancelled&) {
            first_outcome = 2;
        }
    });
    std::thread b([&] {
        try {
            second_done = run_interruptible(second, [&] { return steps_in_parallel(1000, go); });
        } catch (const Cancelled&) {
            second_done = 0;  // stopped by the other's request
        }
    });
    first.request();
    go = true;
    a.join();
    b.join();
    EXPECT_EQ(first_outcome, 2);
    EXPECT_EQ(second_done, 1000u);
    EXPECT_FALSE(second.requested());
}

// Outside run_interruptible no interrupter is watching: the same steps run through, and a
// cleared interrupter lets its next computation run.
TEST(Interrupter, OnlyTheComputationsItRunsSeeIt) {
    Interrupter interrupter;
    interrupter.request();
    const std::atomic<bool> go{true};
    EXPECT_EQ(steps_in_parallel(100, go), 100u);
    EXPECT_THROW(run_interruptible(interrupter, [&] { return steps_in_parallel(100, go); }), Cancelled);
    interrupter.clear();
    EXPECT_EQ(run_interruptible(interrupter, [&] { return steps_in_parallel(100, go); }), 100u);
}

// A computation run inside another's: the inner one sees its own interrupter, and once it
// returns, the outer one's steps on the calling thread see the outer's again.
TEST(Interrupter, AnEnclosingComputationsInterrupterComesBack) {
    Interrupter outer, inner;
    const std::atomic<bool> go{true};
    run_interruptible(outer, [&] {
        EXPECT_EQ(run_interruptible(inner, [&] { return steps_in_parallel(100, go); }), 100u);
        Progress progress("test", 1);
        outer.request();
        EXPECT_THROW(progress.advance(), Cancelled);
    });
}
