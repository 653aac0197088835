# The command line program: options, signals, progress; the work, and the scheduling of a
# run's frames (scene/run.h), is in the libraries. No TBB here.
#
# `skelmorph` is a launcher (launcher.cpp, the C library only) that starts `skelmorph-core`,
# the program (for tube and blend `skelmorph-mesh`, below), with glibc's heap on transparent
# huge pages (docs/performance.md, "Huge pages"). Building the target skelmorph builds all
# three; tests and benchmarks run the launcher.
add_executable(skelmorph_core main.cpp signals.cpp cmd_blend.cpp cmd_run.cpp cmd_check.cpp
               cmd_tube.cpp cmd_convolve.cpp cmd_render.cpp cmd_cache.cpp cmd_deform.cpp
               frame_range.cpp)
set_target_properties(skelmorph_core PROPERTIES OUTPUT_NAME skelmorph-core)
target_link_libraries(skelmorph_core PRIVATE skelmorph::scene skelmorph::vdb skelmorph::preview
                      skelmorph::skin skelmorph::morph skelmorph::io CLI11::CLI11
                      skelmorph_warnings)

# `skelmorph-mesh`: the commands that need no OpenVDB (tube, blend), which the launcher starts
# for them: it loads neither libopenvdb nor the libraries it brings (their relocations are
# 40 ms of every start of the core; docs/performance.md). No scene header reaches these
# files (app.h holds none; scene_arg.h is for run and cache): OpenVDB's headers would bring
# its static objects, and with them the library. --as-needed drops what the static
# libraries' interfaces name but no object uses.
add_executable(skelmorph_mesh main.cpp signals.cpp cmd_blend.cpp cmd_tube.cpp cmd_deform.cpp
               frame_range.cpp)
set_target_properties(skelmorph_mesh PROPERTIES OUTPUT_NAME skelmorph-mesh)
target_compile_definitions(skelmorph_mesh PRIVATE SKELMORPH_MESH_CORE)
target_link_options(skelmorph_mesh PRIVATE -Wl,--as-needed)
target_link_libraries(skelmorph_mesh PRIVATE skelmorph::skin skelmorph::morph skelmorph::io
                      CLI11::CLI11 skelmorph_warnings)

add_executable(skelmorph launcher.cpp)
target_link_libraries(skelmorph PRIVATE skelmorph_warnings)
# Where the installed core is from the installed launcher (cmake/install.cmake): relative
# when both folders are under the prefix (they move with `--prefix`), else absolute.
include(GNUInstallDirs)
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBEXECDIR}" OR IS_ABSOLUTE "${CMAKE_INSTALL_BINDIR}")
  set(core_from_bin "${CMAKE_INSTALL_FULL_LIBEXECDIR}/skelmorph")
else()
  file(RELATIVE_PATH core_from_bin "${CMAKE_INSTALL_FULL_BINDIR}"
       "${CMAKE_INSTALL_FULL_LIBEXECDIR}/skelmorph")
endif()
target_compile_definitions(skelmorph PRIVATE SKELMORPH_CORE_FROM_BIN="${core_from_bin}")
target_link_options(skelmorph PRIVATE -Wl,--as-needed)  # libc alone: no libstdc++ to load
add_dependencies(skelmorph skelmorph_core skelmorph_mesh)
