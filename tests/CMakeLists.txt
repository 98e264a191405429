# gtest names of the determinism tests: they say so in their names.
set(SKELSEG_DETERMINISM_TESTS "*AnyThreadCount*:*AtOneAndTwoThreads*")

# skelseg_test(<name> <sources...> LIBS <libs...>): one GoogleTest program, discovered by ctest.
function(skelseg_test name)
  cmake_parse_arguments(T "" "" "LIBS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  skelseg_target(${name})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE SKELSEG_BIN="$<TARGET_FILE:skelseg>" SKELSEG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # The determinism tests (one computation at several thread counts, compared) carry the
  # label `determinism`, which the ThreadSanitizer run selects (scripts/test --tsan).
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${SKELSEG_DETERMINISM_TESTS}" TEST_LIST ${name}_rest)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${SKELSEG_DETERMINISM_TESTS}"
                       TEST_LIST ${name}_determinism PROPERTIES LABELS determinism)
endfunction()

add_subdirectory(core)
add_subdirectory(voxel)
add_subdirectory(skeleton)
add_subdirectory(sweep)
add_subdirectory(pipeline)
add_subdirectory(runners)
add_subdirectory(graphcut)
add_subdirectory(apps)
add_subdirectory(fuzz)

# The figure pipeline (experiments/figures, system Python with VTK and matplotlib from
# scripts/setup): one small render, checked for size and part colours.
add_test(NAME Figures.Smoke
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/experiments/figures/smoke.py ${CMAKE_CURRENT_BINARY_DIR}/figure-smoke)
set_tests_properties(Figures.Smoke PROPERTIES ENVIRONMENT "SKELSEG_BIN=$<TARGET_FILE:skelseg>" TIMEOUT 300)

# A sweep on a real Slurm (scripts/slurm-up, one node on this machine): submitted, one task
# cancelled, collected, resubmitted, and equal to the local run. Skipped without root or Slurm
# (but not under CI=true).
add_test(NAME Slurm.SweepSubmitCollectResubmit
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/slurm/sweep_on_slurm.sh $<TARGET_FILE:skelseg>
                 ${CMAKE_CURRENT_BINARY_DIR}/slurm-sweep)
set_tests_properties(Slurm.SweepSubmitCollectResubmit PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 420)

# The quality guard: one dev model per category with the defaults, against the committed dev
# table (experiments/results/psb_dev.csv) plus a margin. Skipped without the data, except under
# CI=true.
add_test(NAME Quality.DevGuard
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/quality/dev_guard.py $<TARGET_FILE:skelseg>
                 ${CMAKE_CURRENT_BINARY_DIR}/dev-guard)
set_tests_properties(Quality.DevGuard PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# `import skelseg` (python/): the pytest suite in tests/python on the built module. Not in the
# sanitizer builds (the interpreter would need the sanitizer runtimes preloaded).
if(TARGET skelseg_python AND NOT CMAKE_BUILD_TYPE MATCHES "Sanitize|Tsan")
  add_test(NAME Python.Module
           COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(Python.Module PROPERTIES
    ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:skelseg_python>;SKELSEG_BIN=$<TARGET_FILE:skelseg>"
    TIMEOUT 600)
endif()

# `skelseg view` in headless Chromium (Debian's chromium, WebGL through SwiftShader): a segment
# folder's page and an experiment's index. Skipped without chromium, except under CI=true.
add_test(NAME View.Chromium
         COMMAND bash -c "if ! command -v chromium >/dev/null && ! command -v chromium-browser >/dev/null; then \
                            if [ \"$CI\" = true ]; then echo 'chromium is not installed and CI=true'; exit 1; fi; \
                            echo 'skipped: chromium not installed'; exit 77; fi; \
                          exec /usr/bin/python3 -m pytest -q -p no:cacheprovider '${PROJECT_SOURCE_DIR}/tests/view'")
set_tests_properties(View.Chromium PROPERTIES ENVIRONMENT "SKELSEG_BIN=$<TARGET_FILE:skelseg>" TIMEOUT 600
                     SKIP_RETURN_CODE 77)

# `skelseg serve` over HTTP on loopback: the API against `skelseg cut` and `skelseg segment`, bad
# requests, one computation at a time, 500 cuts with memory stable; and its page in headless
# Chromium (skipped without chromium, except under CI=true).
add_test(NAME Serve.Api
         COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/serve/test_serve.py)
set_tests_properties(Serve.Api PROPERTIES ENVIRONMENT "SKELSEG_BIN=$<TARGET_FILE:skelseg>" TIMEOUT 900)
# The attacks: paths and limits in a request, other origins and Hosts, unbounded bodies and heads,
# slow clients, bad UTF-8, a second server on the port, unknown fields, short tokens.
add_test(NAME Serve.Attacks
         COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/serve/test_serve_attacks.py)
set_tests_properties(Serve.Attacks PROPERTIES ENVIRONMENT "SKELSEG_BIN=$<TARGET_FILE:skelseg>" TIMEOUT 600)
add_test(NAME Serve.Chromium
         COMMAND bash -c "if ! command -v chromium >/dev/null && ! command -v chromium-browser >/dev/null; then \
                            if [ \"$CI\" = true ]; then echo 'chromium is not installed and CI=true'; exit 1; fi; \
                            echo 'skipped: chromium not installed'; exit 77; fi; \
                          exec /usr/bin/python3 -m pytest -q -p no:cacheprovider '${PROJECT_SOURCE_DIR}/tests/serve/test_serve_chromium.py'")
set_tests_properties(Serve.Chromium PROPERTIES ENVIRONMENT "SKELSEG_BIN=$<TARGET_FILE:skelseg>" TIMEOUT 600
                     SKIP_RETURN_CODE 77)

# The manual against the code: docs/config.md is what `skelseg config --markdown` prints, and the
# API reference (scripts/api-docs: Doxygen over the public headers) builds without a warning.
add_test(NAME Docs.ConfigReferenceIsCurrent
         COMMAND bash -c "diff -u '${PROJECT_SOURCE_DIR}/docs/config.md' <('$<TARGET_FILE:skelseg>' config --markdown) || { echo 'docs/config.md is stale: build/release/skelseg config --markdown > docs/config.md'; exit 1; }")
add_test(NAME Docs.ApiReference
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/api-docs ${CMAKE_CURRENT_BINARY_DIR}/api-docs)
set_tests_properties(Docs.ApiReference PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# Installing: a prefix with examples/consumer built against it, the Python module from the
# prefix alone, and the .deb installed, run and removed (scripts/check-install). Release only;
# alone, since it installs a package system-wide for a moment.
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  add_test(NAME Install.PrefixConsumerPythonDeb COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-install ${CMAKE_BINARY_DIR})
  set_tests_properties(Install.PrefixConsumerPythonDeb PROPERTIES RUN_SERIAL TRUE TIMEOUT 900 LABELS install)
endif()
