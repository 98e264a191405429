# `import skelseg`: the pybind11 module, built into build/<type>/python/ (put that folder on
# sys.path: PYTHONPATH=build/release/python). The system Python of scripts/setup (Debian's
# python3-dev, pybind11-dev); skipped with a note where pybind11 is missing.
set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "pybind11 not found: the Python module is not built (scripts/setup installs pybind11-dev)")
  return()
endif()
pybind11_add_module(skelseg_python MODULE NO_EXTRAS module.cpp)
skelseg_target(skelseg_python)
target_link_libraries(skelseg_python PRIVATE skelseg::pipeline)
set_target_properties(skelseg_python PROPERTIES
  OUTPUT_NAME skelseg
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
set(SKELSEG_PYTHON_DIR ${CMAKE_BINARY_DIR}/python PARENT_SCOPE)
