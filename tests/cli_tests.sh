#!/usr/bin/env bash
# Command line contract of skelmorph (README.md "Commands", docs/architecture.md "Errors and exit codes"):
# exit codes, messages, outputs.
set -u
bin="$1"
data="$2"
# shellcheck source=checks.sh
source "$(dirname "${BASH_SOURCE[0]}")/checks.sh"

check help 0 "$bin" --help
check blend-help 0 "$bin" blend --help
grep -q "Example" "$tmp/stdout" && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL blend help has no example"; }
check no-command 2 "$bin"
check unknown-option 2 "$bin" blend "$data/arc.xyz" "$data/helix.obj" --t 0.5 --bogus -o "$tmp/x.xyz"
check missing-t 2 "$bin" blend "$data/arc.xyz" "$data/helix.obj" -o "$tmp/x.xyz"
check t-out-of-range 2 "$bin" blend "$data/arc.xyz" "$data/helix.obj" --t 1.5 -o "$tmp/x.xyz"
check bad-method 2 "$bin" blend "$data/arc.xyz" "$data/helix.obj" --t 0.5 --method z -o "$tmp/x.xyz"
check missing-input 2 "$bin" blend "$tmp/nope.xyz" "$data/helix.obj" --t 0.5 -o "$tmp/x.xyz"
says missing-input "nope.xyz"
check malformed-input 2 "$bin" blend "$data/malformed.xyz" "$data/arc.xyz" --t 0.5 -o "$tmp/x.xyz"
says malformed-input "malformed.xyz:4:"
check duplicate-points 2 "$bin" blend "$data/duplicate.xyz" "$data/arc.xyz" --t 0.5 --samples 20 -o "$tmp/x.xyz"
says duplicate-points "coincide"
check count-mismatch 2 "$bin" blend "$data/arc.xyz" "$data/helix.obj" --t 0.5 -o "$tmp/x.xyz"
says count-mismatch "--samples"
check nan-twist 2 "$bin" blend "$data/arc.xyz" "$data/arc.xyz" --t 0.5 --twist nan -o "$tmp/x.xyz"
[ ! -e "$tmp/x.xyz" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: output written on bad input"; }
check unwritable 1 "$bin" blend "$data/arc.xyz" "$data/helix.obj" --t 0.5 --samples 30 -o "$tmp/no/dir/x.xyz"
says unwritable "$tmp/no/dir/x.xyz"

check blend-samples 0 "$bin" blend "$data/arc.xyz" "$data/helix.obj" --t 0.5 --samples 30 --method a -o "$tmp/mid.obj"
[ "$(grep -c '^v ' "$tmp/mid.obj")" -eq 30 ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: mid.obj lacks 30 vertices"; }
# blend at t = 1 gives the second key back.
check blend-end 0 "$bin" blend "$data/arc.xyz" "$data/arc_rev.xyz" --t 1 -o "$tmp/end.xyz"
awk 'NR==FNR { if ($1 !~ /^#/) a[n++] = $0; next } $1 !~ /^#/ { split(a[m++], p, " "); for (k = 1; k <= 3; k++) { d = p[k] - $k; if (d < 0) d = -d; if (d > 1e-9) bad = 1 } } END { exit bad }' \
  "$data/arc_rev.xyz" "$tmp/end.xyz" && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: t=1 is not the second key"; }
# Paper 5.3: a curve blended with itself under a pi twist (global, Q) is straight at t = 1/2.
check straighten 0 "$bin" blend "$data/arc.xyz" "$data/arc.xyz" --t 0.5 --twist 3.141592653589793 --twist-mode global -o "$tmp/s.xyz"
awk 'BEGIN { n = 0 } $1 !~ /^#/ { x[n] = $1; y[n] = $2; z[n] = $3; n++ } END {
  ux = x[n-1] - x[0]; uy = y[n-1] - y[0]; uz = z[n-1] - z[0]; L = sqrt(ux*ux + uy*uy + uz*uz);
  for (i = 0; i < n; i++) { dx = x[i] - x[0]; dy = y[i] - y[0]; dz = z[i] - z[0];
    cx = dy*uz - dz*uy; cy = dz*ux - dx*uz; cz = dx*uy - dy*ux;
    if (sqrt(cx*cx + cy*cy + cz*cz) / L > 1e-9 * L) exit 1 } }' "$tmp/s.xyz" \
  && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: pi-twist blend is not straight"; }

# Blend shapes (docs/blend-shapes.md): K keys mixed by weights. Largest difference of two curve files.
maxdiff() { awk 'NR==FNR { if ($1 !~ /^#/ && $1 != "o" && $1 != "l") a[n++] = $0; next }
  $1 !~ /^#/ && $1 != "o" && $1 != "l" { split(a[m++], p, " "); o = ($1 == "v") ? 1 : 0
    for (k = 1; k <= 3; k++) { d = p[k + o] - $(k + o); if (d < 0) d = -d; if (d > w) w = d } }
  END { if (m != n) w = 1e300; printf "%.3g", w }' "$1" "$2"; }
small() { awk -v d="$1" -v e="$2" 'BEGIN { exit !(d <= e) }'; }
check mix-one-hot 0 "$bin" blend "$data/arc.xyz" "$data/helix.obj" "$data/arc_rev.xyz" --weights 0,0,1 --samples 30 -o "$tmp/mix1.xyz"
check mix-key2 0 "$bin" blend "$data/arc_rev.xyz" "$data/arc.xyz" --t 0 --samples 30 -o "$tmp/key2.xyz"
small "$(maxdiff "$tmp/key2.xyz" "$tmp/mix1.xyz")" 1e-9 && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: weights 0,0,1 are not the third key"; }
check mix-two 0 "$bin" blend "$data/arc.xyz" "$data/helix.obj" --weights 0.7,0.3 --samples 30 --method a -o "$tmp/mix2.obj"
check mix-two-t 0 "$bin" blend "$data/arc.xyz" "$data/helix.obj" --t 0.3 --samples 30 --method a -o "$tmp/t2.obj"
small "$(maxdiff "$tmp/t2.obj" "$tmp/mix2.obj")" 1e-9 && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: weights 0.7,0.3 are not --t 0.3"; }
check mix-extrapolate 0 "$bin" blend "$data/arc.xyz" "$data/helix.obj" "$data/arc_rev.xyz" --weights 1.2,-0.1,-0.1 --samples 30 -o "$tmp/mix3.xyz"
check mix-count 2 "$bin" blend "$data/arc.xyz" "$data/helix.obj" "$data/arc_rev.xyz" --weights 0.5,0.5 --samples 30 -o "$tmp/x.xyz"
says mix-count "2 values for 3 keys"
check mix-sum 2 "$bin" blend "$data/arc.xyz" "$data/arc_rev.xyz" --weights 0.5,0.6 -o "$tmp/x.xyz"
says mix-sum "sum to"
# The sum as it is (not "1.000000"), weights too large to sum to 1, an
# overflowing sum; --weights empty, with an empty or bad field (named by its place).
check mix-sum-near 2 "$bin" blend "$data/arc.xyz" "$data/arc_rev.xyz" --weights 0.50000001,0.5 -o "$tmp/x.xyz"
says mix-sum-near "sum to 1.00000001"
check mix-sum-huge 2 "$bin" blend "$data/arc.xyz" "$data/arc_rev.xyz" --weights -3.4e38,3.4e38 -o "$tmp/x.xyz"
says mix-sum-huge "weights as large as 3.4e+38 cannot sum to 1"
check mix-sum-overflow 2 "$bin" blend "$data/arc.xyz" "$data/arc_rev.xyz" --weights 1.7e308,1.7e308 -o "$tmp/x.xyz"
says mix-sum-overflow "sum past the largest double"
check mix-weights-empty 2 "$bin" blend "$data/arc.xyz" "$data/arc_rev.xyz" --weights "" -o "$tmp/x.xyz"
says mix-weights-empty "--weights: empty"
check mix-weights-empty-inline 2 "$bin" blend "$data/arc.xyz" "$data/arc_rev.xyz" --weights= -o "$tmp/x.xyz"
says mix-weights-empty-inline "--weights: empty"
check mix-weights-empty-field 2 "$bin" blend "$data/arc.xyz" "$data/arc_rev.xyz" "$data/arc.xyz" --weights 0.5,,0.5 -o "$tmp/x.xyz"
says mix-weights-empty-field "field 2 of 3 is empty"
check mix-weights-last-empty 2 "$bin" blend "$data/arc.xyz" "$data/arc_rev.xyz" --weights 0.5,0.5, -o "$tmp/x.xyz"
says mix-weights-last-empty "field 3 of 3 is empty"
check mix-weights-word 2 "$bin" blend "$data/arc.xyz" "$data/arc_rev.xyz" --weights 0.5,half -o "$tmp/x.xyz"
says mix-weights-word "field 2 of 2 ('half') is not a number"
[ ! -e "$tmp/x.xyz" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: output written for bad weights"; }
check unknown-command 2 "$bin" nosuchcommand
says unknown-command "unknown command 'nosuchcommand'"
says unknown-command "the commands: blend, "
# The arc is 9.41 long, the helix 12.63: (w, 1 - w) keeps edges positive for w < 3.92 only.
check mix-edge-ok 0 "$bin" blend "$data/arc.xyz" "$data/helix.obj" --weights 3.5,-2.5 --samples 30 -o "$tmp/y.xyz"
check mix-edge-neg 2 "$bin" blend "$data/arc.xyz" "$data/helix.obj" --weights 4.5,-3.5 --samples 30 -o "$tmp/z.xyz"
says mix-edge-neg "edge"
[ ! -e "$tmp/z.xyz" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: output written for a negative edge"; }
check mix-and-t 2 "$bin" blend "$data/arc.xyz" "$data/arc_rev.xyz" --t 0.5 --weights 0.5,0.5 -o "$tmp/x.xyz"
check t-three-keys 2 "$bin" blend "$data/arc.xyz" "$data/arc_rev.xyz" "$data/arc.xyz" --t 0.5 -o "$tmp/x.xyz"
says t-three-keys "--weights"
# Loops mix as loops: two closed keys by weights (1 - t, t) are the closed blend at t (to the
# closure's tolerance); a loop and an open curve are refused.
awk 'BEGIN { for (i = 0; i <= 40; i++) { a = 6.283185307179586 * (i % 40) / 40
  print cos(a), sin(a), 0 > "'"$tmp"'/ring.xyz"
  print 1.5 * cos(a), 0.7 * sin(a), 0.3 * cos(2 * a) > "'"$tmp"'/saddle.xyz" } }'
check mix-loops 0 "$bin" blend "$tmp/ring.xyz" "$tmp/saddle.xyz" --weights 0.6,0.4 -o "$tmp/mixloop.xyz"
check mix-loops-t 0 "$bin" blend "$tmp/ring.xyz" "$tmp/saddle.xyz" --t 0.4 -o "$tmp/tloop.xyz"
small "$(maxdiff "$tmp/tloop.xyz" "$tmp/mixloop.xyz")" 1e-7 && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: weights 0.6,0.4 of two loops are not --t 0.4"; }
[ "$(grep -v '^#' "$tmp/mixloop.xyz" | head -1)" = "$(tail -1 "$tmp/mixloop.xyz")" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a mix of loops is not closed"; }
check mix-loops-few 2 "$bin" blend "$tmp/ring.xyz" "$tmp/saddle.xyz" --weights 0.5,0.5 --samples 3 -o "$tmp/x.xyz"
says mix-loops-few "at least 4 points"
check mix-loop-and-curve 2 "$bin" blend "$tmp/ring.xyz" "$data/arc.xyz" --weights 0.5,0.5 --samples 41 -o "$tmp/x.xyz"
says mix-loop-and-curve "is open and"
check mix-counts-differ 2 "$bin" blend "$data/arc.xyz" "$data/helix.obj" --weights 0.5,0.5 -o "$tmp/x.xyz"
says mix-counts-differ "--samples"
[ ! -e "$tmp/x.xyz" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: output written on bad weights"; }

check run-demo 0 "$bin" run --out "$tmp/out" --quiet
[ "$(ls "$tmp/out" | grep -c '^fig5\.[0-9][0-9][0-9][0-9]\.obj$')" -eq 48 ] && [ "$(ls "$tmp/out" | grep -c '^fig5_blob\.[0-9][0-9][0-9][0-9]\.vdb$')" -eq 48 ] && [ "$(ls "$tmp/out" | grep -c '^fig5_tube\.[0-9][0-9][0-9][0-9]\.obj$')" -eq 48 ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: demo did not write 48 frames"; ls "$tmp/out"; }
[ -s "$tmp/stderr" ] && { fail=$((fail + 1)); echo "FAIL: --quiet printed"; } || pass=$((pass + 1))
check run-subset 0 "$bin" run --out "$tmp/sub" --frames 1-48:10
[ "$(ls "$tmp/sub" | wc -l)" -eq 20 ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: 1-48:10 is not 5 frames"; }
cmp -s "$tmp/sub/fig5.0011.obj" "$tmp/out/fig5.0011.obj" && cmp -s "$tmp/sub/fig5_blob.0011.vdb" "$tmp/out/fig5_blob.0011.vdb" && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: subset frame differs from the full run"; }
check cache-missing-frames 2 "$bin" cache "$data/../../scenes/fig5.toml" --out "$tmp/sub"
says cache-missing-frames "fig5_tube.0002.obj: missing"
[ ! -e "$tmp/sub/fig5_tube.pc2" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: cache wrote with frames missing"; }
[ -s "$tmp/out/fig5_tube.pc2" ] && [ "$(head -c 11 "$tmp/out/fig5_tube.pc2")" = POINTCACHE2 ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a whole run wrote no point cache"; }
check run-up-y 0 "$bin" run --out "$tmp/up" --frames 5 --up y --quiet
awk 'NR==FNR { if ($1 == "v") { y[n] = $3; z[n] = $4; n++ } next } $1 == "v" { if ($3 != z[m] || $4 != -y[m]) bad = 1; m++ } END { exit bad || m != n }' \
  "$tmp/out/fig5.0005.obj" "$tmp/up/fig5.0005.obj" && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: --up y is not (x, z, -y)"; }
check run-threads 0 "$bin" run --out "$tmp/one" --threads 1 --quiet
diff -r "$tmp/one" "$tmp/out" >/dev/null && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: output depends on the thread count"; }
check run-bad-frames 2 "$bin" run --out "$tmp/x" --frames 9-3
check run-scene 2 "$bin" run "$data/arc.xyz" --out "$tmp/x"
says run-scene "arc.xyz:"
# Resume: delete some frames, rerun with --skip-existing, compare with the full run.
cp -r "$tmp/out" "$tmp/resume" && rm "$tmp/resume/fig5.0007.obj" "$tmp/resume/fig5_blob.0030.vdb" "$tmp/resume/fig5_tube.0048.obj"
check run-resume 0 "$bin" run --out "$tmp/resume" --skip-existing --quiet
diff -r "$tmp/resume" "$tmp/out" >/dev/null && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: resumed run differs"; }
check check-demo-scene 0 "$bin" check "$data/../../scenes/fig5.toml"
grep -q "a run writes" "$tmp/stdout" && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: check printed no summary"; }
check run-unwritable 1 "$bin" run --out /proc/skelmorph-no --quiet

check tube-help 0 "$bin" tube --help
check tube 0 "$bin" tube "$data/helix.obj" --radius 0.1 --sides 12 --caps round -o "$tmp/tube.ply"
[ -s "$tmp/tube.ply" ] && head -c 3 "$tmp/tube.ply" | grep -q ply && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: tube.ply missing"; }
check tube-obj 0 "$bin" tube "$data/arc.xyz" --radius 0.1 --profile square -o "$tmp/tube.obj"
[ "$(grep -c '^v ' "$tmp/tube.obj")" -eq $((24 * 4 + 2)) ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: square tube vertex count"; }
check tube-tight 0 "$bin" tube "$data/helix.obj" --radius 1.5 -o "$tmp/tight.obj"
says tube-tight "tight bend at vertex"
check tube-bad-radius 2 "$bin" tube "$data/helix.obj" --radius 0 -o "$tmp/x.obj"
check tube-bad-profile 2 "$bin" tube "$data/helix.obj" --radius 0.1 --profile "$data/malformed.xyz" -o "$tmp/x.obj"
says tube-bad-profile "malformed.xyz:2:"
check tube-unwritable 1 "$bin" tube "$data/helix.obj" --radius 0.1 -o "$tmp/no/dir/x.obj"
says tube-unwritable "$tmp/no/dir/x.obj"
check tube-format 2 "$bin" tube "$data/helix.obj" --radius 0.1 -o "$tmp/x.fbx"
[ ! -e "$tmp/x.obj" ] && [ -z "$(ls "$tmp" | grep skelmorph-tmp)" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: partial output left"; }
check convolve-help 0 "$bin" convolve --help
check convolve 0 "$bin" convolve "$data/arc.xyz" "$data/helix.obj" --radius 0.15 --voxel 0.05 -o "$tmp/c.vdb" --mesh "$tmp/c.obj"
[ -s "$tmp/c.vdb" ] && [ "$(grep -c '^f ' "$tmp/c.obj")" -gt 100 ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: convolve outputs"; }
check convolve-nothing 2 "$bin" convolve "$data/arc.xyz" --radius 0.15 --voxel 0.05
check convolve-tiny-voxel 2 "$bin" convolve "$data/arc.xyz" --radius 0.15 --voxel 1e-4 -o "$tmp/big.vdb"
says convolve-tiny-voxel "active voxels"
[ ! -e "$tmp/big.vdb" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: refused run left a file"; }
check convolve-unwritable 1 "$bin" convolve "$data/arc.xyz" --radius 0.15 --voxel 0.05 -o "$tmp/no/dir/c.vdb"

printf 'version = 1\n[timeline]\nfsp = 24\n' > "$tmp/bad.toml"
check check-demo 0 "$bin" check "$data/../../scenes/fig5.toml"
grep -q "^a frame takes about [0-9.]* MiB of memory while it is built$" "$tmp/stdout" && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: check does not give the frame's memory"; cat "$tmp/stdout"; }
check check-bad-scene 2 "$bin" check "$tmp/bad.toml"
says check-bad-scene "bad.toml:3:1: unknown key 'fsp' in [timeline] (did you mean 'fps'?)"
check run-bad-scene 2 "$bin" run "$tmp/bad.toml" --out "$tmp/badout"
[ ! -e "$tmp/badout" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a refused scene created output"; }

# A folder where a file is expected, and a scene too large to be one: refused before reading.
mkdir -p "$tmp/folder.toml" "$tmp/folder.xyz"
check scene-is-folder 2 "$bin" check "$tmp/folder.toml"
says scene-is-folder "folder.toml: is a directory, not a scene file"
check curve-is-folder 2 "$bin" blend "$tmp/folder.xyz" "$data/arc.xyz" --t 0.5 -o "$tmp/f.xyz"
says curve-is-folder "folder.xyz: is a directory, not a curve file"
truncate -s 65M "$tmp/huge.toml"
check scene-too-large 2 "$bin" run "$tmp/huge.toml" --out "$tmp/hugeout"
says scene-too-large "huge.toml: the scene is 65 MiB; the largest accepted is 64 MiB"
check blend-too-many-samples 2 "$bin" blend "$data/arc.xyz" "$data/arc.xyz" --t 0.5 --samples 10000001 -o "$tmp/f.xyz"

# A memory budget smaller than a frame: one frame at a time, the same files.
check run-small-memory 0 "$bin" run --out "$tmp/mem" --threads 2 --memory 0.001 --frames 1-8
says run-small-memory "running one frame at a time"
for f in "$tmp/mem"/*; do cmp -s "$f" "$tmp/out/$(basename "$f")" || { fail=$((fail + 1)); echo "FAIL: $f differs under a small memory budget"; }; done
check run-bad-memory 2 "$bin" run --out "$tmp/mem" --memory -3
# nan passes the option parser's "positive" (it was taken, a budget of nan bytes): refused
# as the module refuses it.
check run-nan-memory 2 "$bin" run --out "$tmp/mem-nan" --memory nan --frames 1-2
says run-nan-memory "--memory must be a positive number of GiB"

# Every scene of scenes/ runs (two frames each) and writes what check announces.
for scene in "$data"/../../scenes/*.toml; do
  name=$(basename "$scene" .toml)
  perFrame=$("$bin" check "$scene" | sed -n 's/^a run writes \([0-9]*\) file(s) a frame.*/\1/p')
  first=$(sed -n 's/^frames = \[\([-0-9]*\),.*/\1/p' "$scene")
  check "scene-$name" 0 "$bin" run "$scene" --out "$tmp/scenes/$name" --frames "$first-$((first + 1))" --quiet
  [ -n "$perFrame" ] && [ "$(ls "$tmp/scenes/$name" | grep -c '\.[0-9][0-9][0-9][0-9]\.')" -eq $((2 * perFrame)) ] && pass=$((pass + 1)) \
    || { fail=$((fail + 1)); echo "FAIL: scene $name wrote $(ls "$tmp/scenes/$name" | wc -l) files, expected 2 x $perFrame"; }
done

# --chunk I/N: N contiguous chunks of the frames, every frame exactly once, the same bytes as
# one run (the point caches are the full run's alone: `skelmorph cache` assembles them after).
for task in 0 1 2; do
  check "chunk-$task" 0 "$bin" run --out "$tmp/chunks" --chunk "$task/3" --threads 1
done
says chunk-2 "chunk 2/3: frames 33-48 (16)"
# A chunk writes no point cache; 'cache' assembles it from the frame files, as run does.
[ ! -e "$tmp/chunks/fig5_tube.pc2" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a farm chunk wrote a point cache"; }
check cache-farm 0 "$bin" cache "$data/../../scenes/fig5.toml" --out "$tmp/chunks" --quiet
diff -r "$tmp/chunks" "$tmp/out" >/dev/null && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: 3 chunks differ from a single run"; diff -rq "$tmp/chunks" "$tmp/out" | head -3; }
# Uneven chunks of a --frames list: 10 frames in 4 chunks are 1-2, 3-5, 6-7, 8-10.
spans=""
for task in 0 1 2 3; do
  check "chunk-uneven-$task" 0 "$bin" run --out "$tmp/uneven" --frames 1-10 --chunk "$task/4"
  spans="$spans $(sed -n 's/^skelmorph: chunk [0-9]*\/4: frames \([-0-9]*\) .*/\1/p' "$tmp/stderr")"
done
[ "$spans" = " 1-2 3-5 6-7 8-10" ] && [ "$(ls "$tmp/uneven" | grep -c '^fig5\.[0-9]*\.obj$')" -eq 10 ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: 10 frames in 4 chunks gave '$spans'"; }
for bad in 3/3 1/0 -1/3 1 a/b 0/3x 1/3/3 ""; do
  check "chunk-bad-'$bad'" 2 "$bin" run --out "$tmp/badchunk" --chunk "$bad"
done
says "chunk-bad-''" "expected I/N"
check chunk-too-many 2 "$bin" run --out "$tmp/badchunk" --chunk 0/49
says chunk-too-many "48 frame(s) to split"
# --frames outside the scene's range, or absurd: refused at once, nothing created.
check frames-past-end 2 "$bin" run --out "$tmp/badchunk" --frames 40-60
says frames-past-end "frames 40-60 are outside the scene's frames 1-48"
check frames-before-start 2 "$bin" run --out "$tmp/badchunk" --frames 0
says frames-before-start "outside the scene's frames 1-48"
check frames-absurd 2 timeout 10 "$bin" run --out "$tmp/badchunk" --frames -2000000000-2000000000:1
says frames-absurd "outside the scene's frames"
check frames-overflow 2 "$bin" run --out "$tmp/badchunk" --frames 1-99999999999
[ ! -e "$tmp/badchunk" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a refused --chunk or --frames created the output folder"; }
# The SLURM script outside SLURM: CHUNKS must be 1 (the real cluster: tests/farm/farm_test.sh).
check slurm-script-no-array 2 env -u SLURM_JOB_ID -u SLURM_ARRAY_JOB_ID SKELMORPH="$bin" bash "$data/../../scripts/slurm/skelmorph-array.sh" "$data/../../scenes/fig5.toml" "$tmp/farm" 3
says slurm-script-no-array "CHUNKS is 3"
check slurm-script-zero 2 env SKELMORPH="$bin" bash "$data/../../scripts/slurm/skelmorph-array.sh" "$data/../../scenes/fig5.toml" "$tmp/farm" 0
says slurm-script-zero "CHUNKS is 0"
[ ! -e "$tmp/farm" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a refused script run wrote $tmp/farm"; }

# Records (docs/farm.md): --skip-existing keeps only files made from the scene as it is now.
# An edit of the tube re-renders the tube's files alone; the curves and the convolution stay.
cat >"$tmp/rec.toml" <<'EOF'
version = 1
[timeline]
frames = [1, 4]
[[skeleton]]
name = "k"
samples = 20
  [[skeleton.key]]
  frame = 1
  line = { from = [0, 0, 0], to = [0, 0, 2] }
  [[skeleton.key]]
  frame = 4
  arc = { radius = 1.0, angle = 2.0, samples = 20 }
[[tube]]
name = "k_tube"
skeleton = "k"
radius = 0.1
[[convolution]]
name = "k_blob"
skeletons = ["k"]
radius = 0.15
voxel = 0.08
EOF
check record-first 0 "$bin" run "$tmp/rec.toml" --out "$tmp/rec" --quiet
[ "$(ls -A "$tmp/rec/.skelmorph" | grep -c '\.record$')" -eq 17 ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: not one record per frame file and point cache (16 + k_tube.pc2): $(ls -A "$tmp/rec/.skelmorph" | head -3)"; }
cp -a "$tmp/rec" "$tmp/rec.before"
touch -d '2001-01-01 00:00' "$tmp"/rec/k*.*
check record-unchanged 0 "$bin" run "$tmp/rec.toml" --out "$tmp/rec" --skip-existing
says record-unchanged "17 kept, 0 stale rewritten"
[ -z "$(find "$tmp/rec" -maxdepth 1 -name 'k*.[0-9]*.*' -newermt '2002-01-01')" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: an unchanged scene rewrote frames"; }
sed -i 's/^radius = 0.1$/radius = 0.2/' "$tmp/rec.toml"
check record-edited 0 "$bin" run "$tmp/rec.toml" --out "$tmp/rec" --skip-existing
says record-edited "5 existing file(s) were stale"  # 4 tube frames and the tube's .pc2
says record-edited "12 kept, 5 stale rewritten"
newer=$(find "$tmp/rec" -maxdepth 1 -name 'k*.[0-9]*.*' -newermt '2002-01-01' | sort | xargs -n1 basename | tr '\n' ' ')
[ "$newer" = "k_tube.0001.obj k_tube.0002.obj k_tube.0003.obj k_tube.0004.obj " ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: the edit rewrote '$newer', expected the 4 tube frames"; }
for f in "$tmp"/rec/k_tube.*.obj; do cmp -s "$f" "$tmp/rec.before/$(basename "$f")" && { fail=$((fail + 1)); echo "FAIL: $f is still the old tube"; }; done
check record-fresh 0 "$bin" run "$tmp/rec.toml" --out "$tmp/rec.fresh" --quiet
diff -r "$tmp/rec" "$tmp/rec.fresh" >/dev/null && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: resumed edited scene differs from a fresh run"; diff -rq "$tmp/rec" "$tmp/rec.fresh" | head -3; }
# The output folder is not in the records: another folder's files, copied here, are kept.
rm -rf "$tmp/rec.copy" && cp -a "$tmp/rec.fresh" "$tmp/rec.copy"
check record-moved 0 "$bin" run "$tmp/rec.toml" --out "$tmp/rec.copy" --skip-existing
says record-moved "17 kept, 0 stale rewritten"
# A file without its record, and a file changed after its record: both stale.
rm "$tmp/rec/.skelmorph/k.0002.obj.record"
echo "# edited by hand" >>"$tmp/rec/k_blob.0003.obj"
check record-damaged 0 "$bin" run "$tmp/rec.toml" --out "$tmp/rec" --skip-existing
says record-damaged "2 existing file(s) were stale"
diff -r "$tmp/rec" "$tmp/rec.fresh" >/dev/null && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: damaged files not restored"; diff -rq "$tmp/rec" "$tmp/rec.fresh" | head -3; }
# A key moved to another frame: every file of the skeleton and its skins is stale.
sed -i 's/^  frame = 4$/  frame = 3/' "$tmp/rec.toml"
check record-key 0 "$bin" run "$tmp/rec.toml" --out "$tmp/rec" --skip-existing
says record-key "17 existing file(s) were stale"

# Kill runs with SIGKILL at random moments: after each kill every finished file is complete
# (anything else is a temporary of the dead process), the next run (itself killed at a random
# moment half of the time) removes those temporaries, and a last --skip-existing run ends
# byte-identical to an uninterrupted run. SKELMORPH_KILL_SEED replays a sequence.
seed=${SKELMORPH_KILL_SEED:-$$}
RANDOM=$seed
echo "kill test seed $seed (SKELMORPH_KILL_SEED=$seed replays it)"
onlyCompleteFiles() {  # $1: folder of a killed run
  local f ok=1
  for f in "$1"/*; do
    [ -e "$f" ] || continue
    case "$f" in *.skelmorph-tmp.*) continue ;; esac
    cmp -s "$f" "$tmp/out/$(basename "$f")" || { ok=0; echo "FAIL: $f is not the finished file (seed $seed)"; }
  done
  [ "$ok" -eq 1 ] && pass=$((pass + 1)) || fail=$((fail + 1))
}
for round in 1 2 3 4 5 6; do
  rm -rf "$tmp/killed"
  for attempt in 1 2; do
    [ "$attempt" -eq 2 ] && [ $((RANDOM % 2)) -eq 0 ] && break
    ms=$((RANDOM % 1000))
    [ $((RANDOM % 3)) -eq 0 ] && ms=$((ms + 1000))  # now and then later, in the big frames
    delay=$(printf '%d.%03d' $((ms / 1000)) $((ms % 1000)))
    "$bin" run --out "$tmp/killed" --quiet --threads 2 --skip-existing &
    pid=$!
    sleep "$delay"
    kill -9 "$pid" 2>/dev/null
    wait "$pid" 2>/dev/null
    onlyCompleteFiles "$tmp/killed"
  done
  check "resume-after-kill-$round" 0 "$bin" run --out "$tmp/killed" --skip-existing --quiet
  diff -r "$tmp/killed" "$tmp/out" >/dev/null && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: resumed run after kills differs (seed $seed)"; diff -rq "$tmp/killed" "$tmp/out" | head -3; }
done

# Previews: EXR and PNG a frame, the contact sheet and the figure of a scene that asks.
check run-preview 0 "$bin" run --out "$tmp/pv" --preview --frames 1-48:24 --quiet
[ -s "$tmp/pv/preview.0025.exr" ] && [ -s "$tmp/pv/preview.0025.png" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: preview files missing"; }
check run-preview-one-thread 0 "$bin" run --out "$tmp/pv1" --preview --frames 1-48:24 --quiet --threads 1
diff -r "$tmp/pv1" "$tmp/pv" >/dev/null && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: previews depend on the thread count"; diff -rq "$tmp/pv1" "$tmp/pv" | head -3; }
[ -s "$tmp/scenes/fig7_method_a/preview.sheet.png" ] && [ -s "$tmp/scenes/fig7_method_a/preview.figure.png" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: sheet or figure missing"; }
check render-vdb 0 "$bin" render "$tmp/out/fig5_blob.0024.vdb" -o "$tmp/blob.png" --width 64 --height 48
[ -s "$tmp/blob.png" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: render wrote nothing"; }
check render-mesh 0 "$bin" render "$tmp/out/fig5_tube.0024.obj" -o "$tmp/tube.exr" --width 64 --height 48
check render-missing 2 "$bin" render "$tmp/none.vdb" -o "$tmp/x.png"
check render-format 2 "$bin" render "$tmp/out/fig5_tube.0024.obj" -o "$tmp/x.jpg"

# SIGINT: the frames in flight stop, exit code 130, every file left is complete.
rm -rf "$tmp/int"
"$bin" run --out "$tmp/int" --threads 1 >/dev/null 2>"$tmp/int.err" &
pid=$!
# Sent once the run writes its first frame, not after a fixed delay: a background job starts
# with SIGINT ignored, so a signal that came before the handlers (a loaded machine) was lost.
for _ in $(seq 1 1000); do
  [ -n "$(ls -A "$tmp/int" 2>/dev/null)" ] && break
  sleep 0.01
done
kill -INT "$pid"
wait "$pid"
rc=$?
[ "$rc" -eq 130 ] && grep -q "interrupted" "$tmp/int.err" && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: SIGINT gave exit $rc"; cat "$tmp/int.err"; }
[ -z "$(ls "$tmp/int" | grep skelmorph-tmp)" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: SIGINT left temporaries"; }
[ "$(ls "$tmp/int" | wc -l)" -lt "$(ls "$tmp/out" | wc -l)" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: SIGINT did not stop the run"; }
for f in "$tmp/int"/*; do [ -e "$f" ] || continue; cmp -s "$f" "$tmp/out/$(basename "$f")" || { fail=$((fail + 1)); echo "FAIL: $f incomplete after SIGINT"; }; done

# SIGINT and SIGTERM stop every command within a second, even inside one long convolution,
# tube or render: exit 130 / 143, no file and no temporary left. (SKELMORPH_STOP_MS widens
# the bound for sanitizer builds.)
stop_ms=${SKELMORPH_STOP_MS:-1000}
awk 'BEGIN { for (i = 0; i < 100000; i++) { s = i / 100000; printf "%.9f %.9f %.9f\n", cos(60 * s), sin(60 * s), 10 * s } }' >"$tmp/long.xyz"
stops() {  # stops NAME SIGNAL WANT_RC DELAY COMMAND...: signal after DELAY s, time the stop
  # (a `run` keeps its complete frames: only temporaries count as left behind there)
  local name=$1 sig=$2 want=$3 delay=$4
  shift 4
  rm -rf "$tmp/stop" && mkdir -p "$tmp/stop"
  "$@" >/dev/null 2>"$tmp/stop.err" &
  local pid=$!
  sleep "$delay"
  if ! kill -0 "$pid" 2>/dev/null; then
    fail=$((fail + 1)); echo "FAIL $name: finished before the signal (make it longer)"; wait "$pid"; return
  fi
  local t0 t1 rc
  t0=$(date +%s%N)
  kill "-$sig" "$pid"
  wait "$pid"
  rc=$?
  t1=$(date +%s%N)
  local ms=$(((t1 - t0) / 1000000))
  local left
  left=$(ls -A "$tmp/stop")
  case "$name" in run-*) left=$(ls -A "$tmp/stop" | grep skelmorph-tmp) ;; esac
  if [ "$rc" -eq "$want" ] && [ "$ms" -le "$stop_ms" ] && [ -z "$left" ]; then
    pass=$((pass + 1))
  else
    fail=$((fail + 1)); echo "FAIL $name: exit $rc (expected $want) after $ms ms (limit $stop_ms), left: $left"; cat "$tmp/stop.err"
  fi
}
stops convolve-term TERM 143 1 "$bin" convolve "$tmp/long.xyz" --radius 0.05 --voxel 0.002 -o "$tmp/stop/c.vdb" --mesh "$tmp/stop/c.obj"
stops convolve-int INT 130 1 "$bin" convolve "$tmp/long.xyz" --radius 0.05 --voxel 0.002 -o "$tmp/stop/c.vdb"
# tube-term at a known point: once the tube's temporary holds bytes (the sweep
# is writing), the process is frozen (SIGSTOP), signalled, and let go (SIGCONT): it cannot
# finish before the signal, however fast the machine (a 0.5 s delay lost the race here).
stops_writing() {  # stops_writing NAME SIGNAL WANT_RC COMMAND...: as stops, at the first bytes
  local name=$1 sig=$2 want=$3
  shift 3
  rm -rf "$tmp/stop" && mkdir -p "$tmp/stop"
  "$@" >/dev/null 2>"$tmp/stop.err" &
  local pid=$! waited=0
  until [ -n "$(find "$tmp/stop" -type f -size +0 2>/dev/null)" ] || ! kill -0 "$pid" 2>/dev/null || [ "$waited" -ge 3000 ]; do
    sleep 0.01; waited=$((waited + 1))
  done
  kill -STOP "$pid" 2>/dev/null
  if ! kill -0 "$pid" 2>/dev/null || [ -z "$(find "$tmp/stop" -type f -size +0)" ]; then
    fail=$((fail + 1)); echo "FAIL $name: no temporary with bytes seen (exit before writing?)"; kill -CONT "$pid" 2>/dev/null; wait "$pid"; return
  fi
  kill "-$sig" "$pid"
  local t0 t1 rc
  t0=$(date +%s%N)
  kill -CONT "$pid"
  wait "$pid"
  rc=$?
  t1=$(date +%s%N)
  local ms=$(((t1 - t0) / 1000000)) left
  left=$(ls -A "$tmp/stop")
  if [ "$rc" -eq "$want" ] && [ "$ms" -le "$stop_ms" ] && [ -z "$left" ]; then pass=$((pass + 1)); else
    fail=$((fail + 1)); echo "FAIL $name: exit $rc (expected $want) after $ms ms (limit $stop_ms), left: $left"; cat "$tmp/stop.err"; fi
}
stops_writing tube-term TERM 143 "$bin" tube "$tmp/long.xyz" --radius 0.01 --sides 100 -o "$tmp/stop/t.ply"
stops_writing tube-int INT 130 "$bin" tube "$tmp/long.xyz" --radius 0.01 --sides 100 -o "$tmp/stop/t.ply"
stops render-term TERM 143 1 "$bin" render "$tmp/out/fig5_tube.0024.obj" -o "$tmp/stop/r.png" --width 4000 --height 4000 --samples 16
# creature (about 2.5 s on two threads): the demo now runs in about a second, the delay
stops run-term TERM 143 1 "$bin" run "$data/../../scenes/creature.toml" --out "$tmp/stop" --threads 2
# A 400-point ring becoming a trefoil over 40 frames, self_intersection "avoid"
# (about 20 s of loop closures and contact searches on this machine: it cannot end before a
# signal 1 s in). check and run stop within the limit, 130/143, nothing printed or written.
{ printf 'version = 1\n[timeline]\nframes = [1, 40]\n[output]\nfolder = "out_c40"\nvdb = false\n'
  printf '[[skeleton]]\nname = "loop"\nsamples = 400\nself_intersection = "avoid"\n'
  printf '  [[skeleton.key]]\n  frame = 1\n  ring = { radius = 2.0, samples = 400 }\n'
  printf '  [[skeleton.key]]\n  frame = 40\n  trefoil = { radius = 2.0, samples = 400 }\n'
  printf '[[tube]]\nname = "t"\nskeleton = "loop"\nradius = 0.15\nsides = 16\n'
  printf '[[convolution]]\nname = "b"\nskeletons = ["loop"]\nradius = 0.15\nvoxel = 0.05\n'; } >"$tmp/c40.toml"
stops check-int INT 130 1 "$bin" check "$tmp/c40.toml"
stops check-term TERM 143 1 "$bin" check "$tmp/c40.toml"
stops run-c40-int INT 130 1 "$bin" run "$tmp/c40.toml" --out "$tmp/stop/out"
[ ! -e "$tmp/stop/out" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL run-c40-int: the output folder was made"; }

# A file size limit (a full disk): a clean error naming the file, exit 1, nothing left.
( ulimit -f 16; "$bin" tube "$data/helix.obj" --radius 0.1 --sides 64 -o "$tmp/big/huge.obj" ) >/dev/null 2>"$tmp/big.err" || true
mkdir -p "$tmp/big"
( ulimit -f 16; exec "$bin" tube "$data/helix.obj" --radius 0.1 --sides 64 --caps round -o "$tmp/big/huge.obj" ) 2>"$tmp/big.err"
rc=$?
[ "$rc" -eq 1 ] && grep -q "huge.obj" "$tmp/big.err" && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: file size limit gave exit $rc"; cat "$tmp/big.err"; }
[ -z "$(ls "$tmp/big")" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a partial file was left: $(ls "$tmp/big")"; }
( ulimit -f 16; exec "$bin" blend "$data/arc.xyz" "$data/arc.xyz" --t 0.5 --samples 20000 -o "$tmp/big/c.xyz" ) 2>"$tmp/big.err"
rc=$?
[ "$rc" -eq 1 ] && [ -z "$(ls "$tmp/big")" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: curve write under a size limit: exit $rc, left $(ls "$tmp/big")"; }

# The launcher (apps/skelmorph/launcher.cpp): it starts skelmorph-core, beside it or in
# ../libexec/skelmorph/, with glibc's huge-page tunable added to the user's; arguments as
# given. Observed through a stand-in core that prints what it was started with.
launcher="$(dirname "$bin")/skelmorph"
mkdir -p "$tmp/launch/bin" "$tmp/launch/libexec/skelmorph" "$tmp/lonely"
cp "$launcher" "$tmp/launch/bin/skelmorph"
cp "$launcher" "$tmp/lonely/skelmorph"
printf '#!/bin/sh\nprintf "%%s|" "$GLIBC_TUNABLES" "$@"\nexit 7\n' >"$tmp/launch/libexec/skelmorph/skelmorph-core"
chmod +x "$tmp/launch/libexec/skelmorph/skelmorph-core"
launched() {  # launched NAME EXPECTED_STDOUT [VAR=VALUE...] -- ARGS...
  local name="$1" want="$2" envs=()
  shift 2
  while [ "$1" != -- ]; do envs+=("$1"); shift; done
  shift
  env -u GLIBC_TUNABLES "${envs[@]}" "$tmp/launch/bin/skelmorph" "$@" >"$tmp/stdout" 2>"$tmp/stderr"
  local rc=$?
  if [ "$rc" -eq 7 ] && [ "$(cat "$tmp/stdout")" = "$want" ]; then pass=$((pass + 1)); else
    fail=$((fail + 1)); echo "FAIL launcher $name: exit $rc, started with '$(cat "$tmp/stdout")', expected '$want'"; fi
}
launched plain 'glibc.malloc.hugetlb=1|run|a b||--x=|' -- run "a b" "" --x=
launched kept 'glibc.malloc.arena_max=2:glibc.malloc.hugetlb=1|tube|' GLIBC_TUNABLES=glibc.malloc.arena_max=2 -- tube
launched user-off 'glibc.malloc.hugetlb=0|--help|' GLIBC_TUNABLES=glibc.malloc.hugetlb=0 -- --help
launched empty 'glibc.malloc.hugetlb=1|x|' GLIBC_TUNABLES= -- x
# Through a link in another folder (the core is beside the real file) and through PATH.
mkdir -p "$tmp/elsewhere"
ln -sf "$tmp/launch/bin/skelmorph" "$tmp/elsewhere/sk"
env -u GLIBC_TUNABLES "$tmp/elsewhere/sk" a >"$tmp/stdout" 2>"$tmp/stderr"
[ "$?" -eq 7 ] && [ "$(cat "$tmp/stdout")" = 'glibc.malloc.hugetlb=1|a|' ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL launcher through a link: $(cat "$tmp/stdout")"; }
env -u GLIBC_TUNABLES PATH="$tmp/elsewhere:$PATH" sk b >"$tmp/stdout" 2>"$tmp/stderr"
[ "$?" -eq 7 ] && [ "$(cat "$tmp/stdout")" = 'glibc.malloc.hugetlb=1|b|' ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL launcher through PATH: $(cat "$tmp/stdout")"; }
# Without /proc (a mount namespace hiding it; where unshare may, as root in CI).
if unshare -m true 2>/dev/null; then
  # stdout alone: a sanitizer build's launcher warns on stderr that it cannot name itself.
  unshare -m sh -c 'mount -t tmpfs none /proc && exec env -u GLIBC_TUNABLES "$0" c' "$tmp/elsewhere/sk" >"$tmp/stdout" 2>"$tmp/stderr"
  [ "$?" -eq 7 ] && [ "$(cat "$tmp/stdout")" = 'glibc.malloc.hugetlb=1|c|' ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL launcher without /proc: $(cat "$tmp/stdout" "$tmp/stderr")"; }
fi
# The core beside the launcher comes first; a core that cannot run is named with its reason.
mkdir -p "$tmp/beside/bin" "$tmp/beside/libexec/skelmorph"
cp "$launcher" "$tmp/beside/bin/skelmorph"
printf '#!/bin/sh\nexit 8\n' >"$tmp/beside/bin/skelmorph-core"
printf '#!/bin/sh\nexit 9\n' >"$tmp/beside/libexec/skelmorph/skelmorph-core"
chmod +x "$tmp/beside/bin/skelmorph-core" "$tmp/beside/libexec/skelmorph/skelmorph-core"
check launcher-beside 8 "$tmp/beside/bin/skelmorph"
chmod -x "$tmp/beside/bin/skelmorph-core" "$tmp/beside/libexec/skelmorph/skelmorph-core"
check launcher-not-executable 1 "$tmp/beside/bin/skelmorph"
says launcher-not-executable "bin/../libexec/skelmorph/skelmorph-core: Permission denied"
check launcher-no-core 1 "$tmp/lonely/skelmorph" --help
says launcher-no-core "cannot start the program skelmorph-core"
says launcher-no-core "(reinstall skelmorph)"
# tube and blend start skelmorph-mesh (beside the launcher or in libexec) where there is one,
# any other first argument skelmorph-core; without skelmorph-mesh the core runs them (the
# "kept" case above: `tube` reached the stand-in core).
mkdir -p "$tmp/meshed/bin" "$tmp/meshed/libexec/skelmorph"
cp "$launcher" "$tmp/meshed/bin/skelmorph"
printf '#!/bin/sh\nprintf "%%s|" core "$@"\nexit 7\n' >"$tmp/meshed/libexec/skelmorph/skelmorph-core"
printf '#!/bin/sh\nprintf "%%s|" mesh "$@"\nexit 7\n' >"$tmp/meshed/libexec/skelmorph/skelmorph-mesh"
chmod +x "$tmp/meshed/libexec/skelmorph/skelmorph-core" "$tmp/meshed/libexec/skelmorph/skelmorph-mesh"
for args in "tube|mesh|tube|x.xyz|" "blend|mesh|blend|" "run|core|run|" "--help|core|--help|" \
  "tubes|core|tubes|" "convolve|core|convolve|tube|"; do
  first="${args%%|*}"
  want="${args#*|}"
  case "$first" in convolve) set -- convolve tube ;; tube) set -- tube x.xyz ;; *) set -- "$first" ;; esac
  "$tmp/meshed/bin/skelmorph" "$@" >"$tmp/stdout" 2>"$tmp/stderr"
  rc=$?
  [ "$rc" -eq 7 ] && [ "$(cat "$tmp/stdout")" = "$want" ] && pass=$((pass + 1)) ||
    { fail=$((fail + 1)); echo "FAIL launcher routes '$*': exit $rc, '$(cat "$tmp/stdout")', expected '$want'"; }
done
# Both programs from one place: a core beside the launcher and an older installation's
# skelmorph-mesh in libexec: tube goes to the core beside it, not to the other installation.
mkdir -p "$tmp/skew/bin" "$tmp/skew/libexec/skelmorph"
cp "$launcher" "$tmp/skew/bin/skelmorph"
printf '#!/bin/sh\nprintf "%%s|" beside "$@"\nexit 7\n' >"$tmp/skew/bin/skelmorph-core"
printf '#!/bin/sh\nprintf "%%s|" old-mesh "$@"\nexit 7\n' >"$tmp/skew/libexec/skelmorph/skelmorph-mesh"
chmod +x "$tmp/skew/bin/skelmorph-core" "$tmp/skew/libexec/skelmorph/skelmorph-mesh"
"$tmp/skew/bin/skelmorph" tube >"$tmp/stdout" 2>"$tmp/stderr"
[ "$?" -eq 7 ] && [ "$(cat "$tmp/stdout")" = "beside|tube|" ] && pass=$((pass + 1)) ||
  { fail=$((fail + 1)); echo "FAIL launcher took another installation's program: '$(cat "$tmp/stdout")'"; }
# A skelmorph-mesh (or skelmorph-core) that is the launcher itself, as a link
# or a copy, must not start the launcher for ever: a link is skipped (the same file), a copy
# started by the launcher starts only skelmorph-core, one started a third time stops. Each
# run bounded by `timeout` (without the guards it made 230 execve a second).
selfcase() {  # selfcase NAME WANT_RC WANT_STDOUT_OR_STDERR_TEXT SETUP...
  local name="$1" want="$2" text="$3" root="$tmp/self-$1"
  shift 3
  rm -rf "$root" && mkdir -p "$root/bin" "$root/libexec/skelmorph"
  cp "$launcher" "$root/bin/skelmorph"
  printf '#!/bin/sh\nprintf "%%s|" core "$@"\nexit 7\n' >"$root/core"
  chmod +x "$root/core"
  (cd "$root" && eval "$@")
  timeout 10 "$root/bin/skelmorph" tube x.xyz >"$tmp/stdout" 2>"$tmp/stderr"
  local rc=$?
  if [ "$rc" -eq "$want" ] && grep -qF -- "$text" "$tmp/stdout" "$tmp/stderr"; then pass=$((pass + 1)); else
    fail=$((fail + 1)); echo "FAIL launcher-self-$name: exit $rc (expected $want), '$(cat "$tmp/stdout" "$tmp/stderr")' lacks '$text'"; fi
}
selfcase mesh-link 7 "core|tube|x.xyz|" 'ln -s ../../bin/skelmorph libexec/skelmorph/skelmorph-mesh; mv core libexec/skelmorph/skelmorph-core'
selfcase mesh-copy 7 "core|tube|x.xyz|" 'cp bin/skelmorph libexec/skelmorph/skelmorph-mesh; mv core libexec/skelmorph/skelmorph-core'
selfcase core-link 1 "it is this launcher itself" 'ln -s ../../bin/skelmorph libexec/skelmorph/skelmorph-core'
selfcase core-copy 1 "reinstall skelmorph" 'cp bin/skelmorph libexec/skelmorph/skelmorph-core'
selfcase both-copies 1 "reinstall skelmorph" 'cp bin/skelmorph libexec/skelmorph/skelmorph-core; cp bin/skelmorph libexec/skelmorph/skelmorph-mesh; cp bin/skelmorph bin/skelmorph-core'

# The files of both programs are the same bytes (skelmorph-core keeps tube and blend).
core="$(dirname "$launcher")/skelmorph-core"
for ext in obj ply stl; do
  "$core" tube "$data/helix.obj" --radius 0.05 --caps round -o "$tmp/core.$ext" >/dev/null 2>&1
  "$launcher" tube "$data/helix.obj" --radius 0.05 --caps round -o "$tmp/mesh.$ext" >/dev/null 2>&1
  [ -s "$tmp/core.$ext" ] && cmp -s "$tmp/core.$ext" "$tmp/mesh.$ext" && pass=$((pass + 1)) ||
    { fail=$((fail + 1)); echo "FAIL: tube to .$ext differs between skelmorph-core and skelmorph-mesh"; }
done
"$core" blend "$data/arc.xyz" "$data/helix.obj" --t 0.3 --samples 40 -o "$tmp/core.obj" >/dev/null 2>&1
"$launcher" blend "$data/arc.xyz" "$data/helix.obj" --t 0.3 --samples 40 -o "$tmp/mesh.obj" >/dev/null 2>&1
[ -s "$tmp/core.obj" ] && cmp -s "$tmp/core.obj" "$tmp/mesh.obj" && pass=$((pass + 1)) ||
  { fail=$((fail + 1)); echo "FAIL: blend differs between skelmorph-core and skelmorph-mesh"; }
# The real programs: tube and blend load no libopenvdb (the dynamic linker's 40 ms), a
# command with VDB work does; the files and messages are the core's own (output_hashes).
LD_DEBUG=libs "$bin" tube "$data/arc.xyz" --radius 0.1 -o "$tmp/nolib.obj" >/dev/null 2>"$tmp/ld.txt"
[ -s "$tmp/nolib.obj" ] && grep -q "calling init" "$tmp/ld.txt" && ! grep -q "libopenvdb" "$tmp/ld.txt" &&
  pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: tube loaded libopenvdb: $(grep -m1 libopenvdb "$tmp/ld.txt")"; }
LD_DEBUG=libs "$bin" blend "$data/arc.xyz" "$data/arc.xyz" --t 0.5 -o "$tmp/nolib.xyz" >/dev/null 2>"$tmp/ld.txt"
[ -s "$tmp/nolib.xyz" ] && ! grep -q "libopenvdb" "$tmp/ld.txt" && pass=$((pass + 1)) ||
  { fail=$((fail + 1)); echo "FAIL: blend loaded libopenvdb"; }
LD_DEBUG=libs "$bin" convolve "$data/arc.xyz" --radius 0.15 --voxel 0.05 -o "$tmp/lib.vdb" >/dev/null 2>"$tmp/ld.txt"
grep -q "calling init: .*libopenvdb" "$tmp/ld.txt" && pass=$((pass + 1)) ||
  { fail=$((fail + 1)); echo "FAIL: convolve did not load libopenvdb (is LD_DEBUG seen?)"; }
for help in "tube --help" "blend --help" "tube --bogus"; do
  # shellcheck disable=SC2086
  "$(dirname "$launcher")/skelmorph-core" $help >"$tmp/core.out" 2>&1
  # shellcheck disable=SC2086
  "$launcher" $help >"$tmp/mesh.out" 2>&1
  cmp -s "$tmp/core.out" "$tmp/mesh.out" && pass=$((pass + 1)) ||
    { fail=$((fail + 1)); echo "FAIL: 'skelmorph $help' differs from skelmorph-core's"; diff "$tmp/core.out" "$tmp/mesh.out" | head -5; }
done

echo "cli: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
