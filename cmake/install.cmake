# Install rules and the exported CMake package: after `cmake --install build --prefix P`,
# a project with find_package(skelmorph) links skelmorph::morph, skelmorph::skin,
# skelmorph::vdb, skelmorph::preview, skelmorph::scene (and skelmorph::io under them).
include(CMakePackageConfigHelpers)
set(SKELMORPH_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/skelmorph)
install(TARGETS skelmorph_io skelmorph_morph skelmorph_skin skelmorph_vdb skelmorph_preview
                skelmorph_scene
        EXPORT skelmorphTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS skelmorph RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT skelmorphTargets NAMESPACE skelmorph:: DESTINATION ${SKELMORPH_CMAKE_DIR})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/skelmorphConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/skelmorphConfig.cmake INSTALL_DESTINATION ${SKELMORPH_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/skelmorphConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/skelmorphConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/skelmorphConfigVersion.cmake
        DESTINATION ${SKELMORPH_CMAKE_DIR})
