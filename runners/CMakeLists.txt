# The runners: experiments, parameter sweeps, Slurm, the viewer, the demo and the duo-spheres study.

# skelseg view's assets, carried by the binary: three.js from Debian's libjs-three and the
# page templates and scripts of runners/view/.
set(SKELSEG_THREE_DIR /usr/share/javascript/three CACHE PATH "three.js (Debian's libjs-three) for skelseg view")
set(three_js ${SKELSEG_THREE_DIR}/build/three.min.js)
set(orbit_js ${SKELSEG_THREE_DIR}/examples/js/controls/OrbitControls.js)
if(NOT EXISTS ${three_js} OR NOT EXISTS ${orbit_js})
  message(FATAL_ERROR "three.js not found in ${SKELSEG_THREE_DIR}: install libjs-three (scripts/setup)")
endif()
set(view_dir ${CMAKE_CURRENT_SOURCE_DIR}/view)
set(view_files kThreeJs=${three_js} kOrbitJs=${orbit_js} kViewerJs=${view_dir}/viewer.js kRunHtml=${view_dir}/run.html
               kIndexHtml=${view_dir}/index.html kIndexJs=${view_dir}/index.js kServeHtml=${view_dir}/serve.html
               kServeJs=${view_dir}/serve.js)
set(view_inputs ${three_js} ${orbit_js} ${view_dir}/viewer.js ${view_dir}/run.html ${view_dir}/index.html
                ${view_dir}/index.js ${view_dir}/serve.html ${view_dir}/serve.js)
string(REPLACE ";" "|" view_arg "${view_files}")
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/view_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/view_assets.cpp "-DFILES=${view_arg}"
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedFiles.cmake
  DEPENDS ${view_inputs} ${PROJECT_SOURCE_DIR}/cmake/EmbedFiles.cmake
  COMMENT "Embedding skelseg view's assets"
  VERBATIM)

find_package(PNG REQUIRED)
add_library(skelseg_runners STATIC demo.cpp duo_spheres_study.cpp experiment.cpp http.cpp parameter_sweep.cpp
            run_support.cpp serve.cpp slurm.cpp view.cpp ${CMAKE_CURRENT_BINARY_DIR}/view_assets.cpp)
add_library(skelseg::runners ALIAS skelseg_runners)
skelseg_target(skelseg_runners)
target_link_libraries(skelseg_runners
  PUBLIC skelseg::pipeline tomlplusplus::tomlplusplus
  PRIVATE TBB::tbb PNG::PNG)
