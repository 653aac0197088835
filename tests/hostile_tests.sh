#!/usr/bin/env bash
# Hostile inputs and faults: a failed write in a parallel run, a file size limit,
# others' files in the output folder, deep and cyclic hierarchies, outputs checked before the
# work, FIFOs and devices as inputs, absurd frame ranges. docs/reliability.md lists each case.
# Usage: hostile_tests.sh SKELMORPH TESTS_DATA_DIR
set -u
bin="$1"
data="$2"
case "$bin" in /*) ;; */*) bin="$PWD/$bin" ;; esac  # the test changes folders
case "$data" in /*) ;; *) data="$PWD/$data" ;; esac
scenes="$data/../../scenes"
# shellcheck source=checks.sh
source "$(dirname "${BASH_SOURCE[0]}")/checks.sh"
ok() {  # ok NAME CONDITION...: the condition holds
  local name="$1"
  shift
  if "$@"; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL $name"; fi
}
noTemporaries() {  # $1: folder; no temporary of skelmorph's pattern in it or its record folder
  [ -z "$(find "$1" -name '*.skelmorph-tmp.*' -print -quit)" ]
}
sameAsClean() {  # sameAsClean NAME DIR CLEAN: every regular file in DIR equals CLEAN's file
  local name="$1" dir="$2" clean="$3" f bad=0
  while IFS= read -r f; do
    cmp -s "$dir/$f" "$clean/$f" || { bad=1; echo "FAIL $name: $f differs from the clean run's" \
      "($(stat -c %s "$dir/$f") bytes, clean $(stat -c %s "$clean/$f" 2>/dev/null || echo none))"; }
  done < <(cd "$dir" && find . -type f)
  [ "$bad" -eq 0 ] && pass=$((pass + 1)) || fail=$((fail + 1))
}

# --- one frame's output cannot be written, 2 threads, a tube and a convolution.
# Frame 10's .vdb name is taken by a folder: the run exits 1 naming it (no crash: 139/134), the
# other frames in flight stop cleanly, no temporary is left, and every file that is left is
# the clean run's file. Repeated: the failure races with the next frame's convolution.
# The clean run covers all 48 frames: the signal tests below run that long (a run of 16 frames
# took 0.48 s on 2 idle cores, shorter than their latest signal).
check clean-demo 0 "$bin" run --out "$tmp/clean" --frames 1-48 --threads 2 --quiet
for round in 1 2 3 4 5; do
  rm -rf "$tmp/blocked" && mkdir -p "$tmp/blocked/fig5_blob.0010.vdb"
  check "blocked-frame-$round" 1 "$bin" run --out "$tmp/blocked" --frames 1-16 --threads 2 --quiet
  says "blocked-frame-$round" "fig5_blob.0010.vdb: rename failed"
  ok "blocked-frame-$round: no temporaries" noTemporaries "$tmp/blocked"
  # with 2 frames in flight, at most one of frames 1-9 was cut short by frame 10's failure
  ok "blocked-frame-$round: earlier frames written" test "$(find "$tmp/blocked" -type f -name 'fig5_blob.000[1-9].vdb' | wc -l)" -ge 8
  sameAsClean "blocked-frame-$round" "$tmp/blocked" "$tmp/clean"
done

# The same under a file size limit (a full disk), with PLY meshes of doubles: frame 9's
# convolution mesh crosses 590 KiB. No file may stand cut short under its final name, and a
# resumed run with no limit ends byte-identical to a clean one (--skip-existing keeps only
# whole files).
sed 's/^meshes = "obj"$/meshes = "ply"\nprecision = "double"/' "$scenes/fig5.toml" >"$tmp/ply.toml"
ok "ply scene made" grep -q '^precision = "double"$' "$tmp/ply.toml"
check clean-ply 0 "$bin" run "$tmp/ply.toml" --out "$tmp/pclean" --frames 1-16 --threads 2 --quiet
ok "the limit falls inside the run" test "$(stat -c %s "$tmp/pclean/fig5_blob.0009.ply")" -gt $((590 * 1024))
for round in 1 2 3 4 5; do
  rm -rf "$tmp/limited" && mkdir -p "$tmp/limited"
  check "size-limit-$round" 1 bash -c 'ulimit -f 590; exec "$@"' sh \
    "$bin" run "$tmp/ply.toml" --out "$tmp/limited" --frames 1-16 --threads 2 --quiet
  says "size-limit-$round" "File too large"
  ok "size-limit-$round: no temporaries" noTemporaries "$tmp/limited"
  ok "size-limit-$round: earlier frames written" test -s "$tmp/limited/fig5_blob.0001.ply"
  sameAsClean "size-limit-$round" "$tmp/limited" "$tmp/pclean"
done
check size-limit-resume 0 "$bin" run "$tmp/ply.toml" --out "$tmp/limited" --frames 1-16 --threads 2 --skip-existing --quiet
ok "size-limit-resume: identical to a clean run" diff -r "$tmp/limited" "$tmp/pclean"

# --- a run removes only its own dead temporaries. Kept: names with '.tmp-' that are
# not skelmorph's pattern, another host's recent temporary, a temporary of a live process,
# near misses of the pattern (15 hex digits, a folder). Removed: this host's temporary of a
# dead process (in the folder and in its record folder), and any host's older than 24 h.
host=$(hostname | tr -c 'A-Za-z0-9.\n-' '-')
sh -c 'exit 0' &
dead=$!
wait "$dead"
own="$tmp/own"
mkdir -p "$own/.skelmorph" "$own/w.obj.skelmorph-tmp.$host.$dead.0123456789abcdef"
keep=(notes.tmp-old.txt results.tmp-99999999.csv x.obj.skelmorph-tmp.otherhost.1.0123456789abcdef
      "y.obj.skelmorph-tmp.$host.$$.0123456789abcdef" "v.obj.skelmorph-tmp.$host.$dead.0123456789abcde")
gone=("x.obj.skelmorph-tmp.$host.$dead.0123456789abcdef" "old.obj.skelmorph-tmp.otherhost.1.0123456789abcdef"
      ".skelmorph/z.obj.record.skelmorph-tmp.$host.$dead.0123456789abcdef")
for f in "${keep[@]}" "${gone[@]}"; do echo "not skelmorph's" >"$own/$f"; done
touch -d '3 days ago' "$own/old.obj.skelmorph-tmp.otherhost.1.0123456789abcdef"
check own-temporaries 0 "$bin" run --out "$own" --frames 1
says own-temporaries "removed 3 unfinished file(s)"
for f in "${keep[@]}" "w.obj.skelmorph-tmp.$host.$dead.0123456789abcdef"; do
  ok "own-temporaries: $f kept" test -e "$own/$f"
done
ok "own-temporaries: kept files unchanged" test "$(cat "$own/notes.tmp-old.txt")" = "not skelmorph's"
for f in "${gone[@]}"; do ok "own-temporaries: $f removed" test ! -e "$own/$f"; done

# --- hierarchies. 20000 parents in a chain (each the previous one's child), in file
# order and reversed: refused within seconds at the 1001st ancestor's 'parent', no crash;
# exactly 1000 ancestors are accepted; a 3-cycle names the skeleton that is its own ancestor.
chain() {  # chain N REVERSED: N skeletons, s_i child of s_(i-1) (or of s_(i+1) when reversed)
  awk -v n="$1" -v rev="$2" 'BEGIN {
    print "version = 1\n[timeline]\nframes = [1, 2]"
    for (i = 0; i < n; i++) {
      print "[[skeleton]]\nname = \"s" i "\""
      if (!rev && i > 0) print "parent = \"s" (i - 1) "\""
      if (rev && i < n - 1) print "parent = \"s" (i + 1) "\""
      print "  [[skeleton.key]]\n  frame = 1\n  points = [[0, 0, 0], [0, 0, 1]]"
    } }'
}
chain 20000 0 >"$tmp/chain.toml"
line=$(grep -n '^parent = "s1000"$' "$tmp/chain.toml" | cut -d: -f1)
check deep-chain 2 timeout 20 "$bin" check "$tmp/chain.toml"
says deep-chain "chain.toml:$line:10: skeleton 's1001' has more than 1000 ancestors"
chain 20000 1 >"$tmp/rchain.toml"
line=$(grep -n '^parent = "s18999"$' "$tmp/rchain.toml" | cut -d: -f1)
check deep-chain-reversed 2 timeout 20 "$bin" run "$tmp/rchain.toml" --out "$tmp/rchain"
says deep-chain-reversed "rchain.toml:$line:10: skeleton 's18998' has more than 1000 ancestors"
ok "deep-chain-reversed: nothing written" test ! -e "$tmp/rchain"
chain 1001 0 >"$tmp/limit.toml"
check chain-at-the-limit 0 timeout 20 "$bin" check "$tmp/limit.toml"
grep -q "child of s999" "$tmp/stdout" && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL chain-at-the-limit: no summary"; }
{
  printf 'version = 1\n[timeline]\nframes = [1, 2]\n'
  for sp in a:c b:a c:b; do
    printf '[[skeleton]]\nname = "%s"\nparent = "%s"\n  [[skeleton.key]]\n  frame = 1\n  points = [[0, 0, 0], [0, 0, 1]]\n' "${sp%:*}" "${sp#*:}"
  done
} >"$tmp/cycle.toml"
check cycle 2 timeout 20 "$bin" check "$tmp/cycle.toml"
says cycle "cycle.toml:6:10: skeleton 'a' is its own ancestor"

# --- every output of convolve is checked before any work: a --mesh in a missing
# folder (exit 1, the output cannot be written) or of a curve format (exit 2) leaves no .vdb.
mkdir -p "$tmp/conv" && cd "$tmp/conv" || exit 1
check convolve-mesh-nodir 1 "$bin" convolve "$data/arc.xyz" --radius 0.15 --voxel 0.05 -o c.vdb --mesh nodir/c.obj
says convolve-mesh-nodir "nodir/c.obj: cannot write"
ok "convolve-mesh-nodir: no c.vdb" test ! -e c.vdb
rm -f c.vdb
check convolve-vdb-nodir 1 "$bin" convolve "$data/arc.xyz" --radius 0.15 --voxel 0.05 -o nodir/c.vdb --mesh c.obj
says convolve-vdb-nodir "nodir/c.vdb: cannot write"
ok "convolve-vdb-nodir: no c.obj" test ! -e c.obj
rm -f c.obj
check convolve-mesh-format 2 "$bin" convolve "$data/arc.xyz" --radius 0.15 --voxel 0.05 -o c.vdb --mesh c.xyz
says convolve-mesh-format "c.xyz: unknown mesh format"
ok "convolve-mesh-format: no c.vdb" test ! -e c.vdb
rm -f c.vdb
# The velocity grid's name follows the scenes' rule (vdb::velocityNameError):
# not the name of the file's other grids, not empty, letters, digits and '_' only; refused
# before any work, no file. An adaptivity that is NaN (which CLI11's range lets
# through) or outside [0, 1] is refused the same way.
for v in surface density "a b/c" ""; do
  check "convolve-velocity-'$v'" 2 "$bin" convolve "$data/arc.xyz" --radius 0.15 --voxel 0.05 -o c.vdb --mesh c.obj --velocity "$v"
  [ -n "$v" ] && says "convolve-velocity-'$v'" "--velocity is '$v'; expected a grid name of letters, digits and '_' other than 'surface' and 'density'"
  ok "convolve-velocity-'$v': no file" test ! -e c.vdb -a ! -e c.obj
done
check convolve-adaptivity-nan 2 "$bin" convolve "$data/arc.xyz" --radius 0.15 --voxel 0.05 -o c.vdb --mesh c.obj --adaptivity nan
says convolve-adaptivity-nan "--adaptivity must be a number in [0, 1], got nan"
for a in -1 5; do
  check "convolve-adaptivity-$a" 2 "$bin" convolve "$data/arc.xyz" --radius 0.15 --voxel 0.05 -o c.vdb --mesh c.obj --adaptivity "$a"
done
ok "convolve-adaptivity: no file" test ! -e c.vdb -a ! -e c.obj
ok "convolve: no temporaries" noTemporaries .
cd "$tmp" || exit 1

# --- no hang, no runaway read. A FIFO as a curve, as the scene and as a scene's key
# file is refused at once (timeout 10: a hang exits 124); devices likewise; absurd --frames.
mkfifo "$tmp/pipe.xyz" "$tmp/pipe.toml"
check fifo-curve 2 timeout 10 "$bin" tube "$tmp/pipe.xyz" --radius 0.1 -o "$tmp/t.obj"
says fifo-curve "pipe.xyz: is not a regular file"
check fifo-blend 2 timeout 10 "$bin" blend "$data/arc.xyz" "$tmp/pipe.xyz" --t 0.5 -o "$tmp/b.xyz"
says fifo-blend "pipe.xyz: is not a regular file"
check fifo-scene 2 timeout 10 "$bin" run "$tmp/pipe.toml" --out "$tmp/fifo-out"
says fifo-scene "pipe.toml: is not a regular file"
cat >"$tmp/fifokey.toml" <<'EOF'
version = 1
[timeline]
frames = [1, 2]
[[skeleton]]
name = "k"
  [[skeleton.key]]
  frame = 1
  file = "pipe.xyz"
EOF
check fifo-key-file 2 timeout 10 "$bin" check "$tmp/fifokey.toml"
says fifo-key-file "fifokey.toml:8:10:"
says fifo-key-file "pipe.xyz: is not a regular file"
check fifo-key-file-run 2 timeout 10 "$bin" run "$tmp/fifokey.toml" --out "$tmp/fifo-out"
ok "fifo: nothing written" test ! -e "$tmp/fifo-out" -a ! -e "$tmp/t.obj" -a ! -e "$tmp/b.xyz"
t0=$(date +%s)
check check-dev-zero 2 timeout 10 "$bin" check /dev/zero
says check-dev-zero "/dev/zero: is not a regular file"
check curve-dev-zero 2 timeout 10 "$bin" tube /dev/zero --radius 0.1 -o "$tmp/z.obj"
check frames-huge 2 timeout 10 "$bin" run --out "$tmp/huge" --frames 1-2000000000
says frames-huge "outside the scene's frames 1-48"
ok "frames-huge: no folder" test ! -e "$tmp/huge"
t1=$(date +%s)
ok "devices and ranges refused within 3 s ($((t1 - t0)) s)" test $((t1 - t0)) -le 3

# --- items 5, 9 and 10: what does not fit is refused by name (exit 2), and nothing is written.
cd "$tmp/conv" || exit 1
printf '3e9 0 0\n3e9 0 1\n3e9 1 2\n' >far.xyz
check convolve-far 2 "$bin" convolve far.xyz --radius 0.3 --voxel 0.1 -o far.vdb --mesh far.obj
says convolve-far "3e+10 voxels of size 0.1; at most 1.04858e+06 voxels are addressed"
check convolve-coarse 2 "$bin" convolve "$data/arc.xyz" --radius 0.15 --voxel 100 -o v.vdb --mesh v.obj
says convolve-coarse "voxel size 100 samples no point inside the surface"
check convolve-huge 2 "$bin" convolve "$data/arc.xyz" --radius 1e300 --voxel 1e299 -o h.vdb
says convolve-huge "at most 1e+30 fit"
check convolve-tiny 2 "$bin" convolve "$data/arc.xyz" --radius 1e-9 --voxel 1e-10 -o t.vdb
says convolve-tiny "voxel size 1e-10 is below 1.5e-05"
check convolve-lambda 2 "$bin" convolve "$data/arc.xyz" --radius 0.15 --voxel 0.05 --lambda 1e308 -o l.vdb
says convolve-lambda "at most 100, got 1e+308"
check convolve-leak 2 timeout 60 "$bin" convolve "$data/arc.xyz" --radius 0.15 --voxel 0.05 --lambda 30 -o l.vdb
says convolve-leak "could not be closed"
check tube-huge 2 "$bin" tube "$data/arc.xyz" --radius 1e300 -o h.stl
says tube-huge "h.stl: vertex 0 is at ("
check tube-huge-uv 2 "$bin" tube "$data/arc.xyz" --radius 1e38 -o h.obj
says tube-huge-uv "texture coordinate of vertex 0 is not finite"
check blend-no-extension 2 "$bin" blend "$data/arc.xyz" "$data/arc.xyz" --t 0.5 -o out
says blend-no-extension "out: unknown curve format"
check render-empty 2 "$bin" render "$data/empty_level_set.vdb" -o e.png
says render-empty "its level sets are empty"
# Point grids are stepped over where the file records their end (io::File's, as Houdini
# writes) and refused by name where it does not; OpenVDB's point readers trust the file.
check render-points-skipped 0 "$bin" render "$data/points_and_level_set.vdb" -o p.png
ok render-points-skipped-png test -s p.png
rm -f p.png  # the one file this section writes
check render-points-stream 2 "$bin" render "$data/points_stream.vdb" -o q.png
says render-points-stream 'grid "pts" is of type Tree_ptdataidx32_5_4_3'
ok render-points-stream-no-png test ! -e q.png
printf 'v 0 0 0\nv 1 0 0\nv 1 nan 0\nf 1 2 3\n' >nan.obj
check render-nan 2 "$bin" render nan.obj -o n.png
says render-nan "nan.obj:"
check render-huge 2 "$bin" render "$data/arc.xyz" -o r.png --width 16384 --height 16384
ok "refusals: nothing written" test -z "$(ls | grep -v '\.xyz$\|\.obj$' | grep -v '^nan.obj$')" -a ! -e far.obj -a ! -e v.obj -a ! -e h.obj
printf '\xef\xbb\xbf0 0 0\n1 0 0\n1 1 0\n' >bom.xyz
check xyz-bom 0 "$bin" tube bom.xyz --radius 0.1 -o bom.ply
printf '+-1 0 0\n1 0 0\n1 1 0\n' >pm.xyz
check plus-minus 2 "$bin" tube pm.xyz --radius 0.1 -o pm.ply
says plus-minus "pm.xyz:1: expected a number, got '+-1'"
printf 'v 0 0 0\nv 1 0 0\nv 1 1 0\nl 1 2\nl 1 2\n' >twice.obj
check obj-edge-twice 2 "$bin" tube twice.obj --radius 0.1 -o t.ply
says obj-edge-twice "twice.obj:5: the edge 1-2 is given twice (first on line 4)"
printf 'v 0 0 0\nv 1 0 0\nl 1 1\n' >self.obj
check obj-self-edge 2 "$bin" tube self.obj --radius 0.1 -o t.ply
says obj-self-edge "self.obj:3: the 'l' element joins vertex 1 to itself"
echo kept >ro.ply && chmod 444 ro.ply
check read-only-output 1 "$bin" tube "$data/arc.xyz" --radius 0.1 -o ro.ply
says read-only-output "ro.ply: is read-only; not replaced"
ok "read-only-output: unchanged" test "$(cat ro.ply)" = kept
ok "refusals: no temporaries" noTemporaries .
cd "$tmp" || exit 1
# check and run agree: a voxel that run refuses is refused by check, by the same words.
sed 's/^voxel = .*/voxel = 1e-4/' "$scenes/fig5.toml" >"$tmp/tinyvoxel.toml"
ok "tiny-voxel scene made" grep -q '^voxel = 1e-4$' "$tmp/tinyvoxel.toml"
check check-tiny-voxel 2 "$bin" check "$tmp/tinyvoxel.toml"
says check-tiny-voxel "would need about"
check run-tiny-voxel 2 "$bin" run "$tmp/tinyvoxel.toml" --out "$tmp/tv" --frames 1
says run-tiny-voxel "would need about"
sed 's/^folder = .*/folder = ""/' "$scenes/fig5.toml" >"$tmp/nofolder.toml"
check empty-folder 2 "$bin" check "$tmp/nofolder.toml"
says empty-folder "nofolder.toml:10:10: folder is empty"
# frame -1 pads 4 digits after its sign
sed 's/^frames = \[1, 48\]$/frames = [-2, 1]/; s/^  frame = 1$/  frame = -2/' "$scenes/fig5.toml" \
  | sed 's/^  frame = 48$/  frame = 1/' >"$tmp/negative.toml"
