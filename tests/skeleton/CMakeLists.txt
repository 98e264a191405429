skelseg_test(test_skeleton test_skeleton.cpp test_critical_points.cpp test_skeleton_graph.cpp test_smoothing.cpp test_rings.cpp LIBS skelseg::skeleton skelseg::voxel TBB::tbb)
