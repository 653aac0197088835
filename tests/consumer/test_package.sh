#!/bin/bash
# The installed package, used as a user would: installs BUILD into a temporary prefix,
# configures and builds tests/consumer against it alone (Ninja, Release), runs both programs
# and checks with ldd that a program linking only skelmorph::skin pulls in none of OpenVDB,
# OpenEXR, libpng or OpenMesh.
# Usage: test_package.sh BUILD_DIR CONSUMER_SOURCE_DIR CMAKE; the consumer is compiled like
# the build (a sanitizer build's flags are needed to link its libraries): SKELMORPH_CXX,
# SKELMORPH_CXX_FLAGS, SKELMORPH_LINKER_FLAGS, SKELMORPH_LAUNCHER, all optional.
set -u
build=$1 src=$2 cmake=$3
cxx=${SKELMORPH_CXX:-} cxxflags=${SKELMORPH_CXX_FLAGS:-} ldflags=${SKELMORPH_LINKER_FLAGS:-}
launcher=${SKELMORPH_LAUNCHER:-}
tmp=$(mktemp -d "${TMPDIR:-/tmp}/skelmorph-package.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }
step() {  # name command...: runs it (stdout to NAME.log, stderr to NAME.err); stops the test on failure
  local name=$1; shift
  if ! "$@" >"$tmp/$name.log" 2>"$tmp/$name.err"; then
    echo "FAIL: $name: $*"; tail -n 40 "$tmp/$name.log" "$tmp/$name.err"; exit 1
  fi
}

step install "$cmake" --install "$build" --prefix "$tmp/prefix"
for h in io/atomic_file.h morph/blend.h skin/tube.h vdb/convolution.h preview/render.h scene/scene.h; do
  [ -s "$tmp/prefix/include/skelmorph/$h" ] && ok || bad "header skelmorph/$h not installed"
done
# Only the public headers, all under include/skelmorph/ (none of lib*/src/: kernels.h,
# segment_index.h, frame_skins.h, frames_detail.h).
others=$(cd "$tmp/prefix/include" && find . -type f ! -path './skelmorph/*')
[ -z "$others" ] && ok || bad "headers outside include/skelmorph: $others"
for h in kernels.h segment_index.h frame_skins.h frames_detail.h; do
  [ -z "$(find "$tmp/prefix/include" -name "$h")" ] && ok || bad "internal header $h installed"
done
installed=$(cd "$tmp/prefix/include/skelmorph" && find . -name '*.h' | wc -l)
public=$(cd "$src/../.." && find lib*/include/skelmorph -name '*.h' | wc -l)
[ "$installed" -eq "$public" ] && ok || bad "$installed headers installed, $public public headers"
# The Python package, when the build has it: in P/lib/python3/dist-packages, importable there
# by the system python3 (the one Blender runs on) with nothing else on its path.
if [ -d "$build/python/skelmorph" ]; then
  site="$tmp/prefix/lib/python3/dist-packages"
  for f in __init__.py __init__.pyi py.typed; do
    [ -f "$site/skelmorph/$f" ] && ok || bad "python package file skelmorph/$f not installed"
  done
  out=$(cd "$tmp" && PYTHONPATH="$site" /usr/bin/python3 -c 'import skelmorph, numpy as np
print(skelmorph.__file__, skelmorph.blend(np.eye(3), np.eye(3)[::-1], 0.5).shape)' 2>&1)
  case "$out" in
    "$site/skelmorph/__init__.py (3, 3)") ok ;;
    *) bad "the installed python package does not import from the prefix: $out" ;;
  esac
fi
# The program: the launcher in P/bin starts the core from P/libexec/skelmorph, also once the
# prefix has moved (the path between them is relative).
[ -x "$tmp/prefix/bin/skelmorph" ] && [ ! -e "$tmp/prefix/bin/skelmorph-core" ] && ok ||
  bad "P/bin holds not just the launcher: $(ls "$tmp/prefix/bin")"
mv "$tmp/prefix" "$tmp/moved"
out=$("$tmp/moved/bin/skelmorph" --help 2>&1)
case "$out" in
  *"Usage: skelmorph"*) ok ;;
  *) bad "the installed skelmorph does not start its core: $out" ;;
esac
# tube and blend start skelmorph-mesh, installed beside the core, which loads no OpenVDB.
[ -x "$tmp/moved/libexec/skelmorph/skelmorph-mesh" ] && ok ||
  bad "no skelmorph-mesh in P/libexec/skelmorph: $(ls "$tmp/moved/libexec/skelmorph")"
out=$(LD_DEBUG=libs "$tmp/moved/bin/skelmorph" tube --help 2>&1)
case "$out" in
  *libopenvdb*) bad "the installed skelmorph tube loaded libopenvdb" ;;
  *"Usage: skelmorph tube"*) ok ;;
  *) bad "the installed skelmorph tube does not start: $out" ;;
esac
mv "$tmp/moved" "$tmp/prefix"
config=$(find "$tmp/prefix" -name skelmorphConfig.cmake | head -n 1)
[ -n "$config" ] && ok || bad "no skelmorphConfig.cmake under the prefix"

