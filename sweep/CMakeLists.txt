add_library(skelseg_sweep STATIC sweep.cpp)
add_library(skelseg::sweep ALIAS skelseg_sweep)
skelseg_target(skelseg_sweep)
target_link_libraries(skelseg_sweep PUBLIC skelseg::core skelseg::skeleton skelseg::voxel PRIVATE TBB::tbb)