check negative-frames 0 "$bin" run "$tmp/negative.toml" --out "$tmp/neg" --quiet
ok "negative-frames: s.-0001.obj" test -s "$tmp/neg/fig5.-0001.obj" -a -s "$tmp/neg/fig5.0000.obj" -a -s "$tmp/neg/fig5.-0002.obj"

# --- self-intersection on the command line. "error" refuses before anything is
# written; the default warns; "avoid" says what it chose. Closed loops from files close.
sed 's/^self_intersection = "avoid"$/self_intersection = "error"/; s/^method = "q"$/method = "q"/' \
  "$scenes/avoid.toml" >"$tmp/si_error.toml"
ok "si-error scene made" grep -q '^self_intersection = "error"$' "$tmp/si_error.toml"
check si-error 2 "$bin" run "$tmp/si_error.toml" --out "$tmp/si_error"
says si-error "self-intersection: frame 6: tube 'coil_tube': skeleton 'coil' s "
says si-error "nothing is written"
ok "si-error: no folder" test ! -e "$tmp/si_error"
check si-avoid 0 "$bin" run "$scenes/avoid.toml" --out "$tmp/si_avoid" --frames 1-3
says si-avoid "chose method a, roll frenet, twist_mode separate: clear on every frame"
check si-warn 0 "$bin" run "$scenes/ring_trefoil.toml" --out "$tmp/si_warn" --frames 17-18
says si-warn "warning: self-intersection: frame 17: tube 'loop_tube'"
check si-check 0 "$bin" check "$scenes/ring_trefoil.toml"
grep -q "^self-intersection: frame 19: " "$tmp/stdout" && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL si-check: no frame 19 report"; }
awk 'BEGIN { for (k = 0; k < 30; k++) printf "%.17g %.17g 0\n", cos(2*3.14159265358979*k/30), sin(2*3.14159265358979*k/30); print "1 0 0" }' >"$tmp/loop.xyz"
check closed-tube 0 "$bin" tube "$tmp/loop.xyz" --radius 0.1 --sides 8 -o "$tmp/loop.obj"
ok "closed-tube: 30 rings of 8, no caps" test "$(grep -c '^v ' "$tmp/loop.obj")" -eq 240 -a "$(grep -c '^f ' "$tmp/loop.obj")" -eq 480
check closed-blend 0 "$bin" blend "$tmp/loop.xyz" "$tmp/loop.xyz" --t 0.5 --twist 1 -o "$tmp/loop_half.obj"
ok "closed-blend: a loop in OBJ" grep -q '^l 30 1$' "$tmp/loop_half.obj"

