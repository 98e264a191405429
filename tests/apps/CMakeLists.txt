skelseg_test(test_cli test_cli.cpp LIBS skelseg::core)
add_dependencies(test_cli skelseg)
