skelseg_test(test_cli test_cli.cpp LIBS skelseg::core skelseg::voxel skelseg::skeleton skelseg::graphcut skelseg::pipeline skelseg::runners)
add_dependencies(test_cli skelseg)