# --- a render under a file size limit fails cleanly and leaves no copy of the VDB
# in the temp folder (VDBs are read without delayed loading).
mkdir -p "$tmp/render/tmpdir" && cd "$tmp/render" || exit 1
check render-vdb-source 0 "$bin" convolve "$data/arc.xyz" --radius 0.15 --voxel 0.02 -o big.vdb
check render-size-limit 1 env TMPDIR="$tmp/render/tmpdir" bash -c 'ulimit -f 4; exec "$@"' sh "$bin" render big.vdb -o r.png
says render-size-limit "r.png: write failed: File too large"
ok "render-size-limit: no temp copy, no r.png" test -z "$(ls -A tmpdir)" -a ! -e r.png
ok "render-size-limit: no temporaries" noTemporaries .
# --- convolve writes the .vdb on a thread of its own while it makes the mesh; a
# .vdb that cannot be written (a 4.2 MB file under a 1 MiB limit) leaves no mesh (130 KB,
# within the limit) and no temporary, as when the mesh was made after the .vdb.
check convolve-size-limit 1 bash -c 'ulimit -f 1024; exec "$@"' sh \
  "$bin" convolve "$data/arc.xyz" --radius 0.15 --voxel 0.01 --adaptivity 1 -o lim.vdb --mesh lim.ply
