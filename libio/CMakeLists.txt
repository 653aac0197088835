# The IO layer under every library: the atomic writer, format detection, input checks, the
# error roots and the interrupter. Depends on nothing but the standard library.
add_library(skelmorph_io STATIC src/atomic_file.cpp src/commit_queue.cpp src/format.cpp
            src/heap.cpp src/input.cpp src/text.cpp)
add_library(skelmorph::io ALIAS skelmorph_io)
set_target_properties(skelmorph_io PROPERTIES EXPORT_NAME io POSITION_INDEPENDENT_CODE ON)
target_include_directories(skelmorph_io PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(skelmorph_io PRIVATE $<BUILD_INTERFACE:skelmorph_warnings>)
install(DIRECTORY include/skelmorph/io DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/skelmorph)
