add_library(skelseg_pipeline STATIC binary_cut.cpp demo.cpp duo_spheres_study.cpp experiment.cpp level_cache.cpp segment.cpp)
add_library(skelseg::pipeline ALIAS skelseg_pipeline)
skelseg_target(skelseg_pipeline)
target_link_libraries(skelseg_pipeline
  PUBLIC skelseg::core skelseg::voxel skelseg::skeleton skelseg::sweep skelseg::graphcut
  PRIVATE TBB::tbb tomlplusplus::tomlplusplus)
