#include "core/errors.hpp"

#include <fmt/format.h>

namespace skelseg::detail {

void assert_fail(const char* expr, const char* file, int line, const char* msg) {
    throw std::logic_error(fmt::format("internal error: {} ({} at {}:{})", msg, expr, file, line));
}

}  // namespace skelseg::detail

namespace skelseg {

namespace {

// Length of the well-formed UTF-8 sequence at m[i] (not a C1 control), or 0.
std::size_t utf8_length(std::string_view m, std::size_t i) {
    const auto c = static_cast<unsigned char>(m[i]);
    const std::size_t n = c >= 0xf0 && c < 0xf5 ? 4 : c >= 0xe0 ? 3 : c >= 0xc2 && c < 0xe0 ? 2 : 0;
    if (n == 0 || i + n > m.size()) return 0;
    for (std::size_t k = 1; k < n; ++k)
        if ((static_cast<unsigned char>(m[i + k]) & 0xc0) != 0x80) return 0;
    if (n == 2 && c == 0xc2 && static_cast<unsigned char>(m[i + 1]) < 0xa0) return 0;
    return n;
}

}  // namespace

std::string one_line(std::string_view m) {
    std::string out;
    out.reserve(m.size());
    for (std::size_t i = 0; i < m.size();) {
        const auto c = static_cast<unsigned char>(m[i]);
        std::size_t n = 1;
        if (c == '\n') {
            out += "\\n";
        } else if (c == '\t') {
            out += "\\t";
        } else if (c < 0x20 || c == 0x7f) {
            out += fmt::format("\\x{:02x}", c);
        } else if (c < 0x80) {
            out += static_cast<char>(c);
        } else if (n = utf8_length(m, i); n > 0) {
            out.append(m.substr(i, n));  // a UTF-8 sequence is kept whole when it is well formed
        } else {
            out += fmt::format("\\x{:02x}", c);
            n = 1;
        }
        i += n;
    }
    return out;
}

}  // namespace skelseg
