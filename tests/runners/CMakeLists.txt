skelseg_test(test_runners test_experiment.cpp test_serve_keys.cpp test_slurm.cpp LIBS skelseg::runners TBB::tbb)
