#!/usr/bin/env bash
# skelmorph deform (docs/deform.md): a bar bent onto an arc of its length, at rest, moved
# rigidly, the file's other lines kept, options and bad input (exit codes, messages, no file).
set -u
bin="$1"
data="$2"
here="$(dirname "${BASH_SOURCE[0]}")"
# shellcheck source=checks.sh
source "$here/checks.sh"
py=/usr/bin/python3
$py "$here/deform/make_cases.py" "$tmp"
measure() { $py "$here/deform/measure.py" "$@"; }
small() { awk -v d="$1" -v e="$2" 'BEGIN { exit !(d <= e) }'; }
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }

check help 0 "$bin" deform --help
grep -q "Example" "$tmp/stdout" && ok || bad "deform --help has no example"
# The rest curve as target gives the mesh back (1e-12 of its size, 2), every other line kept.
check at-rest 0 "$bin" deform "$tmp/bar.obj" --rest "$tmp/rest.xyz" --to "$tmp/rest.xyz" -o "$tmp/rest.obj"
small "$(measure rest "$tmp/bar.obj" "$tmp/rest.obj")" 2e-12 && ok || bad "at rest: moved $(measure rest "$tmp/bar.obj" "$tmp/rest.obj")"
measure same "$tmp/bar.obj" "$tmp/rest.obj" && ok || bad "at rest: lines other than v and vn changed"
# A rigid motion of the target moves the mesh rigidly (curves framed by their own shape; a
# straight rest leaves the roll free, so the rest is the arc).
check rigid 0 "$bin" deform "$tmp/bar.obj" --rest "$tmp/arc.xyz" --to "$tmp/moved.xyz" -o "$tmp/moved.obj"
small "$(measure rigid "$tmp/bar.obj" "$tmp/moved.obj")" 1e-11 && ok || bad "rigid: off by $(measure rigid "$tmp/bar.obj" "$tmp/moved.obj")"
# Bent onto an arc of the same length: every vertex keeps its distance to the skeleton (within
# 0.3 % of R on 64 points: the chords lie inside the circle), the normals point away from it,
# the faces, UVs, material and object lines are the input's.
check arc 0 "$bin" deform "$tmp/bar.obj" --rest "$tmp/rest.xyz" --to "$tmp/arc.xyz" -o "$tmp/arc.obj"
small "$(measure arc "$tmp/arc.obj")" 3e-3 && ok || bad "arc: distance to the skeleton off by $(measure arc "$tmp/arc.obj") R"
small "$(measure normals "$tmp/arc.obj")" 3e-3 && ok || bad "arc: normals not radial: $(measure normals "$tmp/arc.obj")"
measure same "$tmp/bar.obj" "$tmp/arc.obj" && ok || bad "arc: lines other than v and vn changed"
# Shared normals (Blender's OBJ exporter: one vn a side, used by every ring): each is split
# into one a vertex, so every vertex's normal turns with it; at rest the file reads back with
# the same corners (vertex, vt, normal numbers), every line but v, vn and f the input's.
check shared-rest 0 "$bin" deform "$tmp/bar_shared.obj" --rest "$tmp/rest.xyz" --to "$tmp/rest.xyz" -o "$tmp/shared-rest.obj"
small "$(measure rest "$tmp/bar_shared.obj" "$tmp/shared-rest.obj")" 2e-12 && ok || bad "shared at rest: moved $(measure rest "$tmp/bar_shared.obj" "$tmp/shared-rest.obj")"
measure corners "$tmp/bar_shared.obj" "$tmp/shared-rest.obj" && ok || bad "shared at rest: corners or other lines changed"
check shared-arc 0 "$bin" deform "$tmp/bar_shared.obj" --rest "$tmp/rest.xyz" --to "$tmp/arc.xyz" -o "$tmp/shared-arc.obj"
small "$(measure arc "$tmp/shared-arc.obj")" 3e-3 && ok || bad "shared arc: distance to the skeleton off by $(measure arc "$tmp/shared-arc.obj") R"
small "$(measure normals "$tmp/shared-arc.obj")" 3e-3 && ok || bad "shared arc: normals not radial: $(measure normals "$tmp/shared-arc.obj")"
# --keys K0 K1 --t 0 is the rest (the blend gives its first key back), --t 1 the arc's shape.
check keys-0 0 "$bin" deform "$tmp/bar.obj" --keys "$tmp/rest.xyz" "$tmp/arc.xyz" --t 0 -o "$tmp/k0.obj"
small "$(measure rest "$tmp/bar.obj" "$tmp/k0.obj")" 1e-11 && ok || bad "keys at t = 0: moved $(measure rest "$tmp/bar.obj" "$tmp/k0.obj")"
check keys-1 0 "$bin" deform "$tmp/bar.obj" --keys "$tmp/rest.xyz" "$tmp/arc.xyz" --t 1 -o "$tmp/k1.obj"
small "$(measure arc "$tmp/k1.obj")" 3e-3 && ok || bad "keys at t = 1: distance off by $(measure arc "$tmp/k1.obj") R"
# A zone smaller than the bar's radius: nothing moves (weight 0 keeps the input's text).
check zone 0 "$bin" deform "$tmp/bar.obj" --rest "$tmp/rest.xyz" --to "$tmp/arc.xyz" --zone 0.05 -o "$tmp/zone.obj"
cmp -s <(grep '^v ' "$tmp/bar.obj") <(grep '^v ' "$tmp/zone.obj") && ok || bad "zone 0.05: vertices at 0.1 moved"
# A falloff as a percentage of the zone (skin::parseFalloff): 50% of 0.08 is 0.04 world units.
check falloff-percent 0 "$bin" deform "$tmp/bar.obj" --rest "$tmp/rest.xyz" --to "$tmp/arc.xyz" --zone 0.08 --falloff 50% -o "$tmp/fp.obj"
check falloff-world 0 "$bin" deform "$tmp/bar.obj" --rest "$tmp/rest.xyz" --to "$tmp/arc.xyz" --zone 0.08 --falloff 0.04 -o "$tmp/fw.obj"
cmp -s "$tmp/fp.obj" "$tmp/fw.obj" && ok || bad "--falloff 50% of --zone 0.08 is not --falloff 0.04"
cmp -s "$tmp/fp.obj" "$tmp/bar.obj" && bad "--zone 0.08 --falloff 50%: nothing moved" || ok

