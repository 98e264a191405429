#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/interrupt.hpp"
#include "test_support.hpp"

#include <sys/wait.h>
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <vector>

using namespace skelseg;
using skelseg::test::TempDir;

TEST(AtomicFile, FailedWriteLeavesTheOldFileAndNoTemporary) {
    TempDir dir;
    write_text_atomically(dir / "out.txt", "old");
    EXPECT_THROW(write_atomically(dir / "out.txt",
                                  [](const std::filesystem::path& tmp) {
                                      skelseg::test::write_file(tmp, "half-writ");
                                      throw FileError("interrupted");
                                  }),
                 FileError);
    EXPECT_EQ(skelseg::test::read_file(dir / "out.txt"), "old");
    std::size_t files = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++files;
    EXPECT_EQ(files, 1u);
}

TEST(AtomicFile, CreatesMissingFolders) {
    TempDir dir;
    write_text_atomically(dir / "a/b/c.txt", "x");
    EXPECT_EQ(skelseg::test::read_file(dir / "a/b/c.txt"), "x");
}

TEST(AtomicFile, UnwritableTargetIsAFileError) {
    EXPECT_THROW(write_text_atomically("/proc/skelseg-cannot-write/x.txt", "x"), FileError);
}

// A signal while a file is being written: the handler removes the temporary, keeps the finished
// file, says so in one line and exits 128 + the signal (a child process, so that the test lives).
TEST(AtomicFile, AnInterruptionMidWriteLeavesOnlyFinishedFiles) {
    for (const int sig : {SIGINT, SIGTERM}) {
        TempDir dir;
        const auto err = dir / "stderr.txt";
        const pid_t child = ::fork();
        ASSERT_GE(child, 0);
        if (child == 0) {
            if (!std::freopen(err.c_str(), "w", stderr)) ::_exit(99);
            install_interrupt_handler();
            write_text_atomically(dir / "finished.txt", "done");
            write_atomically(dir / "partial.txt", [sig](const std::filesystem::path& tmp) {
                skelseg::test::write_file(tmp, "half-writ");
                ::raise(sig);
            });
            ::_exit(0);  // not reached
        }
        int status = 0;
        ASSERT_EQ(::waitpid(child, &status, 0), child);
        ASSERT_TRUE(WIFEXITED(status)) << "ended by signal " << WTERMSIG(status);
        EXPECT_EQ(WEXITSTATUS(status), 128 + sig);
        std::vector<std::string> names;
        for (const auto& e : std::filesystem::directory_iterator(dir.path()))
            names.push_back(e.path().filename().string());
        std::sort(names.begin(), names.end());
        EXPECT_EQ(names, (std::vector<std::string>{"finished.txt", "stderr.txt"}));
        const std::string message = skelseg::test::read_file(err);
        EXPECT_EQ(std::count(message.begin(), message.end(), '\n'), 1) << message;
        EXPECT_NE(message.find(sig == SIGINT ? "interrupted by SIGINT" : "interrupted by SIGTERM"), std::string::npos)
            << message;
    }
}
