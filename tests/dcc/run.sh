#!/usr/bin/env bash
# make dcc-test: skelmorph's files in headless Blender (stock features only), then the
# add-on installed from the build (cmake --install BUILD --prefix TMP/P) as a user gets it,
# and from its zip (zip_run.sh).
#   tests/dcc/run.sh SKELMORPH [BUILD_DIR]   (BUILD_DIR: default the binary's build tree)
set -euo pipefail
bin="$1"
build="${2:-$(cd "$(dirname "$1")/../.." && pwd)}"
here="$(cd "$(dirname "$0")" && pwd)"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin" run "$here/scene.toml" --out "$tmp/z" --preview --quiet
"$bin" run "$here/scene.toml" --out "$tmp/y" --up y --no-preview --quiet
# The same run with MDD caches (the scene asks for PC2 only; cache adds them).
"$bin" cache "$here/scene.toml" --out "$tmp/z" --mdd --quiet
mkdir -p "$tmp/ply"
"$bin" tube "$tmp/z/spine.0006.obj" --radius 0.2 --sides 12 --caps round --uv normalized -o "$tmp/ply/t.obj"
"$bin" tube "$tmp/z/spine.0006.obj" --radius 0.2 --sides 12 --caps round --uv normalized -o "$tmp/ply/t.ply"
# A closed loop (first point repeated at the end): a tube closed on itself, both seams.
awk 'BEGIN { for (k = 0; k < 40; k++) printf "%.17g %.17g %.17g\n", 2*cos(2*3.14159265358979*k/40), 2*sin(2*3.14159265358979*k/40), 0.3*sin(6*3.14159265358979*k/40); print "2 0 0" }' >"$tmp/ply/loop.xyz"
"$bin" tube "$tmp/ply/loop.xyz" --radius 0.2 --sides 12 --uv normalized -o "$tmp/ply/loop.obj"
"$bin" tube "$tmp/ply/loop.xyz" --radius 0.2 --sides 12 --uv normalized -o "$tmp/ply/loop.ply"
status=0
set +e
blender -b --factory-startup --python "$here/blender_check.py" -- "$tmp/z" "$tmp/y" "$tmp/ply" 2>&1 |
  grep -E '^(ok|FAIL|blender check|Error|Traceback|  File|    )'
[ "${PIPESTATUS[0]}" -eq 0 ] || status=1
set -e
# The add-on: installed, enabled from P/share/skelmorph/blender, the module from P by itself.
cmake --install "$build" --prefix "$tmp/P" >/dev/null
if [ ! -f "$tmp/P/share/skelmorph/blender/addons/skelmorph_blender/__init__.py" ]; then
  echo "FAIL cmake --install $build did not install the add-on (reconfigure the build)"; exit 1
fi
# A build of another checkout installs that checkout's add-on: test this checkout's.
src="$here/../../blender/skelmorph_blender"
dst="$tmp/P/share/skelmorph/blender/addons/skelmorph_blender"
if ! diff -rq -x __pycache__ "$src" "$dst" >/dev/null 2>&1; then
  echo "note: the add-on from $(cd "$src" && pwd), not $build's install"
  rm -rf "$dst" && cp -r "$src" "$dst" && rm -rf "$dst/__pycache__"
fi
mkdir -p "$tmp/addon"
set +e
env -u PYTHONPATH blender -b --factory-startup --python-exit-code 1 --python "$here/addon_check.py" -- \
  "$tmp/P" "$bin" "$here/scene.toml" "$tmp/addon" 2>&1 |
  grep -E '^(ok|FAIL|addon check|Error: Python|Traceback|  File|    |[A-Z][A-Za-z]*Error:)'
[ "${PIPESTATUS[0]}" -eq 0 ] || status=1
# The add-on's axial deformation against AxialBinding and Blender's Curve modifier.
mkdir -p "$tmp/deform"
env -u PYTHONPATH blender -b --factory-startup --python-exit-code 1 --python "$here/deform_check.py" -- \
  "$tmp/P" "$tmp/deform" 2>&1 |
  grep -E '^(ok|FAIL|deform check|Error: Python|Traceback|  File|    |[A-Z][A-Za-z]*Error:)'
[ "${PIPESTATUS[0]}" -eq 0 ] || status=1
# Live keys: a key curve edited moves the live blend at once; undo and redo.
env -u PYTHONPATH blender -b --factory-startup --python-exit-code 1 --python "$here/live_keys_check.py" -- \
  "$tmp/P" 2>&1 |
  grep -E '^(ok|FAIL|live keys check|note|Error: Python|Traceback|  File|    |[A-Z][A-Za-z]*Error:)'
[ "${PIPESTATUS[0]}" -eq 0 ] || status=1
# The live blend's convolution preview: skelmorph.convolve of the blend at each frame; Bake.
mkdir -p "$tmp/convolution"
env -u PYTHONPATH blender -b --factory-startup --python-exit-code 1 --python "$here/convolution_check.py" -- \
  "$tmp/P" "$tmp/convolution" 2>&1 |
  grep -E '^(ok|FAIL|convolution check|Error: Python|Traceback|  File|    |[A-Z][A-Za-z]*Error:)'
[ "${PIPESTATUS[0]}" -eq 0 ] || status=1
set -e
# The add-on from its zip (make addon-zip) in a fresh user profile, nothing set: installed,
# used, removed, installed again (zip_check.py); then a zip without the module, refused
# clearly. The zip rebuilt from copies of its inputs (other file times) is the same bytes.
"$here/zip_run.sh" "$build" "$tmp/zip" || status=1
exit "$status"
