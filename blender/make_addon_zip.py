"""Writes skelmorph_blender-VERSION.zip: the add-on as Blender's Preferences > Add-ons >
Install takes it, with the compiled module inside it (docs/dcc.md, "Install from a zip"):

    skelmorph_blender/__init__.py, ...            the add-on (blender/skelmorph_blender)
    skelmorph_blender/_vendor/skelmorph/...       the skelmorph package and _skelmorph*.so

The add-on's loader (skelmorph_blender/module.py) imports skelmorph from _vendor first.
Deterministic: entries sorted, every timestamp 1980-01-01 00:00, fixed permissions, so that
the same inputs give the same bytes. Run by the blender_zip target (blender/CMakeLists.txt):

    python3 make_addon_zip.py --addon DIR --module DIR --version X.Y.Z -o OUT.zip

--version must be the add-on's bl_info version (refused otherwise). Exits 2 on bad input
(a missing folder, no compiled module, a version mismatch), 1 if the zip cannot be written;
no partial zip is left."""
import argparse
import ast
import os
import sys
import zipfile

ADDON = "skelmorph_blender"
VENDOR = ADDON + "/_vendor/skelmorph"
STAMP = (1980, 1, 1, 0, 0, 0)
SKIP_DIRS = {"__pycache__"}
SKIP_SUFFIXES = (".pyc", ".pyo", "~", ".swp")


class BadInput(Exception):
    pass


def bl_info_version(addon):
    """bl_info["version"] of the add-on's __init__.py as "X.Y.Z" (read, not imported: it
    imports bpy)."""
    path = os.path.join(addon, "__init__.py")
    try:
        with open(path, encoding="utf-8") as f:
            tree = ast.parse(f.read(), path)
    except (OSError, SyntaxError) as e:
        raise BadInput("%s: %s" % (path, e))
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", "") == "bl_info" for t in node.targets):
            info = ast.literal_eval(node.value)
            return ".".join(str(v) for v in info["version"])
    raise BadInput("%s: no bl_info" % path)


def files_under(root, arc_root):
    """(path on disk, name in the zip) of every file under root but caches, sorted."""
    out = []
    for d, dirs, names in os.walk(root):
        dirs[:] = [x for x in dirs if x not in SKIP_DIRS]
        for n in names:
            if n.endswith(SKIP_SUFFIXES):
                continue
            p = os.path.join(d, n)
            out.append((p, arc_root + "/" + os.path.relpath(p, root).replace(os.sep, "/")))
    return out


def entries(addon, module):
    if not os.path.isfile(os.path.join(addon, "__init__.py")):
        raise BadInput("--addon %s: no add-on there (no __init__.py)" % addon)
    if not os.path.isfile(os.path.join(module, "__init__.py")):
        raise BadInput("--module %s: no skelmorph package there (no __init__.py)" % module)
    if not any(n.startswith("_skelmorph") and n.endswith(".so") for n in os.listdir(module)):
        raise BadInput("--module %s: no compiled module _skelmorph*.so (build skelmorph_python)"
                       % module)
    addon_files = [e for e in files_under(addon, ADDON) if not e[1].startswith(ADDON + "/_vendor/")]
    # The package's own files only (its folder in the build may hold other things).
    module_files = [(os.path.join(module, n), VENDOR + "/" + n) for n in os.listdir(module)
                    if os.path.isfile(os.path.join(module, n))
                    and (n.endswith((".py", ".pyi")) or n == "py.typed"
                         or (n.startswith("_skelmorph") and n.endswith(".so")))]
    return sorted(addon_files + module_files, key=lambda e: e[1])


def write(out, items):
    tmp = out + ".part"
    try:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED, compresslevel=9) as z:
            for path, name in items:
                info = zipfile.ZipInfo(name, STAMP)
                info.compress_type = zipfile.ZIP_DEFLATED
                info.create_system = 3  # Unix, so that the permissions below are read
                mode = 0o755 if name.endswith(".so") else 0o644
                info.external_attr = (0o100000 | mode) << 16
                with open(path, "rb") as f:
                    z.writestr(info, f.read(), compresslevel=9)
        os.replace(tmp, out)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--addon", required=True, help="the add-on folder (blender/skelmorph_blender)")
    ap.add_argument("--module", required=True, help="the built package (build/python/skelmorph)")
    ap.add_argument("--version", required=True, help="the project's version, X.Y.Z")
    ap.add_argument("-o", "--output", required=True, help="the zip to write")
    a = ap.parse_args(argv)
    try:
        have = bl_info_version(a.addon)
        if have != a.version:
            raise BadInput("%s/__init__.py: bl_info version %s is not the project's %s "
                           "(CMakeLists.txt project VERSION): make them the same"
                           % (a.addon, have, a.version))
        items = entries(a.addon, a.module)
    except BadInput as e:
        print("make_addon_zip: " + str(e), file=sys.stderr)
        return 2
    try:
        write(a.output, items)
    except OSError as e:
        print("make_addon_zip: writing %s: %s" % (a.output, e), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
