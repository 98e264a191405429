#include "core/stage_cache.hpp"

#include "core/atomic_file.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <xxhash.h>

#include <atomic>
#include <fstream>
#include <mutex>
#include <system_error>

namespace skelseg {

namespace fs = std::filesystem;

namespace {

// Entry layout: magic, format version, stage name, key, payload size, payload, XXH3-64 of all
// that precedes it.
constexpr std::uint64_t kMagic = 0x31454843534c4553ULL;  // "SESLCHE1"
constexpr std::uint32_t kFormat = 1;

XXH3_state_t* state(void* p) {
    return static_cast<XXH3_state_t*>(p);
}

}  // namespace

std::string CacheKey::hex() const {
    return fmt::format("{:016x}{:016x}", high, low);
}

CacheKeyBuilder::CacheKeyBuilder() : state_(XXH3_createState()) {
    if (state_ == nullptr) throw std::bad_alloc();
    XXH3_128bits_reset(state(state_));
}

CacheKeyBuilder::~CacheKeyBuilder() {
    XXH3_freeState(state(state_));
}

CacheKeyBuilder& CacheKeyBuilder::bytes(const void* data, std::size_t size) {
    XXH3_128bits_update(state(state_), data, size);
    return *this;
}

CacheKeyBuilder& CacheKeyBuilder::text(std::string_view s) {
    value(static_cast<std::uint64_t>(s.size()));
    return bytes(s.data(), s.size());
}

CacheKey CacheKeyBuilder::key() const {
    const XXH128_hash_t h = XXH3_128bits_digest(state(state_));
    return {h.high64, h.low64};
}

struct StageCache::Counters {
    std::atomic<std::size_t> hits{0}, misses{0}, rejected{0}, written{0}, evicted{0};
    std::mutex trim;  // one trim at a time
};

StageCache::StageCache(fs::path dir, std::uint64_t max_bytes)
    : dir_(std::move(dir)), max_bytes_(max_bytes), counters_(std::make_shared<Counters>()) {}

fs::path StageCache::path_of(std::string_view stage, const CacheKey& key) const {
    return dir_ / fmt::format("{}-{}.bin", stage, key.hex());
}

std::optional<std::string> StageCache::get(std::string_view stage, const CacheKey& key) {
    const fs::path path = path_of(stage, key);
    std::string bytes;
    {
        std::error_code ec;
        const auto size = fs::file_size(path, ec);
        std::ifstream in(path, std::ios::binary);
        if (ec || !in) {
            ++counters_->misses;
            return std::nullopt;
        }
        bytes.resize(static_cast<std::size_t>(size));
        in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        if (in.gcount() != static_cast<std::streamsize>(bytes.size()))
            bytes.clear();  // shorter than listed: rejected below
    }
    try {
        if (bytes.size() < sizeof(std::uint64_t)) throw CacheFormatError("shorter than its checksum");
        const std::size_t body = bytes.size() - sizeof(std::uint64_t);
        std::uint64_t sum = 0;
        std::memcpy(&sum, bytes.data() + body, sizeof sum);
        if (XXH3_64bits(bytes.data(), body) != sum) throw CacheFormatError("checksum mismatch");
        ByteReader r(std::string_view(bytes).substr(0, body));
        std::uint64_t magic = 0;
        std::uint32_t format = 0;
        CacheKey stored;
        r.value(magic);
        r.value(format);
        if (magic != kMagic || format != kFormat) throw CacheFormatError("another format");
        const std::string_view name = r.text();
        r.value(stored.high);
        r.value(stored.low);
        if (name != stage || !(stored == key)) throw CacheFormatError("another key");
        const std::string_view payload = r.text();
        if (!r.done()) throw CacheFormatError("bytes after the payload");
        // Used: its time moves forward, so trimming removes the least recently used first.
        std::error_code ec;
        fs::last_write_time(path, fs::file_time_type::clock::now(), ec);
        ++counters_->hits;
        return std::string(payload);
    } catch (const CacheFormatError& e) {
        spdlog::warn("stage cache: {} rejected ({}), recomputed", path.string(), e.what());
        std::error_code ec;
        fs::remove(path, ec);
        ++counters_->rejected;
        ++counters_->misses;
        return std::nullopt;
    }
}

void StageCache::put(std::string_view stage, const CacheKey& key, std::string_view payload) {
    ByteWriter w;
    w.value(kMagic);
    w.value(kFormat);
    w.text(stage);
    w.value(key.high);
    w.value(key.low);
    w.text(payload);
    std::string bytes = w.release();
    const std::uint64_t sum = XXH3_64bits(bytes.data(), bytes.size());
    bytes.append(reinterpret_cast<const char*>(&sum), sizeof sum);
    if (bytes.size() > max_bytes_) return;  // would not fit at all
    try {
        write_text_atomically(path_of(stage, key), bytes);
        ++counters_->written;
    } catch (const std::exception& e) {
        spdlog::warn("stage cache: not written: {}", e.what());
        return;
    }
    trim();
}

void StageCache::trim() {
    const std::lock_guard lock(counters_->trim);
    struct Entry {
        fs::path path;
        fs::file_time_type time;
        std::uintmax_t size;
    };
    std::vector<Entry> entries;
    std::uint64_t total = 0;
    std::error_code ec;
    for (fs::directory_iterator it(dir_, ec), end; !ec && it != end; it.increment(ec)) {
        if (it->path().extension() != ".bin" || !it->is_regular_file(ec)) continue;
        const auto size = it->file_size(ec);
        const auto time = it->last_write_time(ec);
        if (ec) continue;
        entries.push_back({it->path(), time, size});
        total += size;
    }
    if (total <= max_bytes_) return;
    std::sort(entries.begin(), entries.end(),
              [](const Entry& a, const Entry& b) { return a.time != b.time ? a.time < b.time : a.path < b.path; });
    for (const auto& e : entries) {
        if (total <= max_bytes_) break;
        if (fs::remove(e.path, ec)) {
            total -= e.size;
            ++counters_->evicted;
        }
    }
}

StageCacheStats StageCache::stats() const {
    return {counters_->hits.load(), counters_->misses.load(), counters_->rejected.load(), counters_->written.load(),
            counters_->evicted.load()};
}

}  // namespace skelseg
