add_library(skelseg_core STATIC
  atomic_file.cpp clock.cpp config.cpp data_path.cpp decimate.cpp errors.cpp fill_holes.cpp interrupt.cpp metrics.cpp labels.cpp mesh.cpp mesh_info.cpp mesh_io.cpp
  program_id.cpp progress.cpp stage_cache.cpp ${PROJECT_BINARY_DIR}/generated/version.cpp)
add_library(skelseg::core ALIAS skelseg_core)
skelseg_target(skelseg_core)
target_include_directories(skelseg_core PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(skelseg_core PRIVATE SKELSEG_DEFAULT_DATA_DIR="${SKELSEG_DATA_DIR}")
target_link_libraries(skelseg_core
  PUBLIC OpenMeshCore Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt spdlog::spdlog
  PRIVATE tomlplusplus::tomlplusplus OpenMeshTools PkgConfig::XXHASH TBB::tbb)
