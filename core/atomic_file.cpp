#include "core/atomic_file.hpp"

#include "core/errors.hpp"
#include "core/interrupt.hpp"

#include <fmt/format.h>

#include <unistd.h>
#include <atomic>
#include <fstream>
#include <system_error>

namespace skelseg {
namespace fs = std::filesystem;

void write_atomically(const fs::path& path, const std::function<void(const fs::path&)>& write) {
    static std::atomic<unsigned> counter{0};
    std::error_code ec;
    const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
    fs::create_directories(parent, ec);
    if (ec) throw FileError(fmt::format("cannot create folder '{}': {}", parent.string(), ec.message()));

    const fs::path tmp =
        parent / fmt::format(".{}.tmp{}-{}{}", path.stem().string(), ::getpid(), counter++, path.extension().string());
    const InterruptCleanup cleanup(tmp);  // an interruption removes it
    try {
        write(tmp);
    } catch (...) {
        fs::remove(tmp, ec);
        throw;
    }
    fs::rename(tmp, path, ec);
    if (ec) {
        std::error_code ignored;
        fs::remove(tmp, ignored);
        throw FileError(fmt::format("cannot write '{}': {}", path.string(), ec.message()));
    }
}

void write_text_atomically(const fs::path& path, std::string_view text) {
    write_atomically(path, [&](const fs::path& tmp) {
        std::ofstream out(tmp, std::ios::binary);
        out.write(text.data(), static_cast<std::streamsize>(text.size()));
        out.flush();
        if (!out) throw FileError(fmt::format("cannot write '{}'", path.string()));
    });
}

}  // namespace skelseg
