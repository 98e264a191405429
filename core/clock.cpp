#include "core/clock.hpp"

#include <time.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <string>

namespace skelseg {

double process_age() {
    std::ifstream in("/proc/self/stat");
    std::string stat;
    std::getline(in, stat);              // one line
    const auto close = stat.rfind(')');  // the command's name, in parentheses, may hold spaces
    if (close == std::string::npos) return 0.0;
    std::istringstream fields(stat.substr(close + 1));
    std::string field;
    for (int k = 3; k <= 22 && fields >> field; ++k) {  // field 22: the start time, in clock ticks since boot
        if (k < 22) continue;
        const long ticks = sysconf(_SC_CLK_TCK);
        timespec now{};
        if (ticks <= 0 || clock_gettime(CLOCK_BOOTTIME, &now) != 0) return 0.0;
        const double started = std::stod(field) / static_cast<double>(ticks);
        const double age = static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec) - started;
        return age > 0.0 ? age : 0.0;
    }
    return 0.0;
}

}  // namespace skelseg
