#!/usr/bin/env bash
# Every scene of scenes/ and the embedded demo, run whole, hashed file by file: refactors must
# keep the outputs byte-identical (issues change them on purpose, and then update the list).
#
#   output_hashes.sh SKELMORPH SCENES_DIR check HASHES   compare with the list (the test)
#   output_hashes.sh SKELMORPH SCENES_DIR write HASHES   write the list anew
#
# A fifth argument sets the run's --threads (2 unless given; 1 on a machine of two cores or
# more also writes each frame's files on the run's writer thread: the same bytes).
set -euo pipefail
bin=$1 scenes=$2 mode=$3 list=$4 threads=${5:-2}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
run() {  # run NAME [SCENE]
  local name=$1
  shift
  "$bin" run "$@" --out "$tmp/$name" --threads "$threads" --quiet
  (cd "$tmp/$name" && sha256sum -- * | sed "s|  |  $name/|")
}
{
  run demo
  for s in "$scenes"/*.toml; do
    run "$(basename "$s" .toml)" "$s"
  done
} | LC_ALL=C sort -k2 >"$tmp/hashes"
if [ "$mode" = write ]; then
  cp "$tmp/hashes" "$list"
  echo "$(wc -l <"$list") files hashed into $list"
  exit 0
fi
if diff -u "$list" "$tmp/hashes" >"$tmp/diff"; then
  echo "all $(wc -l <"$list") output files are byte-identical to $list"
else
  echo "outputs differ from $list (- recorded, + now):"
  grep '^[-+][^-+]' "$tmp/diff" | head -50
  exit 1
fi
