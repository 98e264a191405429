# Install rules, the exported CMake package and the Debian package (docs/install.md).
#
# The library: one shared object, libskelseg.so, holding every stage (core … pipeline) whole.
# A consumer links the one target skelseg::skelseg and needs only the dependencies the public
# headers include (Eigen, OpenMesh, nlohmann-json, fmt, spdlog); OpenVDB, TBB, maxflow and FFTW
# stay private to the shared object. The program and the Python module keep linking the stage
# archives statically, as in the build tree.
include(CMakePackageConfigHelpers)

set(skelseg_stages skelseg_core skelseg_voxel skelseg_skeleton skelseg_sweep skelseg_graphcut skelseg_pipeline)
# (CMake wants a source of the target's own: the stages' archives bring the code.)
file(WRITE ${PROJECT_BINARY_DIR}/generated/library.cpp "// libskelseg.so: the stage archives, linked whole (cmake/Install.cmake).\n")
add_library(skelseg_library SHARED ${PROJECT_BINARY_DIR}/generated/library.cpp)
add_library(skelseg::skelseg ALIAS skelseg_library)
target_link_libraries(skelseg_library PRIVATE skelseg_pipeline)
string(REPLACE ";" "," stage_list "${skelseg_stages}")
set_target_properties(skelseg_library PROPERTIES
  OUTPUT_NAME skelseg EXPORT_NAME skelseg
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  LINK_LIBRARY_OVERRIDE "WHOLE_ARCHIVE,${stage_list}"
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
target_link_libraries(skelseg_library INTERFACE OpenMeshCore Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt
                                                spdlog::spdlog)
target_compile_features(skelseg_library INTERFACE cxx_std_20)
# Headers include each other as "core/mesh.hpp": include/skelseg on the path, and include/ for
# a consumer who writes <skelseg/core/mesh.hpp>.
target_include_directories(skelseg_library INTERFACE
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/skelseg> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

# Where the Python module goes under the prefix: the interpreter's platform library folder
# (Debian's scheme, lib/python3/dist-packages, where the interpreter has it).
execute_process(
  COMMAND ${Python_EXECUTABLE} -c
          "import sysconfig; s = 'deb_system' if 'deb_system' in sysconfig.get_scheme_names() else 'posix_prefix'; print(sysconfig.get_path('platlib', s, vars={'platbase': '@', 'base': '@'})[2:])"
  OUTPUT_VARIABLE python_dir OUTPUT_STRIP_TRAILING_WHITESPACE)
set(SKELSEG_PYTHON_INSTALL_DIR "${python_dir}" CACHE STRING "The Python module's folder under the install prefix")

install(TARGETS skelseg RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS skelseg_library EXPORT skelsegTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
if(TARGET skelseg_python)
  install(TARGETS skelseg_python LIBRARY DESTINATION ${SKELSEG_PYTHON_INSTALL_DIR})
endif()
# The API: the stages' headers, without their internals (detail/) and the OpenVDB adapters.
install(DIRECTORY core voxel skeleton sweep graphcut pipeline
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/skelseg
        FILES_MATCHING PATTERN "*.hpp"
        PATTERN "detail" EXCLUDE
        PATTERN "vdb_common.hpp" EXCLUDE
        PATTERN "field_direct.hpp" EXCLUDE
        PATTERN "view" EXCLUDE)
install(FILES README.md CHANGELOG.md LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs PATTERN "api" EXCLUDE)

set(config_dir ${CMAKE_INSTALL_LIBDIR}/cmake/skelseg)
install(EXPORT skelsegTargets NAMESPACE skelseg:: DESTINATION ${config_dir})
configure_package_config_file(cmake/skelsegConfig.cmake.in ${PROJECT_BINARY_DIR}/skelsegConfig.cmake
                              INSTALL_DESTINATION ${config_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/skelsegConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/skelsegConfig.cmake ${PROJECT_BINARY_DIR}/skelsegConfigVersion.cmake
        DESTINATION ${config_dir})

# The .deb: `cpack -G DEB` in the build folder (scripts/check-install builds, installs and removes
# it). Runtime dependencies from dpkg-shlibdeps; the Python module needs the interpreter it was
# built for.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME skelseg)
set(CPACK_PACKAGE_VENDOR "skelseg")
set(CPACK_PACKAGE_CONTACT "skelseg maintainers <skelseg@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
execute_process(COMMAND ${Python_EXECUTABLE} -c "import sys; print(sys.version_info[0], sys.version_info[1])"
                OUTPUT_VARIABLE py OUTPUT_STRIP_TRAILING_WHITESPACE)
string(REPLACE " " ";" py "${py}")
list(GET py 0 py_major)
list(GET py 1 py_minor)
math(EXPR py_next "${py_minor} + 1")
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3 (>= ${py_major}.${py_minor}), python3 (<< ${py_major}.${py_next}), python3-numpy")
set(CPACK_PACKAGE_DIRECTORY ${PROJECT_BINARY_DIR}/package)
include(CPack)
