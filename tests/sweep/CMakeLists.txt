skelseg_test(test_sweep test_sweep.cpp LIBS skelseg::sweep skelseg::voxel TBB::tbb)
