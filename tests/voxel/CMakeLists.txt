skelseg_test(test_voxel test_crossings.cpp test_distance.cpp test_shapes.cpp test_topology.cpp test_voxelize.cpp test_field.cpp test_decimate.cpp test_section.cpp LIBS skelseg::voxel TBB::tbb)
skelseg_test(test_vdb_io test_vdb_io.cpp LIBS skelseg::voxel OpenVDB::openvdb)
