#pragma once
//! The program's version: the project's semantic version (CMakeLists.txt's `project(VERSION)`,
//! the CMake package's and the Python module's too) and the commit it was configured at.

namespace skelseg {

//! "MAJOR.MINOR.PATCH".
const char* version();
//! The commit's short hash, "+dirty" appended when the tree had uncommitted changes at
//! configure time; "unknown" outside a git checkout.
const char* commit();

}  // namespace skelseg
