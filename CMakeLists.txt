cmake_minimum_required(VERSION 3.25)
project(skelseg VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Skeleton-driven segmentation of 3-D meshes")

set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SKELSEG_WERROR "Treat warnings as errors (CI turns this on)" OFF)
option(SKELSEG_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SKELSEG_BUILD_BENCH "Build the Google Benchmark programs" ON)
set(SKELSEG_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Test and experiment data (meshes/, psb-dev/); the SKELSEG_DATA environment variable overrides it")

# The stage libraries also go into the Python module, a shared object: position-independent
# code, without semantic interposition so calls inside a library inline as in an executable.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
add_compile_options(-fno-semantic-interposition)

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(Warnings)
include(Sanitize)
include(Dependencies)
include(GNUInstallDirs)
include(Version)

# Every stage is a library; links follow the data flow, upstream only.
add_subdirectory(core)
add_subdirectory(voxel)
add_subdirectory(skeleton)
add_subdirectory(sweep)
add_subdirectory(graphcut)
add_subdirectory(pipeline)
add_subdirectory(runners)
add_subdirectory(apps)
add_subdirectory(python)
# What `cmake --install` and the .deb carry: the program, one shared library of the stages, the
# public headers, the CMake package and the Python module (docs/install.md).
include(Install)

# The optional CGAL peer for the comparison figures (libcgal-dev; scripts/setup installs it).
find_package(CGAL QUIET)
if(CGAL_FOUND)
  add_subdirectory(experiments/baselines)
else()
  message(STATUS "CGAL not found: experiments/baselines/cgal_segment is not built")
endif()

if(SKELSEG_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SKELSEG_BUILD_BENCH)
  add_subdirectory(bench)
endif()
