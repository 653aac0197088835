# Scene files: parse, evaluate (timelines and hierarchy), a frame's outputs, the memory
# budget, previews of a sequence, the run (a TBB pipeline of frames) and a frame in memory.
# The demo is scenes/fig5.toml, embedded at configure time.
set(SKELMORPH_DEMO_FILE ${PROJECT_SOURCE_DIR}/scenes/fig5.toml)
file(READ ${SKELMORPH_DEMO_FILE} SKELMORPH_DEMO_SCENE)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${SKELMORPH_DEMO_FILE})
configure_file(src/demo.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/demo.cpp @ONLY)

add_library(skelmorph_scene STATIC
  src/parse.cpp
  src/evaluate.cpp
  src/clearance.cpp
  src/frame_files.cpp
  src/outputs.cpp
  src/budget.cpp
  src/preview.cpp
  src/frame_skins.cpp
  src/deform.cpp
  src/edit.cpp
  src/caches.cpp
  src/record.cpp
  src/run.cpp
  src/summary.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/demo.cpp
)
add_library(skelmorph::scene ALIAS skelmorph_scene)
set_target_properties(skelmorph_scene PROPERTIES EXPORT_NAME scene)
target_include_directories(skelmorph_scene PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(skelmorph_scene
  PUBLIC skelmorph::morph skelmorph::skin skelmorph::vdb skelmorph::preview skelmorph::io
  PRIVATE tomlplusplus::tomlplusplus TBB::tbb $<BUILD_INTERFACE:skelmorph_warnings>)
# Records (scene/record.h) name the version that wrote each output.
set_source_files_properties(src/record.cpp PROPERTIES
  COMPILE_DEFINITIONS SKELMORPH_VERSION="${PROJECT_VERSION}")
install(DIRECTORY include/skelmorph/scene DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/skelmorph)
