add_executable(bench_core bench_core.cpp)
skelseg_target(bench_core)
target_link_libraries(bench_core PRIVATE skelseg::voxel benchmark::benchmark)
