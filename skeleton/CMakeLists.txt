# Core skeleton (critical points, force following, skeleton graph). No sources yet: the target
# exists so later stages can link it, with the dependencies the stage will need.
add_library(skelseg_skeleton INTERFACE)
add_library(skelseg::skeleton ALIAS skelseg_skeleton)
target_link_libraries(skelseg_skeleton INTERFACE skelseg::core skelseg::voxel Ceres::ceres)