says convolve-size-limit "lim.vdb: write failed: File too large"
ok "convolve-size-limit: neither file" test ! -e lim.vdb -a ! -e lim.ply
ok "convolve-size-limit: no temporaries" noTemporaries .
check convolve-no-limit 0 "$bin" convolve "$data/arc.xyz" --radius 0.15 --voxel 0.01 --adaptivity 1 -o lim.vdb --mesh lim.ply
ok "convolve-no-limit: the mesh fits the limit above" test "$(stat -c %s lim.ply)" -lt $((1024 * 1024)) -a "$(stat -c %s lim.vdb)" -gt $((1024 * 1024))
# The other way round: the .vdb (4.2 MB) is in place when the mesh (a 24 MB OBJ) fails under an
# 8 MiB limit: the call writes both files or neither, so the .vdb is taken away again.
rm -f lim.vdb lim.ply
check convolve-mesh-size-limit 1 bash -c 'ulimit -f 8192; exec "$@"' sh \
  "$bin" convolve "$data/arc.xyz" --radius 0.15 --voxel 0.01 -o lim.vdb --mesh lim.obj
says convolve-mesh-size-limit "lim.obj: write failed: File too large"
ok "convolve-mesh-size-limit: neither file" test ! -e lim.vdb -a ! -e lim.obj
ok "convolve-mesh-size-limit: no temporaries" noTemporaries .
cd "$tmp" || exit 1

