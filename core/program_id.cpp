#include "core/program_id.hpp"

#include <fmt/format.h>
#include <xxhash.h>

#include <cstdint>
#include <fstream>
#include <memory>
#include <vector>

namespace skelseg {

const std::string& program_id() {
    static const std::string id = [] {
        std::ifstream in("/proc/self/exe", std::ios::binary);
        if (!in) return std::string("unknown");
        // XXH3: the 10 MB executable in about a millisecond (byte-wise FNV-1a took 15–20 ms).
        const std::unique_ptr<XXH3_state_t, decltype(&XXH3_freeState)> state(XXH3_createState(), &XXH3_freeState);
        XXH3_64bits_reset(state.get());
        std::vector<char> buf(1 << 20);
        while (in) {
            in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
            XXH3_64bits_update(state.get(), buf.data(), static_cast<std::size_t>(in.gcount()));
        }
        return fmt::format("{:016x}", XXH3_64bits_digest(state.get()));
    }();
    return id;
}

}  // namespace skelseg
