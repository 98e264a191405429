add_library(skelseg_voxel STATIC
  distance.cpp field.cpp field_direct.cpp field_vdb.cpp crossings.cpp section.cpp shapes.cpp topology.cpp vdb_common.cpp volume.cpp
  voxelize.cpp)
add_library(skelseg::voxel ALIAS skelseg_voxel)
skelseg_target(skelseg_voxel)
# The direct sum's inner loop: SIMD reduction pragmas only (no OpenMP runtime);
# -fno-math-errno and -fno-trapping-math let sqrt and the selects vectorise (errno and FP
# exceptions are never read).
set_source_files_properties(field_direct.cpp PROPERTIES COMPILE_OPTIONS "-fopenmp-simd;-fno-math-errno;-fno-trapping-math")
target_link_libraries(skelseg_voxel
  PUBLIC skelseg::core
  PRIVATE OpenVDB::openvdb TBB::tbb PkgConfig::FFTW3 fftw3_threads)
