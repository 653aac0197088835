"""A stand-in for bpy's UILayout, enough to run a panel's draw headless (addon_check.py,
convolution_check.py): it records what the panel shows as (data, property, text, slider)
rows, labels as (None, "label", text, False), and checks that every property and operator
the panel names exists."""
import bpy


class FakeLayout:
    active = True

    def __init__(self, shown):
        self.shown = shown

    def prop(self, data, name, **kw):
        assert hasattr(data, name), name
        self.shown.append((data, name, kw.get("text"), kw.get("slider", False)))

    def operator(self, idname, **kw):
        mod, op = idname.split(".")
        assert hasattr(getattr(bpy.ops, mod), op), idname
        return type("Op", (), {})()

    def label(self, **kw):
        self.shown.append((None, "label", kw.get("text"), False))

    def column(self, **kw):
        return self

    row = box = split = column
