#!/usr/bin/env bash
# Render a scene across a SLURM job array: each array task writes one chunk of frames.
#
#   sbatch --array=0-9 scripts/slurm/skelmorph-array.sh scenes/creature.toml /shared/out 10
#
# Arguments: SCENE OUT_DIR CHUNKS. Task i of CHUNKS writes frames FIRST + i*step .. of the
# scene's range; the union of the chunks is exactly the frames of a single-machine run, and
# the files are the same bytes (every write is atomic and output does not depend on the
# thread count). A task that is killed can simply be requeued: --skip-existing keeps the
# frames that were finished.
#SBATCH --job-name=skelmorph
#SBATCH --cpus-per-task=2
#SBATCH --output=skelmorph-%A_%a.log
set -euo pipefail
scene=${1:?scene file}
out=${2:?output folder}
chunks=${3:-${SLURM_ARRAY_TASK_COUNT:-1}}
task=${SLURM_ARRAY_TASK_ID:-0}
bin=${SKELMORPH:-skelmorph}

range=$(sed -n 's/^frames *= *\[ *\([-0-9]*\) *, *\([-0-9]*\) *\].*/\1 \2/p' "$scene")
read -r first last <<<"${range:-1 48}"
total=$((last - first + 1))
size=$(((total + chunks - 1) / chunks))
start=$((first + task * size))
end=$((start + size - 1))
[ "$end" -gt "$last" ] && end=$last
if [ "$start" -gt "$last" ]; then
  echo "task $task: no frames left"
  exit 0
fi
exec "$bin" run "$scene" --out "$out" --frames "$start-$end" --threads "${SLURM_CPUS_PER_TASK:-0}" --skip-existing
