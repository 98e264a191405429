#pragma once
//! A folder of computed stage results, keyed by what they were computed from (the input's
//! content, the parameters the stage reads, the program's fingerprint), so that a parameter sweep
//! over downstream keys computes each input's upstream stages once. Entries are written
//! atomically and carry their key and a checksum: a stale, truncated or corrupt entry is a miss
//! (recomputed and rewritten), never trusted. The folder is kept under a size limit by removing the
//! least recently used entries.

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace skelseg {

//! A 128-bit key (XXH3-128 of what the entry depends on).
struct CacheKey {
    std::uint64_t high = 0, low = 0;
    std::string hex() const;
    bool operator==(const CacheKey&) const = default;
};

//! Builds a key from bytes, strings and numbers, in order.
class CacheKeyBuilder {
public:
    CacheKeyBuilder();
    ~CacheKeyBuilder();
    CacheKeyBuilder(const CacheKeyBuilder&) = delete;
    CacheKeyBuilder& operator=(const CacheKeyBuilder&) = delete;

    CacheKeyBuilder& bytes(const void* data, std::size_t size);
    //! A string with its length (so "ab" + "c" differs from "a" + "bc").
    CacheKeyBuilder& text(std::string_view s);
    template <class T>
    CacheKeyBuilder& value(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        return bytes(&v, sizeof v);
    }
    CacheKey key() const;

private:
    void* state_;
};

//! Appends values to a byte string: trivially copyable values as their bytes, vectors and strings
//! with their length. The reader reads them back in the same order and throws CacheFormatError
//! past the end.
class ByteWriter {
public:
    template <class T>
    void value(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        const auto* p = reinterpret_cast<const char*>(&v);
        bytes_.append(p, sizeof v);
    }
    //! An element count (what ByteReader::count reads).
    void count(std::size_t n) { value(static_cast<std::uint64_t>(n)); }
    template <class T>
    void vector(const std::vector<T>& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        count(v.size());
        append(v.data(), v.size() * sizeof(T));
    }
    void text(std::string_view s) {
        count(s.size());
        append(s.data(), s.size());
    }
    void append(const void* data, std::size_t size) { bytes_.append(static_cast<const char*>(data), size); }
    const std::string& bytes() const { return bytes_; }
    //! The bytes, moved out (the writer is empty afterwards).
    std::string release() { return std::move(bytes_); }

private:
    std::string bytes_;
};

struct CacheFormatError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

class ByteReader {
public:
    explicit ByteReader(std::string_view bytes) : bytes_(bytes) {}
    template <class T>
    void value(T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        take(&v, sizeof v);
    }
    //! An element count, refused where `element_bytes` per element would run past the end.
    std::size_t count(std::size_t element_bytes) {
        std::uint64_t n = 0;
        value(n);
        if (n > (bytes_.size() - at_) / std::max<std::size_t>(1, element_bytes))
            throw CacheFormatError("a count runs past the entry's end");
        return static_cast<std::size_t>(n);
    }
    template <class T>
    void vector(std::vector<T>& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        v.resize(count(sizeof(T)));
        take(v.data(), v.size() * sizeof(T));
    }
    //! A string's bytes, viewed in place.
    std::string_view text() {
        const std::size_t n = count(1);
        const std::string_view s = bytes_.substr(at_, n);
        at_ += n;
        return s;
    }
    bool done() const { return at_ == bytes_.size(); }
    //! Copies the next `n` bytes out.
    void take(void* out, std::size_t n) {
        if (n > bytes_.size() - at_) throw CacheFormatError("the entry ends early");
        std::memcpy(out, bytes_.data() + at_, n);
        at_ += n;
    }

private:
    std::string_view bytes_;
    std::size_t at_ = 0;
};

struct StageCacheStats {
    std::size_t hits = 0, misses = 0, rejected = 0, written = 0, evicted = 0;
};

class StageCache {
public:
    //! `dir` is created when the first entry is written; `max_bytes` bounds the folder's entries.
    StageCache(std::filesystem::path dir, std::uint64_t max_bytes);

    //! The payload stored under `key` for `stage`, or nothing: absent, or unreadable, of another
    //! format, key or stage, or failing its checksum (such an entry is removed and counted as
    //! rejected).
    std::optional<std::string> get(std::string_view stage, const CacheKey& key);
    //! Stores a payload (atomically; a failure to write is logged and ignored: the cache is an
    //! optimisation), then removes the least recently used entries beyond the size limit.
    void put(std::string_view stage, const CacheKey& key, std::string_view payload);

    const std::filesystem::path& dir() const { return dir_; }
    StageCacheStats stats() const;

private:
    std::filesystem::path path_of(std::string_view stage, const CacheKey& key) const;
    void trim();

    std::filesystem::path dir_;
    std::uint64_t max_bytes_;
    struct Counters;
    std::shared_ptr<Counters> counters_;
};

}  // namespace skelseg
