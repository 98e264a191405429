add_library(skelseg_voxel STATIC shapes.cpp)
add_library(skelseg::voxel ALIAS skelseg_voxel)
skelseg_target(skelseg_voxel)
target_link_libraries(skelseg_voxel PUBLIC skelseg::core PRIVATE OpenVDB::openvdb TBB::tbb)
