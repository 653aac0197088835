#!/usr/bin/env bash
# make dcc-test: skelmorph's files in headless Blender (stock features only).
#   tests/dcc/run.sh SKELMORPH
set -euo pipefail
bin="$1"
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
blender -b --factory-startup --python "$here/blender_check.py" -- "$tmp/z" "$tmp/y" "$tmp/ply" 2>&1 |
  grep -E '^(ok|FAIL|blender check|Error|Traceback|  File|    )' ; exit "${PIPESTATUS[0]}"
