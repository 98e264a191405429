skelseg_test(test_graphcut test_weights.cpp test_min_cut.cpp LIBS skelseg::graphcut skelseg::voxel)
