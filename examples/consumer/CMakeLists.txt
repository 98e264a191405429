# A project that uses an installed skelseg: find the package, link one target.
#   cmake -S examples/consumer -B build/consumer -DCMAKE_PREFIX_PATH=<skelseg's prefix>
#   cmake --build build/consumer && build/consumer/segment_mesh MESH
cmake_minimum_required(VERSION 3.25)
project(skelseg_consumer LANGUAGES CXX)

find_package(skelseg 0.1 CONFIG REQUIRED)

add_executable(segment_mesh segment_mesh.cpp)
target_link_libraries(segment_mesh PRIVATE skelseg::skelseg)
