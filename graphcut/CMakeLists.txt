# Edge weights, max-flow cuts, feature contours, boundaries. No sources yet.
add_library(skelseg_graphcut INTERFACE)
add_library(skelseg::graphcut ALIAS skelseg_graphcut)
target_link_libraries(skelseg_graphcut INTERFACE skelseg::core PkgConfig::MAXFLOW)
