cmake_minimum_required(VERSION 3.22)
project(skelmorph VERSION 0.1.0 LANGUAGES CXX)

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(SKELMORPH_TOP_LEVEL ON)
else()
  set(SKELMORPH_TOP_LEVEL OFF)
endif()
option(SKELMORPH_BUILD_TESTS "Build the GoogleTest suites" ${SKELMORPH_TOP_LEVEL})
option(SKELMORPH_BUILD_BENCH "Build the Google Benchmark programs" ${SKELMORPH_TOP_LEVEL})
option(SKELMORPH_FUZZ "Instrument for libFuzzer (clang, ASan, UBSan); fuzz targets link it" OFF)
# The Python module (python/): pybind11 and the system python3. Not in sanitizer builds (an
# instrumented extension needs the sanitizer's runtime preloaded into python).
if(SKELMORPH_TOP_LEVEL AND NOT SKELMORPH_FUZZ)
  set(_skelmorph_python_default ON)
else()
  set(_skelmorph_python_default OFF)
endif()
option(SKELMORPH_PYTHON "Build the Python module" ${_skelmorph_python_default})

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
include(GNUInstallDirs)
# Debian's FindOpenVDB.cmake (with its FindTBB and FindOpenEXR) is off CMake's module path;
# the installed package config (cmake/install.cmake) adds the same folder.
set(SKELMORPH_OPENVDB_MODULE_DIR /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB
    CACHE PATH "Folder of FindOpenVDB.cmake")
list(APPEND CMAKE_MODULE_PATH ${SKELMORPH_OPENVDB_MODULE_DIR})

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenMesh REQUIRED)
find_package(OpenVDB REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(PNG REQUIRED)

if(SKELMORPH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SKELMORPH_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
  endif()
  # Every library is instrumented for coverage and checked by ASan and UBSan.
  set(SKELMORPH_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined
                           -fno-sanitize-recover=undefined -fno-omit-frame-pointer
                           -fsanitize-ignorelist=${PROJECT_SOURCE_DIR}/tests/sanitizer_ignore.txt)
  set(SKELMORPH_FUZZ_LINK_FLAGS -fsanitize=address,undefined)
  add_compile_options(${SKELMORPH_FUZZ_FLAGS})
  add_link_options(${SKELMORPH_FUZZ_LINK_FLAGS})
endif()

# The module links the static libraries into a shared object: they are compiled as PIC.
# -fno-semantic-interposition keeps GCC inlining and calling them directly, as without PIC.
if(SKELMORPH_PYTHON)
  # The system python3 (Debian's, which Blender 3.4 runs on and python3-numpy serves), not
  # one earlier on PATH (pyenv, a virtualenv): the module must import where users run it.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 3.9 COMPONENTS Interpreter Development.Module REQUIRED)
  find_package(pybind11 2.10 CONFIG REQUIRED)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-fno-semantic-interposition)
  endif()
endif()

# Warnings for every target of the project, in one place (not part of the installed package).
add_library(skelmorph_warnings INTERFACE)
target_compile_options(skelmorph_warnings INTERFACE -Wall -Wextra -Wpedantic)

# Each folder is one stage of the data flow (docs/architecture.md); a stage links only the
# stages before it.
add_subdirectory(libio)       # skelmorph::io       atomic writer, formats, errors, interrupter
add_subdirectory(libmorph)    # skelmorph::morph    curves, frames, blending, timelines
add_subdirectory(libskin)     # skelmorph::skin     profiles, tubes, meshes (Eigen + TBB only)
add_subdirectory(libvdb)      # skelmorph::vdb      convolution surfaces, VDB files (OpenVDB)
add_subdirectory(libpreview)  # skelmorph::preview  renders, EXR, PNG, mesh reading (OpenMesh)
add_subdirectory(libscene)    # skelmorph::scene    scene files, frame outputs, budget
add_subdirectory(apps/skelmorph)
if(SKELMORPH_PYTHON)
  add_subdirectory(python)
  add_subdirectory(blender)  # the Blender add-on (pure Python, needs the module)
endif()
include(cmake/install.cmake)

if(SKELMORPH_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(SKELMORPH_BUILD_TESTS OR SKELMORPH_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(SKELMORPH_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
