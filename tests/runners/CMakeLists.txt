skelseg_test(test_runners test_experiment.cpp LIBS skelseg::runners TBB::tbb)
