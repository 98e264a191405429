# skelseg_target(<target>): the project's compile settings for one of its own targets.
add_library(skelseg_warnings INTERFACE)
target_compile_options(skelseg_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
  -Woverloaded-virtual -Wnull-dereference -Wimplicit-fallthrough
  $<$<BOOL:${SKELSEG_WERROR}>:-Werror>)

function(skelseg_target target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF)
  target_link_libraries(${target} PRIVATE skelseg_warnings)
endfunction()