# Bad input: exit 2, the message names it, no file.
check no-target 2 "$bin" deform "$tmp/bar.obj" --rest "$tmp/rest.xyz" -o "$tmp/x.obj"
check no-curves 2 "$bin" deform "$tmp/bar.obj" -o "$tmp/x.obj"
says no-curves "--rest"
check both-forms 2 "$bin" deform "$tmp/bar.obj" --rest "$tmp/rest.xyz" --to "$tmp/arc.xyz" --keys "$tmp/rest.xyz" "$tmp/arc.xyz" --t 0.5 -o "$tmp/x.obj"
check missing-mesh 2 "$bin" deform "$tmp/nope.obj" --rest "$tmp/rest.xyz" --to "$tmp/arc.xyz" -o "$tmp/x.obj"
says missing-mesh "nope.obj"
check unknown-format 2 "$bin" deform "$tmp/bar.obj" --rest "$tmp/rest.xyz" --to "$tmp/arc.xyz" -o "$tmp/x.stl"
says unknown-format "unknown output mesh format '.stl'"
# A vertex whose corners have two texture coordinates (a UV seam not split): PLY and OFF hold
# one a vertex, so it is refused (exit 2, the file and vertex named, no file); OBJ takes it.
$py - "$tmp/bar.obj" "$tmp/seam.obj" <<'PY'
import sys
lines = open(sys.argv[1]).read().splitlines(keepends=True)
nvt = sum(l.startswith("vt ") for l in lines)
out, done = [], False
for l in lines:
    if l.startswith("s ") and not done:
        out.append("vt 0.5 0.5\n")  # vt nvt + 1, used by one corner of vertex 1 only
        done = True
    if l.startswith("f 1/1/1 2/2/2 "):
        l = l.replace(" 2/2/2 ", " 2/%d/2 " % (nvt + 1))
    out.append(l)
