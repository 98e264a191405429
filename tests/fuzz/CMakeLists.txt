# Seeded mutations of meshes in the four formats and of configs, run through the command line
# (each must exit 0 or 1 within the bound; a failing case is kept under the test's folder).
add_test(NAME Fuzz.CommandLine
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_cli.py $<TARGET_FILE:skelseg> ${CMAKE_CURRENT_BINARY_DIR}/cli
                 --cases 520 --seed 1 --timeout 30 --jobs 2)
set_tests_properties(Fuzz.CommandLine PROPERTIES TIMEOUT 600 PROCESSORS 2)

# The libFuzzer target of the readers (build type Fuzz, clang; see scripts/fuzz).
if(CMAKE_BUILD_TYPE STREQUAL "Fuzz")
  add_executable(fuzz_readers fuzz_readers.cpp)
  skelseg_target(fuzz_readers)
  target_link_libraries(fuzz_readers PRIVATE skelseg::core)
  target_link_options(fuzz_readers PRIVATE -fsanitize=fuzzer)
endif()
