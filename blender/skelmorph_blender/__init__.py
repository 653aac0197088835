# skelmorph's Blender add-on (docs/dcc.md): import a scene's output as live Blender objects,
# blend selected curve objects through the skelmorph module, blend shapes (weights as
# keyable sliders), meshes that follow a blend, a sidebar panel. By concern: module.py finds
# the skelmorph module; state.py holds the add-on's caches; scene_text.py the bpy-free rules
# (the scene text a live object is); props.py the properties; curves.py reads curve objects;
# mesh_data.py writes meshes; live.py, shapes.py and deform.py evaluate; handlers.py is the
# one place that re-evaluates (frame changes, property changes); operators.py and
# scene_import.py the operators; panel.py the sidebar.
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

if "bpy" in locals():  # F8 / script reload: pick up edited submodules (dependencies first)
    import importlib
    for _m in (scene_text, module, state, curves, mesh_data, convolution, live,  # noqa: F821
               shapes, deform, handlers, props, scene_import, panel, operators):  # noqa: F821
        importlib.reload(_m)
else:
    import bpy
    from . import (scene_text, module, state, curves, mesh_data, convolution, live, shapes, deform,
                   handlers, props, scene_import, panel, operators)

_classes = None


def register():
    global _classes
    _classes = (module.classes + props.classes + scene_import.classes + operators.classes
                + panel.classes)
    for cls in _classes:
        bpy.utils.register_class(cls)
    props.register()
    handlers.register()
    scene_import.register()


def unregister():
    scene_import.unregister()
    handlers.unregister()
    props.unregister()
    for cls in reversed(_classes or ()):
        bpy.utils.unregister_class(cls)
