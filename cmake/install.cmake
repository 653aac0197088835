# Install rules and the exported CMake package: after `cmake --install build --prefix P`,
# a project with find_package(skelmorph) links skelmorph::io, skelmorph::morph,
# skelmorph::skin, skelmorph::vdb, skelmorph::preview and skelmorph::scene
# (tests/consumer is such a project; CTest's package_consumer builds it).
#
# The libraries are static: what each links PRIVATE (TBB, OpenMesh, OpenEXR, libpng,
# toml++) still goes on the consumer's link line as $<LINK_ONLY:...>, so the package config
# finds those too. The warnings target is linked as $<BUILD_INTERFACE:...> and never exported.
include(CMakePackageConfigHelpers)
set(SKELMORPH_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/skelmorph)
# Not the build folder itself: find_package would take a config there for an installed one.
set(SKELMORPH_PACKAGE_BUILD_DIR ${PROJECT_BINARY_DIR}/package)
set(SKELMORPH_LIBRARIES skelmorph_io skelmorph_morph skelmorph_skin skelmorph_vdb
                        skelmorph_preview skelmorph_scene)

install(TARGETS ${SKELMORPH_LIBRARIES}
        EXPORT skelmorphTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS skelmorph RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT skelmorphTargets NAMESPACE skelmorph:: DESTINATION ${SKELMORPH_CMAKE_DIR})

# Headers: each lib*/CMakeLists.txt installs its include/<name>/ and names that folder in its
# $<INSTALL_INTERFACE:include> (so no INCLUDES DESTINATION here, which would add it twice).

configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/skelmorphConfig.cmake.in
  ${SKELMORPH_PACKAGE_BUILD_DIR}/skelmorphConfig.cmake INSTALL_DESTINATION ${SKELMORPH_CMAKE_DIR}
  NO_SET_AND_CHECK_MACRO)
write_basic_package_version_file(${SKELMORPH_PACKAGE_BUILD_DIR}/skelmorphConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${SKELMORPH_PACKAGE_BUILD_DIR}/skelmorphConfig.cmake
              ${SKELMORPH_PACKAGE_BUILD_DIR}/skelmorphConfigVersion.cmake
        DESTINATION ${SKELMORPH_CMAKE_DIR})
