#include "core/program_id.hpp"

#include <fmt/format.h>

#include <cstdint>
#include <fstream>
#include <vector>

namespace skelseg {

const std::string& program_id() {
    static const std::string id = [] {
        std::ifstream in("/proc/self/exe", std::ios::binary);
        if (!in) return std::string("unknown");
        std::uint64_t h = 14695981039346656037ull;
        std::vector<char> buf(1 << 20);
        while (in) {
            in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
            const auto got = static_cast<std::size_t>(in.gcount());
            for (std::size_t i = 0; i < got; ++i) {
                h ^= static_cast<unsigned char>(buf[i]);
                h *= 1099511628211ull;
            }
        }
        return fmt::format("{:016x}", h);
    }();
    return id;
}

}  // namespace skelseg
