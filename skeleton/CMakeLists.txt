add_library(skelseg_skeleton STATIC connect.cpp critical_points.cpp rings.cpp skeleton.cpp skeleton_graph.cpp smoothing.cpp)
add_library(skelseg::skeleton ALIAS skelseg_skeleton)
skelseg_target(skelseg_skeleton)
target_link_libraries(skelseg_skeleton PUBLIC skelseg::core skelseg::voxel PRIVATE TBB::tbb)
