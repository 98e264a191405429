# Optional peer baseline (CGAL 5.5 from libcgal-dev): built when CGAL is found.
add_executable(cgal_segment cgal_segment.cpp)
target_link_libraries(cgal_segment PRIVATE CGAL::CGAL Eigen3::Eigen)
target_compile_options(cgal_segment PRIVATE -w)  # third-party headers; not held to our warnings
