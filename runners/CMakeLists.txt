# The runners: experiments, parameter sweeps, the demo and the duo-spheres study.
add_library(skelseg_runners STATIC demo.cpp duo_spheres_study.cpp experiment.cpp parameter_sweep.cpp run_support.cpp slurm.cpp)
add_library(skelseg::runners ALIAS skelseg_runners)
skelseg_target(skelseg_runners)
target_link_libraries(skelseg_runners
  PUBLIC skelseg::pipeline tomlplusplus::tomlplusplus
  PRIVATE TBB::tbb)