# --- point caches are recorded like frame files. With --skip-existing a
# cache is kept only when its record names the frame files, range, format (and MDD's fps) of
# the scene now and its size; `cache` refuses a frame file that is not current.
pcScene() {  # pcScene FRAMES FPS RADIUS: a 6-frame tube scene with both caches
  printf 'version = 1\n[timeline]\nframes = %s\nfps = %s\n[output]\nmdd = true\n' "$1" "$2"
  printf '[[skeleton]]\nname = "s"\n  [[skeleton.key]]\n  frame = 1\n  line = { from = [0, 0, 0], to = [0, 0, 2], samples = 8 }\n'
  printf '  [[skeleton.key]]\n  frame = 6\n  arc = { radius = 1, angle = 2, samples = 8 }\n'
  printf '[[tube]]\nname = "t"\nskeleton = "s"\nradius = %s\nsides = 5\n' "$3"
}
cleanCaches() {  # cleanCaches NAME SCENE DIR: DIR's caches equal a clean run's of SCENE
  rm -rf "$tmp/pc-clean"
  "$bin" run "$2" --out "$tmp/pc-clean" --quiet
  ok "$1: t.pc2 as a clean run's" cmp -s "$3/t.pc2" "$tmp/pc-clean/t.pc2"
  ok "$1: t.mdd as a clean run's" cmp -s "$3/t.mdd" "$tmp/pc-clean/t.mdd"
}
pcScene '[1, 6]' 24 0.1 >"$tmp/pc.toml"
check pc-first 0 "$bin" run "$tmp/pc.toml" --out "$tmp/pc" --quiet
ok "pc-first: cache records" test -f "$tmp/pc/.skelmorph/t.pc2.record" -a -f "$tmp/pc/.skelmorph/t.mdd.record"
check pc-kept 0 "$bin" run "$tmp/pc.toml" --out "$tmp/pc" --skip-existing
says pc-kept "0 files written (0 bytes), 14 kept, 0 stale"
pcScene '[1, 6]' 30 0.1 >"$tmp/pc.toml"
check pc-fps 0 "$bin" run "$tmp/pc.toml" --out "$tmp/pc" --skip-existing
says pc-fps "1 files written"
cleanCaches pc-fps "$tmp/pc.toml" "$tmp/pc"
pcScene '[2, 6]' 30 0.1 >"$tmp/pc.toml"
check pc-range 0 "$bin" run "$tmp/pc.toml" --out "$tmp/pc" --skip-existing --quiet
cleanCaches pc-range "$tmp/pc.toml" "$tmp/pc"
pcScene '[2, 6]' 30 0.12 >"$tmp/pc.toml"
check pc-chunk-0 0 "$bin" run "$tmp/pc.toml" --out "$tmp/pc" --skip-existing --chunk 0/2 --quiet
check pc-chunk-1 0 "$bin" run "$tmp/pc.toml" --out "$tmp/pc" --skip-existing --chunk 1/2 --quiet
check pc-after-chunks 0 "$bin" run "$tmp/pc.toml" --out "$tmp/pc" --skip-existing
says pc-after-chunks "2 files written"
says pc-after-chunks "10 kept, 2 stale"
check pc-after-chunks 0 "$bin" cache "$tmp/pc.toml" --out "$tmp/pc" --skip-existing
says pc-after-chunks "0 point cache(s)"
cleanCaches pc-after-chunks "$tmp/pc.toml" "$tmp/pc"
truncate -s 100 "$tmp/pc/t.pc2"
check pc-truncated 0 "$bin" run "$tmp/pc.toml" --out "$tmp/pc" --skip-existing
says pc-truncated "1 existing file(s) were stale"
cleanCaches pc-truncated "$tmp/pc.toml" "$tmp/pc"
truncate -s 100 "$tmp/pc/t.mdd"
check pc-cache-truncated 0 "$bin" cache "$tmp/pc.toml" --out "$tmp/pc" --skip-existing
says pc-cache-truncated "1 point cache(s) of frames 2-6 written"
cleanCaches pc-cache-truncated "$tmp/pc.toml" "$tmp/pc"
head -c 2000 "$tmp/pc/t.0004.obj" >"$tmp/pc/half" && mv "$tmp/pc/half" "$tmp/pc/t.0004.obj"
cp "$tmp/pc/t.pc2" "$tmp/pc/t.pc2.before"
check pc-cache-half-frame 2 "$bin" cache "$tmp/pc.toml" --out "$tmp/pc"
says pc-cache-half-frame "t.0004.obj: not made from this scene as it is now"
ok "pc-cache-half-frame: cache unchanged" cmp -s "$tmp/pc/t.pc2" "$tmp/pc/t.pc2.before"
rm "$tmp/pc/t.pc2.before"

