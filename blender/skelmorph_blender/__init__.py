# skelmorph's Blender add-on (docs/dcc.md): import a scene's output as live Blender objects,
# blend selected curve objects through the skelmorph module, blend shapes (weights as
# keyable sliders), a sidebar panel.
bl_info = {
    "name": "skelmorph",
    "author": "skelmorph",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "3D Viewport > Sidebar (N) > skelmorph",
    "description": "Intrinsic blends of skeleton curves (Lazarus 1995): import skelmorph "
                   "scenes (tubes, convolution volumes, skeletons) and blend curve objects live",
    "category": "Animation",
}

if "bpy" in locals():  # F8 / script reload: pick up edited submodules
    import importlib
    for _m in (module, files, scene_import, live, shapes, deform, panel):  # noqa: F821
        importlib.reload(_m)
else:
    import bpy
    from . import module, files, scene_import, live, shapes, deform, panel

_classes = None


def register():
    global _classes
    _classes = (module.classes + scene_import.classes + live.classes + shapes.classes
                + deform.classes + panel.classes)
    for cls in _classes:
        bpy.utils.register_class(cls)
    live.register()
    shapes.register()
    deform.register()
    scene_import.register()


def unregister():
    scene_import.unregister()
    deform.unregister()
    shapes.unregister()
    live.unregister()
    for cls in reversed(_classes or ()):
        bpy.utils.unregister_class(cls)
