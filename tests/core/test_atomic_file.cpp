#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "test_support.hpp"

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
