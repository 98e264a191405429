skelseg_test(test_segment test_segment.cpp test_experiment.cpp LIBS skelseg::pipeline TBB::tbb)
