#!/usr/bin/env bash
# The add-on installed from skelmorph_blender-VERSION.zip (tests/dcc/run.sh runs it; docs/dcc.md,
# "Install from a zip"):
#   tests/dcc/zip_run.sh BUILD_DIR TMP
# 1. The zip rebuilt by blender/make_addon_zip.py from copies of its inputs with other file
#    times is the same bytes, twice; and it is the build's zip (the blender_zip target) when
#    BUILD_DIR is this checkout's build (another checkout's build: this checkout's add-on with
#    the build's module is tested, as run.sh does).
# 2. zip_check.py in a fresh Blender user profile (BLENDER_USER_CONFIG, BLENDER_USER_SCRIPTS
#    in TMP, no PYTHONPATH, --factory-startup): install, enable, import_scene, blend_selected,
#    disable, remove, install and enable again; the module loaded from the add-on's folder.
# 3. The same zip without its module: enabled, import_scene refused naming where it looked.
set -euo pipefail
build="$1"
tmp="$2"
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
mkdir -p "$tmp"
version=$(sed -n 's/^project(skelmorph VERSION \([0-9.]*\).*/\1/p' "$root/CMakeLists.txt")
if ! cmake --build "$build" --target blender_zip >"$tmp/build.log" 2>&1; then
  cat "$tmp/build.log"; echo "FAIL cmake --build $build --target blender_zip"; exit 1
fi
zip="$build/skelmorph_blender-$version.zip"
[ -f "$zip" ] || { echo "FAIL the blender_zip target wrote no $zip"; exit 1; }
module="$build/python/skelmorph"
status=0

for k in 1 2; do
  rm -rf "$tmp/src$k" && mkdir -p "$tmp/src$k"
  cp -r "$root/blender/skelmorph_blender" "$tmp/src$k/skelmorph_blender"
  cp -r "$module" "$tmp/src$k/skelmorph"
  [ "$k" = 2 ] && find "$tmp/src2" -exec touch -h -d '2001-02-03 04:05:06' {} +
  /usr/bin/python3 "$root/blender/make_addon_zip.py" --addon "$tmp/src$k/skelmorph_blender" \
    --module "$tmp/src$k/skelmorph" --version "$version" -o "$tmp/again$k.zip"
done
if cmp -s "$tmp/again1.zip" "$tmp/again2.zip"; then
  echo "ok   the zip rebuilt from copies of its inputs (other file times) is the same bytes"
else
  echo "FAIL the zip rebuilt from the same inputs differs"; status=1
fi
home=$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' "$build/CMakeCache.txt")
if [ "$(cd "$home" 2>/dev/null && pwd -P)" = "$(cd "$root" && pwd -P)" ]; then
  if cmp -s "$zip" "$tmp/again1.zip"; then
    echo "ok   $zip (make addon-zip) is those bytes"
  else
    echo "FAIL $zip (make addon-zip) is not the zip of its inputs (rebuild it)"; status=1
  fi
else
  echo "note: $build is the build of $home: testing this checkout's add-on with its module"
  zip="$tmp/again1.zip"
fi

# $(blender_in_profile NAME args...): zip_check.py in a fresh profile TMP/NAME.
blender_in_profile() {
  local p="$tmp/$1"; shift
  mkdir -p "$p/work"
  env -u PYTHONPATH BLENDER_USER_CONFIG="$p/config" BLENDER_USER_SCRIPTS="$p/scripts" \
    blender -b --factory-startup --python-exit-code 1 --python "$here/zip_check.py" -- "$@" 2>&1 |
    grep -E '^(ok|FAIL|zip check|Error: Python|Traceback|  File|    |[A-Z][A-Za-z]*Error:)'
  return "${PIPESTATUS[0]}"
}
blender_in_profile profile "$zip" "$here/scene.toml" "$tmp/profile/work" || status=1
/usr/bin/python3 - "$zip" "$tmp/no_module.zip" <<'EOF'
import sys
import zipfile
with zipfile.ZipFile(sys.argv[1]) as a, zipfile.ZipFile(sys.argv[2], "w", zipfile.ZIP_DEFLATED) as b:
    for i in a.infolist():
        if "/_vendor/" not in i.filename:
            b.writestr(i, a.read(i))
EOF
blender_in_profile no_module "$tmp/no_module.zip" "$here/scene.toml" "$tmp/no_module/work" --no-module ||
  status=1
exit "$status"
