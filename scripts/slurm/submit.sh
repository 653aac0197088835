#!/usr/bin/env bash
# Submits a scene to SLURM (docs/farm.md): the job array of CHUNKS tasks, always with the
# array CHUNKS asks for, then the point-cache assembly as a job that depends on the whole
# array (afterok). Prints the job ids, one `NAME ID` a line.
#
#   scripts/slurm/submit.sh SCENE OUT_DIR CHUNKS [SBATCH OPTIONS...]
#   SKELMORPH=/opt/skelmorph/bin/skelmorph scripts/slurm/submit.sh scenes/creature.toml /shared/out 10 --partition=render
#
# The sbatch options go to both jobs (partition, account, --mem, --chdir, ...). The cache
# job is left out when `skelmorph cache --help` fails (a build without the cache command)
# or the scene has no tube, saying so.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
fail() {
  echo "submit: error: $*" >&2
  exit 2
}
[ $# -ge 3 ] || fail "usage: $0 SCENE OUT_DIR CHUNKS [SBATCH OPTIONS...]"
scene=$1 out=$2 chunks=$3
shift 3
bin=${SKELMORPH:-skelmorph}
case $chunks in '' | *[!0-9]*) fail "CHUNKS '$chunks' is not a whole number" ;; esac
[ "$chunks" -ge 1 ] || fail "CHUNKS is 0: give 1 or more"
# Refuse a bad scene or CHUNKS here, before anything is queued (the binary reads the scene).
json=$("$bin" check "$scene" --json) || fail "$scene is not a valid scene (skelmorph check $scene)"
frames=$(sed -n 's/^  "frames": \([0-9][0-9]*\),$/\1/p' <<<"$json")
[ -n "$frames" ] || fail "skelmorph check --json printed no frame count"
[ "$chunks" -le "$frames" ] || fail "CHUNKS is $chunks but $scene has $frames frame(s)"
array=$(sbatch --parsable --array="0-$((chunks - 1))" "$@" "$here/skelmorph-array.sh" "$scene" "$out" "$chunks")
array=${array%%;*}
echo "array $array"
if ! "$bin" cache --help >/dev/null 2>&1; then
  echo "submit: $bin has no cache command: no point-cache job" >&2
elif ! grep -q '"kind": "tube"' <<<"$json"; then
  echo "submit: $scene has no tube: no point-cache job" >&2
else
  cache=$(sbatch --parsable --dependency="afterok:$array" --kill-on-invalid-dep=yes "$@" \
    "$here/skelmorph-cache.sh" "$scene" "$out")
  echo "cache ${cache%%;*}"
fi
