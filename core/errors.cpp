#include "core/errors.hpp"

#include <fmt/format.h>

namespace skelseg::detail {

void assert_fail(const char* expr, const char* file, int line, const char* msg) {
    throw std::logic_error(fmt::format("internal error: {} ({} at {}:{})", msg, expr, file, line));
}

}  // namespace skelseg::detail
