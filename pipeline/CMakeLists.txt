# The segmentation: levels, the hierarchy, the stage cache and the outputs.
add_library(skelseg_pipeline STATIC grid_choice.cpp level.cpp level_cache.cpp segment.cpp segment_output.cpp sheet_parts.cpp upstream.cpp)
add_library(skelseg::pipeline ALIAS skelseg_pipeline)
skelseg_target(skelseg_pipeline)
target_link_libraries(skelseg_pipeline
  PUBLIC skelseg::core skelseg::voxel skelseg::skeleton skelseg::sweep skelseg::graphcut
  PRIVATE TBB::tbb)
