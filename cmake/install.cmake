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

# One export set per library (skelmorph_<lib>Targets.cmake), so that find_package(skelmorph
# COMPONENTS skin) loads that library and the ones it links, and finds only their
# dependencies (skelmorphConfig.cmake.in); a target naming another library's target refers
# to it as skelmorph::<lib>, from that library's own file.
foreach(lib io morph skin vdb preview scene)
  install(TARGETS skelmorph_${lib}
          EXPORT skelmorph_${lib}Targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT skelmorph_${lib}Targets NAMESPACE skelmorph:: DESTINATION ${SKELMORPH_CMAKE_DIR})
endforeach()
install(TARGETS skelmorph RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The programs the launcher starts (apps/skelmorph/launcher.cpp looks here, or beside itself).
install(TARGETS skelmorph_core skelmorph_mesh
        RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/skelmorph)

# Headers: each lib*/CMakeLists.txt installs its include/skelmorph/<name>/ into
# include/skelmorph/ (included as <skelmorph/<name>/...>) and names include/ in its
# $<INSTALL_INTERFACE:include> (so no INCLUDES DESTINATION here, which would add it twice).
# Internal headers (lib*/src/) are not installed.

configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/skelmorphConfig.cmake.in
  ${SKELMORPH_PACKAGE_BUILD_DIR}/skelmorphConfig.cmake INSTALL_DESTINATION ${SKELMORPH_CMAKE_DIR}
  NO_SET_AND_CHECK_MACRO)
write_basic_package_version_file(${SKELMORPH_PACKAGE_BUILD_DIR}/skelmorphConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${SKELMORPH_PACKAGE_BUILD_DIR}/skelmorphConfig.cmake
              ${SKELMORPH_PACKAGE_BUILD_DIR}/skelmorphConfigVersion.cmake
        DESTINATION ${SKELMORPH_CMAKE_DIR})

# The Blender add-on as a zip with the compiled module inside (blender/CMakeLists.txt,
# docs/dcc.md "Install from a zip"): P/share/skelmorph/blender/skelmorph_blender-VERSION.zip,
# in the default install and alone with `cmake --install build --component blender_zip`.
if(TARGET blender_zip)
  install(FILES ${SKELMORPH_ADDON_ZIP} DESTINATION share/skelmorph/blender COMPONENT blender_zip)
endif()