# --- a FIFO where skelmorph reads (a record, a cache's record, a frame file
# `cache` reads back, a curve) is refused or treated as no record, never opened blocking.
pcScene '[1, 3]' 24 0.1 >"$tmp/ff.toml"
check fifo-record-first 0 "$bin" run "$tmp/ff.toml" --out "$tmp/ff" --quiet
rm "$tmp/ff/.skelmorph/t.0001.obj.record" "$tmp/ff/.skelmorph/t.pc2.record"
mkfifo "$tmp/ff/.skelmorph/t.0001.obj.record" "$tmp/ff/.skelmorph/t.pc2.record"
check fifo-record 0 timeout 20 "$bin" run "$tmp/ff.toml" --out "$tmp/ff" --skip-existing
says fifo-record "2 existing file(s) were stale"
ok "fifo-record: records are files again" test -f "$tmp/ff/.skelmorph/t.0001.obj.record" -a -f "$tmp/ff/.skelmorph/t.pc2.record"
rm "$tmp/ff/t.0002.obj" && mkfifo "$tmp/ff/t.0002.obj"
check fifo-cache-frame 2 timeout 20 "$bin" cache "$tmp/ff.toml" --out "$tmp/ff"
says fifo-cache-frame "t.0002.obj: is not a regular file"
rm "$tmp/ff/t.0002.obj" && mkdir "$tmp/ff/t.0002.obj"
check folder-cache-frame 2 timeout 20 "$bin" cache "$tmp/ff.toml" --out "$tmp/ff"
says folder-cache-frame "t.0002.obj: is a directory"
rmdir "$tmp/ff/t.0002.obj" && mkfifo "$tmp/ff/t.0002.obj"
check fifo-frame-file 0 timeout 20 "$bin" run "$tmp/ff.toml" --out "$tmp/ff" --skip-existing --quiet
ok "fifo-frame-file: written again" test -f "$tmp/ff/t.0002.obj"

# --- self_intersection = "error" refuses the scene in every chunk and with
# any --frames (ring_trefoil's contacts are on frames 11-20), not only where the contacts are.
sed 's/^self_intersection = .*/self_intersection = "error"/' "$scenes/ring_trefoil.toml" >"$tmp/rt_error.toml"
ok "rt-error scene made" grep -q '^self_intersection = "error"$' "$tmp/rt_error.toml"
for spec in "--chunk 0/4" "--chunk 3/4" "--frames 1-5"; do
  # shellcheck disable=SC2086
  check "si-error-everywhere $spec" 2 "$bin" run "$tmp/rt_error.toml" --out "$tmp/rt_error" $spec
  says "si-error-everywhere $spec" "decided over every frame of the scene"
done
ok "si-error-everywhere: nothing written" test ! -e "$tmp/rt_error"

# --- duplicate object names are refused; a ring with round-off closes.
printf 'o A\nv 0 0 0\nv 1 0 0\nl 1 2\no B\nv 0 1 0\no A\nv 0 2 0\nv 0 3 0\nl 4 5\n' >"$tmp/dup.obj"
check obj-duplicate-names 2 "$bin" tube "$tmp/dup.obj" --object A --radius 0.1 -o "$tmp/dup.ply"
says obj-duplicate-names "dup.obj:7: two objects named 'A' (lines 1 and 7)"
awk 'BEGIN { for (k = 0; k < 30; k++) printf "%.17g %.17g 0\n", cos(2*3.141592653589793*k/30), sin(2*3.141592653589793*k/30); print "1 -2.4492935982947064e-16 0" }' >"$tmp/rloop.xyz"
check round-off-loop 0 "$bin" tube "$tmp/rloop.xyz" --radius 0.1 --sides 8 -o "$tmp/rloop.obj"
ok "round-off-loop: 30 rings of 8, no caps" test "$(grep -c '^v ' "$tmp/rloop.obj")" -eq 240 -a "$(grep -c '^f ' "$tmp/rloop.obj")" -eq 480

# --- check --json escapes a byte that is not UTF-8 (valid JSON always);
# --chunk past the frames says how many chunks there may be, whatever the digits.
cp "$scenes/fig5.toml" "$tmp/"$'s\xff\xc3\xa9'.toml
check json-non-utf8 0 "$bin" check "$tmp/"$'s\xff\xc3\xa9'.toml --json
ok "json-non-utf8: escaped" grep -qF '\udcff' "$tmp/stdout"
command -v python3 >/dev/null && ok "json-non-utf8: valid JSON" python3 -c 'import json, sys; json.load(open(sys.argv[1], encoding="utf-8"))' "$tmp/stdout"
check chunk-huge 2 "$bin" run --out "$tmp/ch" --chunk 1/4294967297
says chunk-huge "use at most 48 chunks"
# A stop before the first frame of a --skip-existing chunk counts the frames it keeps: frames
# 1-6 of chunk 0/750 (1-8) are on disk; the "error" policy checks all 6000 frames first (0.7 s
# seconds), and SIGINT comes then. It said "0 of 8 frames complete".
cat >"$tmp/kept.toml" <<'TOML'
version = 1
[timeline]
frames = [1, 6000]
[output]
curves = "xyz"
vdb = false
[[skeleton]]
name = "arm"
samples = 200
self_intersection = "error"
  [[skeleton.key]]
  frame = 1
  line = { from = [0, 0, 0], to = [2, 0, 0] }
  [[skeleton.key]]
  frame = 6000
  arc = { radius = 1, angle = 2 }
[[tube]]
name = "t"
skeleton = "arm"
radius = 0.05
sides = 8
TOML
check kept-setup 0 "$bin" run "$tmp/kept.toml" --out "$tmp/kept" --frames 1-6 --quiet
"$bin" run "$tmp/kept.toml" --out "$tmp/kept" --skip-existing --chunk 0/750 >/dev/null 2>"$tmp/kept.err" &
pid=$!
# The chunk's line comes before the check (0.7 s on 2 idle cores): SIGINT right after it.
for _ in $(seq 500); do grep -q "^skelmorph: chunk 0/750" "$tmp/kept.err" && break; sleep 0.01; done
kill -INT "$pid"
wait "$pid"
rc=$?
if [ "$rc" -eq 130 ] && grep -qF "interrupted: 6 of 8 frames complete (1-6)" "$tmp/kept.err"; then
  pass=$((pass + 1))
else
  fail=$((fail + 1)); echo "FAIL kept-frames-complete: exit $rc"; cat "$tmp/kept.err"
fi

