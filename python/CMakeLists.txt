# The Python module: skelmorph/_skelmorph (pybind11) and the pure-Python package around it.
# Built into build/python/skelmorph (PYTHONPATH=build/python) and installed into
# P/lib/python3/dist-packages/skelmorph, where Debian's python3 and Blender 3.4 find it.
# Python3 and pybind11 are found at the top (the tests run this Python too).
set(SKELMORPH_PYTHON_DIR ${CMAKE_CURRENT_BINARY_DIR}/skelmorph)
pybind11_add_module(skelmorph_python MODULE src/module.cpp src/arrays.cpp src/work.cpp
                    src/bind_files.cpp src/bind_axial.cpp src/bind_blend.cpp
                    src/bind_mesh.cpp src/bind_convolve.cpp src/bind_scene.cpp
                    src/bind_live.cpp)
set_target_properties(skelmorph_python PROPERTIES OUTPUT_NAME _skelmorph
                      LIBRARY_OUTPUT_DIRECTORY ${SKELMORPH_PYTHON_DIR})
target_link_libraries(skelmorph_python PRIVATE skelmorph::scene TBB::tbb skelmorph_warnings)

set(SKELMORPH_PYTHON_FILES __init__.py __init__.pyi py.typed)
foreach(f ${SKELMORPH_PYTHON_FILES})
  configure_file(skelmorph/${f} ${SKELMORPH_PYTHON_DIR}/${f} COPYONLY)
endforeach()

set(SKELMORPH_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "Where the Python package is installed, under the prefix")
install(TARGETS skelmorph_python LIBRARY DESTINATION ${SKELMORPH_PYTHON_INSTALL_DIR}/skelmorph)
list(TRANSFORM SKELMORPH_PYTHON_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/skelmorph/)
install(FILES ${SKELMORPH_PYTHON_FILES} DESTINATION ${SKELMORPH_PYTHON_INSTALL_DIR}/skelmorph)
