#!/usr/bin/env bash
# The point caches of a scene rendered by skelmorph-array.sh (NAME.pc2 of every tube, and
# NAME.mdd when the scene asks): a job that depends on the array (docs/farm.md), submitted
# by submit.sh as
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID scripts/slurm/skelmorph-cache.sh SCENE OUT_DIR
#
# afterok: it runs once every task of the array has completed with exit 0, and never when
# one failed (--kill-on-invalid-dep=yes then removes it from the queue). A requeued task
# holds it back until the task completes.
#SBATCH --job-name=skelmorph-cache
#SBATCH --cpus-per-task=1
#SBATCH --output=skelmorph-cache-%j.log
#SBATCH --open-mode=append
#SBATCH --requeue
set -euo pipefail
[ $# -eq 2 ] || { echo "skelmorph-cache: error: expected SCENE OUT_DIR, got $# argument(s)" >&2; exit 2; }
bin=${SKELMORPH:-skelmorph}
echo "skelmorph-cache: attempt $((${SLURM_RESTART_COUNT:-0} + 1)), job ${SLURM_JOB_ID:-none}, on $(hostname) at $(date '+%Y-%m-%dT%H:%M:%S%z')"
exec "$bin" cache "$1" --out "$2"
