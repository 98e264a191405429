skelseg_test(test_graphcut test_boundary.cpp test_crease.cpp test_weights.cpp test_min_cut.cpp test_curvature.cpp LIBS skelseg::graphcut skelseg::voxel)
