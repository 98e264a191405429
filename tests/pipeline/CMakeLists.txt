skelseg_test(test_segment test_segment.cpp LIBS skelseg::pipeline TBB::tbb)
