# A project that uses the installed package, as a user's would: find_package(skelmorph) and
# one target each. tests/consumer/test_package.sh installs the build tree and builds this against it.
cmake_minimum_required(VERSION 3.22)
project(skelmorph_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

# TUBES_ONLY: the skin component alone, which must configure where OpenVDB, OpenMesh,
# OpenEXR, libpng and toml++ cannot be found (test_package.sh hides them).
option(TUBES_ONLY "Find and build only what uses skelmorph::skin" OFF)
if(TUBES_ONLY)
  find_package(skelmorph 0.1 REQUIRED COMPONENTS skin)
else()
  find_package(skelmorph 0.1 REQUIRED)
endif()

# Tubes only: skelmorph::skin must bring Eigen and TBB and nothing of OpenVDB, OpenEXR,
# libpng or OpenMesh.
add_executable(tube_consumer tube_consumer.cpp)
target_link_libraries(tube_consumer PRIVATE skelmorph::skin)
if(TUBES_ONLY)
  if(TARGET skelmorph::vdb OR TARGET OpenVDB::openvdb)
    message(FATAL_ERROR "COMPONENTS skin loaded skelmorph::vdb or OpenVDB")
  endif()
  return()
endif()

# A frame of the embedded demo through the scene library (everything under it).
add_executable(scene_consumer scene_consumer.cpp)
target_link_libraries(scene_consumer PRIVATE skelmorph::scene)