open(sys.argv[2], "w").writelines(out)
PY
check seam-ply 2 "$bin" deform "$tmp/seam.obj" --rest "$tmp/rest.xyz" --to "$tmp/arc.xyz" -o "$tmp/x.ply"
says seam-ply "seam.obj: vertex 1 (from 0, in file order) has, on its face corners, two different texture coordinates"
check seam-off 2 "$bin" deform "$tmp/seam.obj" --rest "$tmp/rest.xyz" --to "$tmp/arc.xyz" -o "$tmp/x.off"
says seam-off "a .off file holds one texture coordinate a vertex"
check seam-obj 0 "$bin" deform "$tmp/seam.obj" --rest "$tmp/rest.xyz" --to "$tmp/arc.xyz" -o "$tmp/seam-arc.obj"
[ ! -e "$tmp/x.off" ] && ok || bad "an OFF was written from a per-corner UV"
check bad-zone 2 "$bin" deform "$tmp/bar.obj" --rest "$tmp/rest.xyz" --to "$tmp/arc.xyz" --zone 0 -o "$tmp/x.obj"
says bad-zone "--zone"
check nan-falloff 2 "$bin" deform "$tmp/bar.obj" --rest "$tmp/rest.xyz" --to "$tmp/arc.xyz" --falloff nan -o "$tmp/x.obj"
says nan-falloff "--falloff"
check text-falloff 2 "$bin" deform "$tmp/bar.obj" --rest "$tmp/rest.xyz" --to "$tmp/arc.xyz" --falloff 20x -o "$tmp/x.obj"
says text-falloff "--falloff is '20x'"
check percent-no-zone 2 "$bin" deform "$tmp/bar.obj" --rest "$tmp/rest.xyz" --to "$tmp/arc.xyz" --falloff 20% -o "$tmp/x.obj"
says percent-no-zone "of the zone"
head -10 "$tmp/arc.xyz" >"$tmp/short.xyz"
check count-mismatch 2 "$bin" deform "$tmp/bar.obj" --rest "$tmp/rest.xyz" --to "$tmp/short.xyz" -o "$tmp/x.obj"
says count-mismatch "--samples"
check unknown-object 2 "$bin" deform "$tmp/bar.obj" --object tail --rest "$tmp/rest.xyz" --to "$tmp/arc.xyz" -o "$tmp/x.obj"
says unknown-object "tail"
[ ! -e "$tmp/x.obj" ] && [ ! -e "$tmp/x.ply" ] && [ ! -e "$tmp/x.stl" ] && ok || bad "an output was written on bad input"
check unwritable 1 "$bin" deform "$tmp/bar.obj" --rest "$tmp/rest.xyz" --to "$tmp/arc.xyz" -o "$tmp/no/dir/x.obj"
says unwritable "$tmp/no/dir/x.obj"
# Another format than the input's (docs/deform.md "Output formats"): OBJ -> PLY at rest gives the
# input's positions back (doubles with --precision double; floats by default), bent onto the arc
# the same as the OBJ output; PLY -> OFF -> OBJ keeps them.
check ply-rest 0 "$bin" deform "$tmp/bar.obj" --rest "$tmp/rest.xyz" --to "$tmp/rest.xyz" --precision double -o "$tmp/rest.ply"
small "$(measure ply "$tmp/bar.obj" "$tmp/rest.ply")" 1e-15 && ok || bad "OBJ -> PLY at rest: moved $(measure ply "$tmp/bar.obj" "$tmp/rest.ply")"
check ply-float 0 "$bin" deform "$tmp/bar.obj" --rest "$tmp/rest.xyz" --to "$tmp/rest.xyz" -o "$tmp/restf.ply"
small "$(measure ply "$tmp/bar.obj" "$tmp/restf.ply")" 2e-7 && ok || bad "OBJ -> float PLY at rest: moved $(measure ply "$tmp/bar.obj" "$tmp/restf.ply")"
check ply-arc 0 "$bin" deform "$tmp/bar.obj" --rest "$tmp/rest.xyz" --to "$tmp/arc.xyz" --precision double -o "$tmp/arc.ply"
small "$(measure ply "$tmp/arc.obj" "$tmp/arc.ply")" 1e-15 && ok || bad "OBJ -> PLY on the arc: not the OBJ's positions"
check ply-off 0 "$bin" deform "$tmp/rest.ply" --rest "$tmp/rest.xyz" --to "$tmp/rest.xyz" -o "$tmp/rest.off"
check off-obj 0 "$bin" deform "$tmp/rest.off" --rest "$tmp/rest.xyz" --to "$tmp/rest.xyz" -o "$tmp/back.obj"
small "$(measure rest "$tmp/bar.obj" "$tmp/back.obj")" 1e-15 && ok || bad "PLY -> OFF -> OBJ: moved $(measure rest "$tmp/bar.obj" "$tmp/back.obj")"
[ "$(grep -c '^vt ' "$tmp/back.obj")" = "$(grep -c '^vt ' "$tmp/bar.obj")" ] && ok || bad "PLY -> OFF -> OBJ lost the UVs"
# PLY and OFF carry what the mesh has: the bar without vt and vn gives an `OFF` and a PLY
# without normals or UVs; with vt only, an `STOFF` and a PLY with s t but no nx (no zero normals).
grep -v '^v[tn] ' "$tmp/bar.obj" | sed '/^f /s#/[0-9/]*##g' >"$tmp/plain.obj"
grep -v '^vn ' "$tmp/bar.obj" | sed '/^f /s#\(/[0-9]*\)/[0-9]*#\1#g' >"$tmp/uvonly.obj"
for m in plain uvonly; do
  check "$m-off" 0 "$bin" deform "$tmp/$m.obj" --rest "$tmp/rest.xyz" --to "$tmp/arc.xyz" -o "$tmp/$m.off"
  check "$m-ply" 0 "$bin" deform "$tmp/$m.obj" --rest "$tmp/rest.xyz" --to "$tmp/arc.xyz" -o "$tmp/$m.ply"
