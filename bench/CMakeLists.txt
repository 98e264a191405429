add_executable(bench_core bench_core.cpp)
skelseg_target(bench_core)
target_link_libraries(bench_core PRIVATE skelseg::voxel benchmark::benchmark)

# A bench command (prints the Markdown table of bench/README.md).
add_executable(bench_field bench_field.cpp)
skelseg_target(bench_field)
target_link_libraries(bench_field PRIVATE skelseg::voxel TBB::tbb)

add_executable(bench_voxel bench_voxel.cpp)
skelseg_target(bench_voxel)
target_link_libraries(bench_voxel PRIVATE skelseg::voxel benchmark::benchmark)

add_executable(bench_graphcut bench_graphcut.cpp)
skelseg_target(bench_graphcut)
target_link_libraries(bench_graphcut PRIVATE skelseg::graphcut benchmark::benchmark)

add_executable(bench_skeleton bench_skeleton.cpp)
skelseg_target(bench_skeleton)
target_include_directories(bench_skeleton PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(bench_skeleton PRIVATE skelseg::skeleton benchmark::benchmark)
