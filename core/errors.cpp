#include "core/errors.hpp"

#include <fmt/format.h>

namespace skelseg::detail {

void assert_fail(const char* expr, const char* file, int line, const char* msg) {
    throw std::logic_error(fmt::format("internal error: {} ({} at {}:{})", msg, expr, file, line));
}

}  // namespace skelseg::detail

namespace skelseg {

// NOLINTNEXTLINE(readability-function-cognitive-complexity)
std::string one_line(std::string_view m) {
    std::string out;
    out.reserve(m.size());
    auto hex = [&](unsigned char c) { out += fmt::format("\\x{:02x}", c); };
    for (std::size_t i = 0; i < m.size();) {
        const auto c = static_cast<unsigned char>(m[i]);
        if (c == '\n') {
            out += "\\n";
            ++i;
        } else if (c == '\t') {
            out += "\\t";
            ++i;
        } else if (c < 0x20 || c == 0x7f) {
            hex(c);
            ++i;
        } else if (c < 0x80) {
            out += static_cast<char>(c);
            ++i;
        } else {
            // A UTF-8 sequence is kept whole when it is well formed (and not a C1 control).
            const std::size_t n = c >= 0xf0 && c < 0xf5 ? 4 : c >= 0xe0 ? 3 : c >= 0xc2 && c < 0xe0 ? 2 : 0;
            bool ok = n > 0 && i + n <= m.size();
            for (std::size_t k = 1; ok && k < n; ++k) ok = (static_cast<unsigned char>(m[i + k]) & 0xc0) == 0x80;
            if (ok && n == 2 && c == 0xc2 && static_cast<unsigned char>(m[i + 1]) < 0xa0) ok = false;
            if (ok) {
                out.append(m.substr(i, n));
                i += n;
            } else {
                hex(c);
                ++i;
            }
        }
    }
    return out;
}

}  // namespace skelseg
