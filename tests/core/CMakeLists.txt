skelseg_test(test_core
  test_errors.cpp test_mesh_io.cpp test_mesh_info.cpp test_config.cpp test_labels.cpp test_atomic_file.cpp test_metrics.cpp test_stage_cache.cpp test_options.cpp test_point_index.cpp test_interrupt.cpp
  LIBS skelseg::core TBB::tbb)
