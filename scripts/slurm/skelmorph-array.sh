#!/usr/bin/env bash
# Render a scene across a SLURM job array: array task I of CHUNKS writes chunk I/CHUNKS of the
# scene's frames (docs/farm.md).
#
#   sbatch --array=0-9 scripts/slurm/skelmorph-array.sh scenes/creature.toml /shared/out 10
#   scripts/slurm/submit.sh scenes/creature.toml /shared/out 10   # the same, then the point caches
#
# Arguments: SCENE OUT_DIR CHUNKS. The frames come from the binary, never from reading the
# scene here: `skelmorph run SCENE --chunk I/CHUNKS` splits the scene's frames into CHUNKS
# contiguous chunks whose union is exactly the frames of a single-machine run, and the files
# are the same bytes. The array must be exactly 0-(CHUNKS-1) with step 1: any other array
# (fewer tasks, 1-based, a step) would leave frames out, and then every task fails (exit 2)
# saying so, before writing anything. CHUNKS=1 may also be a plain (non-array) job.
#
# Environment (sbatch passes the submitter's environment on):
#   SKELMORPH        the binary (default: skelmorph on the PATH); every node must reach it
#   SKELMORPH_MODE   resume (default): keep the files whose records say they were made from
#                    this scene as it is now (--skip-existing), write the missing and stale
#                    ones; render: write every frame anew. A requeued task always resumes:
#                    what its earlier attempt wrote is of this scene and is checked anyway.
# Threads: SLURM_CPUS_PER_TASK (below: 2). Memory: the job's --mem (SLURM_MEM_PER_NODE or
# SLURM_MEM_PER_CPU) bounds the frames in flight, and the binary reads its cgroup's limit.
# The log is appended to on requeue (--open-mode=append); each attempt starts with a line
# naming the task, the attempt and the node.
#SBATCH --job-name=skelmorph
#SBATCH --cpus-per-task=2
#SBATCH --output=skelmorph-%A_%a.log
#SBATCH --open-mode=append
#SBATCH --requeue
set -euo pipefail
me=skelmorph-array
fail() {
  echo "$me: error: $*" >&2
  exit 2
}
[ $# -eq 3 ] || fail "expected SCENE OUT_DIR CHUNKS, got $# argument(s); usage: sbatch --array=0-(CHUNKS-1) $0 SCENE OUT_DIR CHUNKS"
scene=$1 out=$2 chunks=$3
bin=${SKELMORPH:-skelmorph}
mode=${SKELMORPH_MODE:-resume}
case $chunks in '' | *[!0-9]*) fail "CHUNKS '$chunks' is not a whole number" ;; esac
[ "${#chunks}" -le 6 ] || fail "CHUNKS '$chunks' is too large"
chunks=$((10#$chunks))
[ "$chunks" -ge 1 ] || fail "CHUNKS is 0: give the number of array tasks (1 or more) and submit with --array=0-(CHUNKS-1)"
case $mode in resume | render) ;; *) fail "SKELMORPH_MODE '$mode': expected resume or render" ;; esac
want="--array=0-$((chunks - 1))"

if [ -n "${SLURM_ARRAY_JOB_ID:-}" ]; then
  count=${SLURM_ARRAY_TASK_COUNT:-unknown} min=${SLURM_ARRAY_TASK_MIN:-unknown}
  max=${SLURM_ARRAY_TASK_MAX:-unknown} step=${SLURM_ARRAY_TASK_STEP:-1}
  if [ "$count" != "$chunks" ] || [ "$min" != 0 ] || [ "$max" != "$((chunks - 1))" ] || [ "$step" != 1 ]; then
    fail "job array $SLURM_ARRAY_JOB_ID has $count task(s), indices $min-$max step $step, but CHUNKS is $chunks: frames would be left out; submit with $want (or CHUNKS=$count with --array=0-$((count - 1)) if count is a number)"
  fi
  task=${SLURM_ARRAY_TASK_ID:?}
elif [ -n "${SLURM_JOB_ID:-}" ]; then
  [ "$chunks" -eq 1 ] || fail "job $SLURM_JOB_ID is not a job array but CHUNKS is $chunks: submit with $want"
  task=0
else
  [ "$chunks" -eq 1 ] || fail "not run by SLURM and CHUNKS is $chunks: submit with sbatch $want (or run 'skelmorph run SCENE --chunk I/$chunks' by hand)"
  task=0
fi

attempt=$((${SLURM_RESTART_COUNT:-0} + 1))
job=${SLURM_JOB_ID:-none}
[ -z "${SLURM_ARRAY_JOB_ID:-}" ] || job="${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID} ($job)"
echo "$me: task $task of $chunks (chunk $task/$chunks), attempt $attempt, job $job, on $(hostname) at $(date '+%Y-%m-%dT%H:%M:%S%z'), mode $mode"
args=(run "$scene" --out "$out" --chunk "$task/$chunks" --threads "${SLURM_CPUS_PER_TASK:-0}")
if [ "$mode" = resume ] || [ "$attempt" -gt 1 ]; then args+=(--skip-existing); fi
# The job's memory (MiB) when it asked for some: the frames in flight must fit in it even
# where the cluster does not confine jobs to cgroups.
mem=${SLURM_MEM_PER_NODE:-}
if [ -z "$mem" ] && [ -n "${SLURM_MEM_PER_CPU:-}" ]; then mem=$((SLURM_MEM_PER_CPU * ${SLURM_CPUS_PER_TASK:-1})); fi
case $mem in '' | 0 | *[!0-9]*) ;; *) args+=(--memory "$(awk -v m="$mem" 'BEGIN { printf "%.3f", m / 1024 }')") ;; esac
exec "$bin" "${args[@]}"
