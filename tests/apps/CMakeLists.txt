skelseg_test(test_cli test_cli.cpp LIBS skelseg::core skelseg::voxel)
add_dependencies(test_cli skelseg)
