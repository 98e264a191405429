#pragma once
//! Which program produced a result: a fingerprint of the running executable's bytes, so that an
//! experiment reuses a finished run only if the same build made it (a rebuilt skelseg with the
//! same parameters can give other labels).

#include <string>

namespace skelseg {

//! XXH3 (64 bit) of /proc/self/exe as 16 hex digits, computed once per process; "unknown"
//! where the executable cannot be read.
const std::string& program_id();

}  // namespace skelseg