# --- a short straight segment meshes (it was once refused as "could not be
# closed"; Convolution.ShortStraightSegmentsAllMesh); a shift of half a voxel and lambda 1.05 too.
printf -- '-0.3278 -0.5371 1.2099\n-0.1269 -0.6840 1.2133\n' >"$tmp/s2.xyz"
check short-segment 0 "$bin" convolve "$tmp/s2.xyz" --radius 0.05 --voxel 0.02 -o "$tmp/s2.vdb" --mesh "$tmp/s2.obj"
ok "short-segment: a mesh" test "$(grep -c '^f ' "$tmp/s2.obj")" -gt 100
printf -- '-0.3178 -0.5271 1.2199\n-0.1169 -0.6740 1.2233\n' >"$tmp/s2b.xyz"
check short-segment-shifted 0 "$bin" convolve "$tmp/s2b.xyz" --radius 0.05 --voxel 0.02 --lambda 1.05 -o "$tmp/s2b.vdb"

# --- two TERMs close together (`timeout` signals the child, then its
# group): the second stops the process at once, but removes the temporaries of the files
# being written first and says so. Every file left is complete. Pairs 1-9 ms apart, then
# `timeout` itself; bounded: about 1 s a round.
for round in 1 2 3 4 5 6; do
  rm -rf "$tmp/term2" && mkdir -p "$tmp/term2"
  "$bin" run --out "$tmp/term2" --frames 1-48 --threads 2 --quiet 2>"$tmp/stderr" &
  pid=$!
  sleep "0.$((2 + round))"
  kill -TERM "$pid"
  sleep "0.00$((round + round / 2))"
  kill -TERM "$pid" 2>/dev/null
  wait "$pid"
  ok "term-twice-$round: exit 143" test $? -eq 143
  ok "term-twice-$round: no temporaries" noTemporaries "$tmp/term2"
  says "term-twice-$round" "skelmorph: "
  sameAsClean "term-twice-$round" "$tmp/term2" "$tmp/clean"
done
for round in 1 2 3 4; do
  rm -rf "$tmp/term2" && mkdir -p "$tmp/term2"
  check "timeout-term-$round" 124 timeout "0.$((3 + round))" "$bin" run --out "$tmp/term2" --frames 1-48 --threads 2 --quiet
  ok "timeout-term-$round: no temporaries" noTemporaries "$tmp/term2"
  says "timeout-term-$round" "skelmorph: "
  sameAsClean "timeout-term-$round" "$tmp/term2" "$tmp/clean"
done

# --- a closed shape of 2 or 3 samples (it was once silently the 4-sample
# triangle) is refused at its key; 4 is the triangle.
for n in 2 3; do
  sed "s/ring = { radius = 2.0, samples = 120 }/ring = { radius = 2.0, samples = $n }/" "$scenes/ring_trefoil.toml" >"$tmp/ring$n.toml"
  check "ring-samples-$n" 2 "$bin" check "$tmp/ring$n.toml"
  says "ring-samples-$n" "ring$n.toml:26:"
  says "ring-samples-$n" "ring samples is $n; a closed curve needs at least 4 (3 points and the first again)"
done
sed "s/ring = { radius = 2.0, samples = 120 }/ring = { radius = 2.0, samples = 4 }/" "$scenes/ring_trefoil.toml" >"$tmp/ring4.toml"
check ring-samples-4 0 "$bin" check "$tmp/ring4.toml"

# --- a frame file `cache` reads back holding a NaN or 1e39 vertex (same
# size, so its record still matches) is refused naming the file and line (it said "has 61
# vertices ... same topology"); a folder in a frame file's place is "not a regular file".
poison() {  # poison FILE TOKEN: the first vertex coordinate as long as TOKEN or longer becomes
  # TOKEN, padded with spaces (the size is kept); prints the line and the vertex
  awk -v tok="$2" '!done && $1 == "v" { ++v }
    !done && $1 == "v" && length($2) >= length(tok) {
      pad = ""; for (i = length(tok); i < length($2); i++) pad = pad " "
      $0 = "v " tok pad " " $3 " " $4; done = NR; print NR, v >"/dev/stderr" }
    { print }' "$1" 2>"$1.where" >"$1.p" && mv "$1.p" "$1" && cat "$1.where" && rm "$1.where"
}
pcScene '[1, 3]' 24 0.1 >"$tmp/pn.toml"
for token in nan 1e39; do
  rm -rf "$tmp/pn"
  "$bin" run "$tmp/pn.toml" --out "$tmp/pn" --quiet
  size=$(stat -c %s "$tmp/pn/t.0002.obj")
  read -r line vertex < <(poison "$tmp/pn/t.0002.obj" "$token")
  ok "cache-$token: same size" test "$(stat -c %s "$tmp/pn/t.0002.obj")" -eq "$size" -a -n "$line"
  cp "$tmp/pn/t.pc2" "$tmp/pn.before"
  check "cache-$token" 2 "$bin" cache "$tmp/pn.toml" --out "$tmp/pn"
  says "cache-$token" "t.0002.obj: line $line: vertex $vertex has coordinate '$token'"
  ok "cache-$token: cache unchanged" cmp -s "$tmp/pn/t.pc2" "$tmp/pn.before"
  ok "cache-$token: no temporaries" noTemporaries "$tmp/pn"
done
rm -f "$tmp/pn.before"
rm "$tmp/pn/t.0002.obj" && mkdir "$tmp/pn/t.0002.obj"
check cache-frame-folder 2 timeout 20 "$bin" cache "$tmp/pn.toml" --out "$tmp/pn"
says cache-frame-folder "t.0002.obj: is a directory, not a regular file"