# Only the prefix: no package registry, no build tree, nothing else on the prefix path.
step configure "$cmake" -S "$src" -B "$tmp/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF \
  ${cxx:+-DCMAKE_CXX_COMPILER="$cxx"} -DCMAKE_CXX_FLAGS="$cxxflags" \
  -DCMAKE_EXE_LINKER_FLAGS="$ldflags" ${launcher:+-DCMAKE_CXX_COMPILER_LAUNCHER="$launcher"}
grep -q "^skelmorph_DIR:PATH=$tmp/prefix/" "$tmp/build/CMakeCache.txt" && ok ||
  bad "skelmorph found elsewhere than the prefix: $(grep '^skelmorph_DIR' "$tmp/build/CMakeCache.txt")"
step build "$cmake" --build "$tmp/build" -j 2

# Tubes only, on a machine without the other dependencies: find_package(skelmorph
# COMPONENTS skin) must not look for OpenVDB, OpenMesh, OpenEXR, libpng or toml++ (each
# hidden here, so finding it fails), and the full package on the same terms must fail.
hidden="-DCMAKE_DISABLE_FIND_PACKAGE_OpenVDB=ON -DCMAKE_DISABLE_FIND_PACKAGE_OpenMesh=ON
  -DCMAKE_DISABLE_FIND_PACKAGE_OpenEXR=ON -DCMAKE_DISABLE_FIND_PACKAGE_PNG=ON
  -DCMAKE_DISABLE_FIND_PACKAGE_tomlplusplus=ON"
# shellcheck disable=SC2086
step configure_tubes "$cmake" -S "$src" -B "$tmp/tubes" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DTUBES_ONLY=ON $hidden -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF \
  ${cxx:+-DCMAKE_CXX_COMPILER="$cxx"} -DCMAKE_CXX_FLAGS="$cxxflags" \
  -DCMAKE_EXE_LINKER_FLAGS="$ldflags" ${launcher:+-DCMAKE_CXX_COMPILER_LAUNCHER="$launcher"}
step build_tubes "$cmake" --build "$tmp/tubes" -j 2
step tube_only "$tmp/tubes/tube_consumer" "$tmp/helix_only.obj" 20 8
grep -q "^vertices 162 triangles 320$" "$tmp/tube_only.log" && ok ||
  bad "tubes-only consumer: $(cat "$tmp/tube_only.log")"
# shellcheck disable=SC2086
if "$cmake" -S "$src" -B "$tmp/full_hidden" -G Ninja $hidden -DCMAKE_PREFIX_PATH="$tmp/prefix" \
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF ${cxx:+-DCMAKE_CXX_COMPILER="$cxx"} \
  >"$tmp/full_hidden.log" 2>&1; then
  bad "the whole package configured with OpenVDB hidden: the hiding proves nothing"
else
  grep -q "OpenVDB" "$tmp/full_hidden.log" && ok ||
    bad "the whole package failed without naming OpenVDB: $(tail -n 5 "$tmp/full_hidden.log")"
fi

# The tube: POINTS x SIDES ring vertices and a centre on each flat cap; 2 SIDES triangles
# between consecutive rings and a fan of SIDES on each cap.
points=60 sides=12
step tube "$tmp/build/tube_consumer" "$tmp/helix.obj" $points $sides
vertices=$((points * sides + 2)) triangles=$((2 * sides * (points - 1) + 2 * sides))
grep -qx "vertices $vertices triangles $triangles" "$tmp/tube.log" && ok ||
  bad "tube counts: $(cat "$tmp/tube.log"), expected $vertices vertices $triangles triangles"
[ -s "$tmp/helix.obj" ] && ok || bad "helix.obj missing or empty"
[ "$(grep -c '^v ' "$tmp/helix.obj")" -eq $vertices ] && ok || bad "helix.obj: v lines"
[ "$(grep -c '^f ' "$tmp/helix.obj")" -eq $triangles ] && ok || bad "helix.obj: f lines"

# A frame of the demo: every file it lists exists, is not empty, and sits in the folder.
step scene "$tmp/build/scene_consumer" "$tmp/frame" 24
listed=0
while read -r f; do
  listed=$((listed + 1))
  [ -s "$f" ] && ok || bad "scene output $f missing or empty"
done <"$tmp/scene.log"
[ "$listed" -ge 3 ] && [ "$(ls "$tmp/frame" | wc -l)" -eq "$listed" ] && ok ||
  bad "the demo frame listed $listed files; the folder has: $(ls "$tmp/frame")"

# What each program loads: skin alone brings no VDB, EXR, PNG or OpenMesh library; the
# scene program does load OpenVDB (so the check can tell).
forbidden='libopenvdb|libOpenEXR|libpng|libOpenMesh'
ldd "$tmp/build/tube_consumer" >"$tmp/tube.ldd" || bad "ldd tube_consumer"
if grep -Eq "$forbidden" "$tmp/tube.ldd"; then bad "tube_consumer loads $(grep -Eo "$forbidden" "$tmp/tube.ldd" | sort -u | tr '\n' ' ')"; else ok; fi
grep -q libtbb "$tmp/tube.ldd" && ok || bad "tube_consumer does not load TBB"
ldd "$tmp/build/scene_consumer" | grep -q libopenvdb && ok || bad "scene_consumer does not load OpenVDB"

echo "package consumer: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
