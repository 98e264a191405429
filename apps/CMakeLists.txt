add_executable(skelseg skelseg.cpp config_reference.cpp)
skelseg_target(skelseg)
target_link_libraries(skelseg PRIVATE skelseg::runners CLI11::CLI11 TBB::tbb)
# The program lands at the top of the build folder: build/release/skelseg.
set_target_properties(skelseg PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
