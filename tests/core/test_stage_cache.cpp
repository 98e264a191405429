#include "core/stage_cache.hpp"
#include "test_support.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>

using namespace skelseg;
namespace fs = std::filesystem;

namespace {

CacheKey key_of(std::string_view s) {
    CacheKeyBuilder b;
    b.text(s);
    return b.key();
}

fs::path only_entry(const fs::path& dir) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path());
    EXPECT_EQ(files.size(), 1u);
    return files.empty() ? fs::path() : files.front();
}

}  // namespace

// Keys follow every byte of what they are built from, and the boundaries between strings.
TEST(StageCache, KeysDependOnEveryPartInOrder) {
    CacheKeyBuilder ab, a_b, ba;
    ab.text("ab").text("c");
    a_b.text("a").text("bc");
    ba.text("c").text("ab");
    EXPECT_FALSE(ab.key() == a_b.key());
    EXPECT_FALSE(ab.key() == ba.key());
    EXPECT_TRUE(key_of("x") == key_of("x"));
    EXPECT_EQ(key_of("x").hex().size(), 32u);
}

TEST(StageCache, APayloadComesBackOnlyUnderItsStageAndKey) {
    test::TempDir dir;
    StageCache cache(dir / "c", 1 << 20);
    EXPECT_FALSE(cache.get("level", key_of("a")));  // nothing yet, and no folder made
    EXPECT_FALSE(fs::exists(dir / "c"));
    std::string payload(1000, '\0');
    for (std::size_t i = 0; i < payload.size(); ++i) payload[i] = static_cast<char>(i * 7);
    cache.put("level", key_of("a"), payload);
    EXPECT_EQ(cache.get("level", key_of("a")).value_or(""), payload);
    EXPECT_FALSE(cache.get("level", key_of("b")));
    EXPECT_FALSE(cache.get("other", key_of("a")));
    const StageCacheStats s = cache.stats();
    EXPECT_EQ(s.hits, 1u);
    EXPECT_EQ(s.misses, 3u);
    EXPECT_EQ(s.written, 1u);
}

// A flipped byte, a truncated file, an empty file, an entry renamed to another key: each a miss,
// the bad file removed, never a payload.
TEST(StageCache, ACorruptOrStaleEntryIsAMissAndRemoved) {
    test::TempDir dir;
    StageCache cache(dir.path(), 1 << 20);
    const std::string payload(4096, 'p');
    for (const std::string damage : {"flip", "truncate", "empty", "rename"}) {
        SCOPED_TRACE(damage);
        cache.put("level", key_of("a"), payload);
        const fs::path entry = only_entry(dir.path());
        std::string bytes = test::read_file(entry);
        fs::path target = entry;
        if (damage == "flip") bytes[bytes.size() / 2] ^= 0x20;
        if (damage == "truncate") bytes.resize(bytes.size() - 100);
        if (damage == "empty") bytes.clear();
        if (damage == "rename") {
            // The file of key "a" under key "b"'s name: its stored key says otherwise.
            target = dir.path() / fmt::format("level-{}.bin", key_of("b").hex());
            fs::remove(entry);
        }
        {
            std::ofstream out(target, std::ios::binary | std::ios::trunc);
            out << bytes;
        }
        const CacheKey asked = damage == "rename" ? key_of("b") : key_of("a");
        EXPECT_FALSE(cache.get("level", asked));
        EXPECT_FALSE(fs::exists(target));
    }
    EXPECT_EQ(cache.stats().rejected, 4u);
}

// Over the size limit, the least recently used entries go: reading one keeps it.
TEST(StageCache, TheLeastRecentlyUsedEntriesGoBeyondTheLimit) {
    test::TempDir dir;
    const std::string payload(10000, 'x');
    StageCache cache(dir.path(), 35000);  // room for three entries of a little over 10000 bytes
    for (const char* k : {"a", "b", "c"}) {
        cache.put("level", key_of(k), payload);
        // File times need to differ for the order to be seen.
        fs::last_write_time(dir.path() / fmt::format("level-{}.bin", key_of(k).hex()),
                            fs::file_time_type::clock::now() - std::chrono::hours(k[0] == 'a'   ? 3
                                                                                  : k[0] == 'b' ? 2
                                                                                                : 1));
    }
    ASSERT_TRUE(cache.get("level", key_of("a")));  // a is now the most recent
    cache.put("level", key_of("d"), payload);
    EXPECT_TRUE(cache.get("level", key_of("a")));
    EXPECT_FALSE(cache.get("level", key_of("b")));
    EXPECT_TRUE(cache.get("level", key_of("c")));
    EXPECT_TRUE(cache.get("level", key_of("d")));
    EXPECT_EQ(cache.stats().evicted, 1u);
    // An entry larger than the whole limit is not written at all.
    StageCache tiny(dir / "tiny", 100);
    tiny.put("level", key_of("e"), payload);
    EXPECT_FALSE(tiny.get("level", key_of("e")));
}

TEST(StageCache, AReaderPastTheEndThrows) {
    ByteWriter w;
    w.value(std::uint32_t{7});
    w.vector(std::vector<double>{1.0, 2.0});
    ByteReader r(w.bytes());
    std::uint32_t x = 0;
    std::vector<double> v;
    r.value(x);
    r.vector(v);
    EXPECT_EQ(x, 7u);
    EXPECT_EQ(v, (std::vector<double>{1.0, 2.0}));
    EXPECT_TRUE(r.done());
    EXPECT_THROW(r.value(x), CacheFormatError);
    ByteReader cut(std::string_view(w.bytes()).substr(0, 10));
    cut.value(x);
    EXPECT_THROW(cut.vector(v), CacheFormatError);
}
