# A project that uses the installed package, as a user's would: find_package(skelmorph) and
# one target each. tests/consumer_test.sh installs the build tree and builds this against it.
cmake_minimum_required(VERSION 3.22)
project(skelmorph_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(skelmorph 0.1 REQUIRED)

# Tubes only: skelmorph::skin must bring Eigen and TBB and nothing of OpenVDB, OpenEXR,
# libpng or OpenMesh.
add_executable(tube_consumer tube_consumer.cpp)
target_link_libraries(tube_consumer PRIVATE skelmorph::skin)

# A frame of the embedded demo through the scene library (everything under it).
add_executable(scene_consumer scene_consumer.cpp)
target_link_libraries(scene_consumer PRIVATE skelmorph::scene)
