add_library(skelseg_graphcut STATIC binary_cut.cpp boundary.cpp crease.cpp curvature.cpp min_cut.cpp salience.cpp weights.cpp)
add_library(skelseg::graphcut ALIAS skelseg_graphcut)
skelseg_target(skelseg_graphcut)
target_link_libraries(skelseg_graphcut PUBLIC skelseg::core PRIVATE PkgConfig::MAXFLOW TBB::tbb)
