skelseg_test(test_voxel test_shapes.cpp LIBS skelseg::voxel)
