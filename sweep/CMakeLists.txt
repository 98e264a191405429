# Space sweeping, cross sections, cutting points, restricting zones. No sources yet.
add_library(skelseg_sweep INTERFACE)
add_library(skelseg::sweep ALIAS skelseg_sweep)
target_link_libraries(skelseg_sweep INTERFACE skelseg::core skelseg::skeleton)
