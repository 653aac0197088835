# Finding the skelmorph Python module (docs/python.md) from inside Blender.
import os
import sys

import bpy

from .scene_text import AddonError  # noqa: F401 (module.AddonError)

ADDON = __package__


def _here():
    return os.path.dirname(os.path.abspath(__file__))


def _vendor_path():
    # Installed from skelmorph_blender-VERSION.zip (Preferences > Add-ons > Install): the
    # module is inside the add-on, in skelmorph_blender/_vendor/skelmorph.
    return os.path.join(_here(), "_vendor")


def _install_tree_path():
    # Installed as P/share/skelmorph/blender/addons/skelmorph_blender: the module is in
    # P/lib/python3/dist-packages.
    prefix = os.path.normpath(os.path.join(_here(), "..", "..", "..", "..", ".."))
    return os.path.join(prefix, "lib", "python3", "dist-packages")


def _preference_path():
    try:
        prefs = bpy.context.preferences.addons[ADDON].preferences
        return bpy.path.abspath(prefs.module_path) if prefs and prefs.module_path else ""
    except (KeyError, AttributeError):
        return ""


def _import_from(path):
    """skelmorph imported from the folder `path` ahead of sys.path, which is left as it was
    (the add-on's folder goes when the add-on is removed; the module stays loaded)."""
    sys.path.insert(0, path)
    try:
        import skelmorph
        return skelmorph
    finally:
        try:
            sys.path.remove(path)
        except ValueError:
            pass


def get():
    """The skelmorph module: from the add-on's own folder (_vendor, as the zip installs it),
    then sys.path (PYTHONPATH), the add-on's preference, the install tree the add-on came
    from. Raises AddonError with what was tried."""
    mod = sys.modules.get("skelmorph")
    if mod is not None and hasattr(mod, "Scene"):
        return mod
    tried = []
    vendor = _vendor_path()
    if os.path.isdir(os.path.join(vendor, "skelmorph")):
        try:
            return _import_from(vendor)
        except ImportError as e:
            tried.append("%s (%s)" % (vendor, e))
    else:
        tried.append(vendor)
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
    raise AddonError("the skelmorph Python module is not found (or does not load): install "
                     "the add-on from skelmorph_blender-VERSION.zip (it holds the module), or "
                     "set the module's folder (P/lib/python3/dist-packages) in the add-on's "
                     "preferences or PYTHONPATH; tried " + "; ".join(tried))


class SKELMORPH_AP_preferences(bpy.types.AddonPreferences):
    bl_idname = ADDON
    module_path: bpy.props.StringProperty(
        name="Module folder", subtype="DIR_PATH",
        description="Folder holding the skelmorph package (P/lib/python3/dist-packages), "
                    "used when the add-on has no module of its own (installed from the zip) "
                    "and PYTHONPATH has none")

    def draw(self, context):
        self.layout.prop(self, "module_path")
        try:
            m = get()
            self.layout.label(text="skelmorph %s: %s" % (m.__version__, os.path.dirname(m.__file__)))
        except AddonError as e:
            self.layout.label(text=str(e)[:120], icon="ERROR")


classes = [SKELMORPH_AP_preferences]