done
[ "$(head -1 "$tmp/plain.off")" = OFF ] && ok || bad "plain OBJ -> OFF: header $(head -1 "$tmp/plain.off")"
[ "$(head -1 "$tmp/uvonly.off")" = STOFF ] && ok || bad "UV-only OBJ -> OFF: header $(head -1 "$tmp/uvonly.off")"
header() { sed -n '1,/^end_header/p' "$1" 2>/dev/null | tr -d '\0'; }
! header "$tmp/plain.ply" | grep -q ' nx$\| s$' && ok || bad "plain OBJ -> PLY has normals or UVs"
header "$tmp/uvonly.ply" | grep -q ' s$' && ! header "$tmp/uvonly.ply" | grep -q ' nx$' && ok ||
  bad "UV-only OBJ -> PLY: not s t without nx"
# --samples resamples both: a 10-point target against the 64-point rest.
check samples 0 "$bin" deform "$tmp/bar.obj" --rest "$tmp/rest.xyz" --to "$tmp/short.xyz" --samples 32 -o "$tmp/s.obj"
# skelmorph-mesh runs it: no libopenvdb loaded.
LD_DEBUG=libs "$bin" deform "$tmp/bar.obj" --rest "$tmp/rest.xyz" --to "$tmp/arc.xyz" -o "$tmp/nolib.obj" >/dev/null 2>"$tmp/ld.txt"
[ -s "$tmp/nolib.obj" ] && grep -q "calling init" "$tmp/ld.txt" && ! grep -q "libopenvdb" "$tmp/ld.txt" && ok ||
  bad "deform loaded libopenvdb"

echo "deform: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
