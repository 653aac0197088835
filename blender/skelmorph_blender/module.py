# Finding the skelmorph Python module (docs/python.md) from inside Blender.
import os
import sys

import bpy

ADDON = __package__


class AddonError(Exception):
    """A message for the user (operators report it; never a traceback)."""


def _install_tree_path():
    # Installed as P/share/skelmorph/blender/addons/skelmorph_blender: the module is in
    # P/lib/python3/dist-packages.
    here = os.path.dirname(os.path.abspath(__file__))
    prefix = os.path.normpath(os.path.join(here, "..", "..", "..", "..", ".."))
    return os.path.join(prefix, "lib", "python3", "dist-packages")


def _preference_path():
    try:
        prefs = bpy.context.preferences.addons[ADDON].preferences
        return bpy.path.abspath(prefs.module_path) if prefs and prefs.module_path else ""
    except (KeyError, AttributeError):
        return ""


def get():
    """The skelmorph module: from sys.path (PYTHONPATH), the add-on's preference, or the
    install tree the add-on came from. Raises AddonError with what was tried."""
    mod = sys.modules.get("skelmorph")
    if mod is not None and hasattr(mod, "Scene"):
        return mod
    tried = []
    for path in [""] + [p for p in (_preference_path(), _install_tree_path()) if p]:
        if path:
            if not os.path.isdir(os.path.join(path, "skelmorph")):
                tried.append(path)
                continue
            if path not in sys.path:
                sys.path.append(path)
        try:
            import skelmorph
            return skelmorph
        except ImportError as e:
            tried.append((path or "sys.path") + " (" + str(e) + ")")
    raise AddonError("the skelmorph Python module is not found: set its folder "
                     "(P/lib/python3/dist-packages) in the add-on's preferences or PYTHONPATH; "
                     "tried " + "; ".join(tried))


class SKELMORPH_AP_preferences(bpy.types.AddonPreferences):
    bl_idname = ADDON
    module_path: bpy.props.StringProperty(
        name="Module folder", subtype="DIR_PATH",
        description="Folder holding the skelmorph package (P/lib/python3/dist-packages); "
                    "empty: PYTHONPATH, then the install tree of this add-on")

    def draw(self, context):
        self.layout.prop(self, "module_path")
        try:
            m = get()
            self.layout.label(text="skelmorph %s: %s" % (m.__version__, os.path.dirname(m.__file__)))
        except AddonError as e:
            self.layout.label(text=str(e)[:120], icon="ERROR")


classes = [SKELMORPH_AP_preferences]
