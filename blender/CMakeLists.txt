# The Blender add-on (pure Python, docs/dcc.md): installed as
# P/share/skelmorph/blender/addons/skelmorph_blender, so that pointing Blender's
# Preferences > File Paths > Scripts at P/share/skelmorph/blender lists it under Add-ons.
install(DIRECTORY skelmorph_blender DESTINATION share/skelmorph/blender/addons
        PATTERN __pycache__ EXCLUDE)

# skelmorph_blender-VERSION.zip (docs/dcc.md, "Install from a zip"): the add-on with the
# compiled module inside it (skelmorph_blender/_vendor/skelmorph), for Preferences >
# Add-ons > Install; the add-on's loader (module.py) imports the module from there first.
# Written by make_addon_zip.py, deterministic (sorted entries, fixed times and modes);
# VERSION is the project's, which must be the add-on's bl_info version (the script checks).
# Built with the default target (`make addon-zip` builds only it) and installed as
# P/share/skelmorph/blender/skelmorph_blender-VERSION.zip, component blender_zip.
set(SKELMORPH_ADDON_ZIP ${PROJECT_BINARY_DIR}/skelmorph_blender-${PROJECT_VERSION}.zip)
file(GLOB SKELMORPH_ADDON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/skelmorph_blender/*.py)
add_custom_command(
  OUTPUT ${SKELMORPH_ADDON_ZIP}
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/make_addon_zip.py
          --addon ${CMAKE_CURRENT_SOURCE_DIR}/skelmorph_blender
          --module $<TARGET_FILE_DIR:skelmorph_python>
          --version ${PROJECT_VERSION} -o ${SKELMORPH_ADDON_ZIP}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/make_addon_zip.py ${SKELMORPH_ADDON_SOURCES}
          skelmorph_python $<TARGET_FILE:skelmorph_python>
          $<TARGET_FILE_DIR:skelmorph_python>/__init__.py $<TARGET_FILE_DIR:skelmorph_python>/__init__.pyi
  COMMENT "Writing skelmorph_blender-${PROJECT_VERSION}.zip (the add-on and the module)"
  VERBATIM)
add_custom_target(blender_zip ALL DEPENDS ${SKELMORPH_ADDON_ZIP})
# Installed by cmake/install.cmake (component blender_zip).
set(SKELMORPH_ADDON_ZIP ${SKELMORPH_ADDON_ZIP} PARENT_SCOPE)