# --- the unnamed first object of an OBJ (the lines before any 'o') is
# picked by --object '' (and --object=) and by a scene's object = "" (it was refused / ignored);
# a file whose lines before the first 'o' hold no curve is refused naming the file.
printf 'v 0 0 0\nv 1 0 0\nv 2 1 0\nl 1 2 3\no B\nv 0 1 0\nv 0 2 0\nl 4 5\n' >"$tmp/unnamed.obj"
check object-unnamed 0 "$bin" tube "$tmp/unnamed.obj" --object '' --radius 0.1 --sides 4 -o "$tmp/un.obj"
ok "object-unnamed: 3 rings of 4 and 2 caps" test "$(grep -c '^v ' "$tmp/un.obj" 2>/dev/null)" -eq 14
check object-unnamed-inline 0 "$bin" tube --object= "$tmp/unnamed.obj" --radius 0.1 --sides 4 -o "$tmp/un2.obj"
ok "object-unnamed-inline: the same tube" cmp -s "$tmp/un.obj" "$tmp/un2.obj"
check object-named 0 "$bin" tube --object B "$tmp/unnamed.obj" --radius 0.1 --sides 4 -o "$tmp/ub.obj"
ok "object-named: 2 rings of 4 and 2 caps" test "$(grep -c '^v ' "$tmp/ub.obj" 2>/dev/null)" -eq 10
printf 'o A\nv 0 0 0\nv 1 0 0\nl 1 2\n' >"$tmp/named.obj"
check object-no-unnamed 2 "$bin" tube "$tmp/named.obj" --object '' --radius 0.1 -o "$tmp/nn.obj"
says object-no-unnamed "named.obj: has no unnamed object with a curve ('l' or 'curv'): the lines before its first 'o' (line 1) hold none; objects with curves: 'A'"
ok "object-no-unnamed: nothing written" test ! -e "$tmp/nn.obj"
check object-empty-chunk 2 "$bin" run --out "$tmp/ech" --chunk ''
says object-empty-chunk "--chunk: an empty value"
sceneWithObject() {  # sceneWithObject FILE OBJECT: a 2-frame scene whose key reads FILE's OBJECT
  printf 'version = 1\n[timeline]\nframes = [1, 2]\n[[skeleton]]\nname = "s"\n'
  printf '  [[skeleton.key]]\n  frame = 1\n  file = "%s"\n  object = "%s"\n' "$1" "$2"
  printf '[[tube]]\nname = "t"\nskeleton = "s"\nradius = 0.1\nsides = 4\n'
}
sceneWithObject unnamed.obj "" >"$tmp/uo.toml"
check scene-object-unnamed 0 "$bin" run "$tmp/uo.toml" --out "$tmp/uo" --quiet
ok "scene-object-unnamed: the unnamed object's tube" test "$(grep -c '^v ' "$tmp/uo/t.0001.obj" 2>/dev/null)" -eq 14
sceneWithObject named.obj "" >"$tmp/no.toml"
check scene-object-no-unnamed 2 "$bin" check "$tmp/no.toml"
says scene-object-no-unnamed "no.toml:8:10: "
says scene-object-no-unnamed "named.obj: has no unnamed object with a curve"

# --- a closed line resampled onto itself names the key and its place in
# the scene (it said "curve: points 5 and 6 coincide"), and blend --samples names the file.
cat >"$tmp/backline.toml" <<'EOF'
version = 1
[timeline]
frames = [1, 4]
[[skeleton]]
name = "s"
samples = 12
  [[skeleton.key]]
  frame = 1
  line = { from = [0, 0, 0], to = [0, 0, 2], samples = 6 }
  closed = true
  [[skeleton.key]]
  frame = 4
  ring = { radius = 1, samples = 12 }
EOF
check closed-line-resampled 2 "$bin" check "$tmp/backline.toml"
says closed-line-resampled "backline.toml:7:3: skeleton 's' key 0 resampled to 12 points (samples = 12): points 5 and 6 coincide"
check closed-line-resampled-run 2 "$bin" run "$tmp/backline.toml" --out "$tmp/backline"
says closed-line-resampled-run "backline.toml:7:3: skeleton 's' key 0 resampled"
ok "closed-line-resampled: nothing written" test ! -e "$tmp/backline"
printf '0 0 0\n0 0 0.4\n0 0 0.8\n0 0 1.2\n0 0 1.6\n0 0 2\n0 0 0\n' >"$tmp/backline.xyz"
check blend-resampled-onto-itself 2 "$bin" blend "$tmp/backline.xyz" "$tmp/rloop.xyz" --t 0.5 --samples 12 -o "$tmp/bl.xyz"
says blend-resampled-onto-itself "backline.xyz resampled to 12 points (--samples): points 5 and 6 coincide"
ok "blend-resampled-onto-itself: nothing written" test ! -e "$tmp/bl.xyz"
check chunk-huge-20-digits 2 "$bin" run --out "$tmp/ch" --chunk 1/99999999999999999999
says chunk-huge-20-digits "use at most 48 chunks"

# A report that cannot be written whole (a full disk, a closed standard output) fails the
# command: exit 1 with a message, not 0 with the report lost.
check stdout-full 1 bash -c '"$0" check "$1" >/dev/full' "$bin" "$scenes/creature.toml"
says stdout-full "skelmorph: cannot write the standard output"
says stdout-full "what it printed is incomplete"
check stdout-closed 1 bash -c '"$0" check "$1" >&-' "$bin" "$scenes/creature.toml"
says stdout-closed "skelmorph: cannot write the standard output"
check stdout-small-full 1 bash -c '"$0" convolve "$1" --radius 0.15 --voxel 0.05 -o "$2" >/dev/full' "$bin" "$data/arc.xyz" "$tmp/full.vdb"
says stdout-small-full "cannot write the standard output: No space left on device"
# A signal while the report's write waits for a reader (a full pipe: `check | less`, then
# Ctrl-C) cuts the write short (EINTR): a stop, exit 128 + signal, not a failed write.
for sig in INT TERM; do
  check "stdout-signal-$sig" 0 /usr/bin/python3 - "$bin" "$scenes/creature.toml" "$sig" "$tmp/sig.err" <<'PY'
import fcntl, os, signal, subprocess, sys, time
r, w = os.pipe()
fcntl.fcntl(w, 1031, 4096)  # F_SETPIPE_SZ: the report (16 KB) does not fit
err = open(sys.argv[4], "wb")
p = subprocess.Popen([sys.argv[1], "check", sys.argv[2]], stdout=w, stderr=err)
os.close(w)
time.sleep(1.0)
p.send_signal(getattr(signal, "SIG" + sys.argv[3]))
time.sleep(0.2)
while os.read(r, 65536):
    pass
want = 128 + getattr(signal, "SIG" + sys.argv[3])
rc = p.wait()
print("exit", rc, "expected", want)
sys.exit(0 if rc == want else 1)
PY
  ok "stdout-signal-$sig: no write failure claimed" bash -c '! grep -q "cannot write the standard output" "$0"' "$tmp/sig.err"
done

echo "hostile: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
