# The Blender add-on (pure Python, docs/dcc.md): installed as
# P/share/skelmorph/blender/addons/skelmorph_blender, so that pointing Blender's
# Preferences > File Paths > Scripts at P/share/skelmorph/blender lists it under Add-ons.
install(DIRECTORY skelmorph_blender DESTINATION share/skelmorph/blender/addons
        PATTERN __pycache__ EXCLUDE)
