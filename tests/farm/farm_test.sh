#!/usr/bin/env bash
# The farm scripts against a real SLURM: a one-node cluster on localhost (munged, slurmctld,
# slurmd from Debian's munge and slurm-wlm, in the foreground, started here, their state,
# spool and logs in a temporary folder), then real sbatch job arrays of
# scripts/slurm/skelmorph-array.sh and checks of what they wrote (docs/farm.md):
#
#   1. a scene with an unusual `frames` spelling (dotted key, multi-line array with comments
#      and a trailing comma) in 3 chunks: byte-identical to one local `skelmorph run`, and the
#      point caches of the dependent cache job too;
#   2. arrays that do not match CHUNKS (fewer tasks, 1-based, a step) and CHUNKS=0: every task
#      fails with the message, nothing is written;
#   3. the scene edited and submitted again into the same folder: the affected files are
#      rendered again (they differ from before and match a local run of the edited scene),
#      the others are kept;
#   4. a task killed with SIGKILL mid-run, then requeued: completes exactly, no temporaries,
#      the log holds both attempts.
#
#   tests/farm/farm_test.sh SKELMORPH_BINARY        (as root: slurmd and munged run as root)
#
# `make farm-test` installs slurm-wlm and munge when missing and runs this. Only the daemons
# started here are stopped at the end (by their recorded PIDs).
set -euo pipefail
bin=$(readlink -f "${1:?usage: farm_test.sh SKELMORPH_BINARY}")
export SKELMORPH=$bin  # the tasks' binary (sbatch passes the environment on)
repo=$(cd "$(dirname "$0")/../.." && pwd)
script=$repo/scripts/slurm/skelmorph-array.sh
[ "$(id -u)" = 0 ] || { echo "farm_test: must run as root (slurmd and munged run as root here)" >&2; exit 2; }
for c in munged mungekey slurmctld slurmd sbatch squeue scontrol scancel; do
  command -v "$c" >/dev/null || { echo "farm_test: $c is missing: apt-get install slurm-wlm munge (make farm-test does)" >&2; exit 2; }
done
started=$(date +%s)
tmp=$(mktemp -d /tmp/skelmorph-farm.XXXXXX)
chmod 755 "$tmp"
pids=()
pass=0
fail=0
ok() { pass=$((pass + 1)); echo "ok   $*"; }
bad() { fail=$((fail + 1)); echo "FAIL $*"; }
log() { echo "---- $*"; }

teardown() {
  local rc=$?
  set +e
  if [ -n "${SLURM_CONF:-}" ] && [ -f "$SLURM_CONF" ] && [ "${#pids[@]}" -gt 0 ]; then
    scancel --full --signal=KILL --user=root >/dev/null 2>&1  # only this cluster's jobs
    for _ in $(seq 50); do [ -z "$(squeue -h -t running,completing 2>/dev/null)" ] && break; sleep 0.2; done
  fi
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do kill "${pids[i]}" 2>/dev/null; done
  for p in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2>/dev/null
  done
  if [ "$rc" -ne 0 ] || [ "$fail" -ne 0 ]; then
    for f in "$tmp"/slurm/log/*.log "$tmp"/munge/munged.log; do
      [ -f "$f" ] && { echo "==== tail of $f"; tail -n 25 "$f"; }
    done
  fi
  rm -rf "$tmp"
  echo "farm_test: $pass passed, $fail failed, $(($(date +%s) - started)) s"
  [ "$rc" -eq 0 ] && [ "$fail" -eq 0 ] || exit 1
}
trap teardown EXIT

# ---- the cluster -------------------------------------------------------------------------
free_port() {  # a TCP port nothing listens on
  local p
  for _ in $(seq 100); do
    p=$((20000 + RANDOM % 30000))
    (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null || { echo "$p"; return; }
  done
  echo 26817
}
mkdir -p "$tmp"/munge "$tmp"/slurm/{state,spool,log,run} "$tmp"/work "$tmp"/logs
chmod 700 "$tmp/munge"
mungekey --create --keyfile="$tmp/munge/munge.key" 2>/dev/null ||
  { dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none; }
chmod 400 "$tmp/munge/munge.key"
sock=$tmp/munge/munge.socket
munged --foreground --force --key-file="$tmp/munge/munge.key" --socket="$sock" \
  --pid-file="$tmp/munge/munged.pid" --seed-file="$tmp/munge/munged.seed" \
  --log-file="$tmp/munge/munged.log" >"$tmp/munge/stdout" 2>&1 &
pids+=($!)
for _ in $(seq 50); do [ -S "$sock" ] && break; sleep 0.1; done
[ -S "$sock" ] || { echo "farm_test: munged did not start" >&2; exit 1; }

mem=$(slurmd -C 2>/dev/null | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p')
[ -n "$mem" ] || mem=$(awk '/MemTotal/ { print int($2 / 1024) }' /proc/meminfo)
ctld_port=$(free_port)
slurmd_port=$(free_port)
[ "$slurmd_port" != "$ctld_port" ] || slurmd_port=$((ctld_port + 1))
export SLURM_CONF=$tmp/slurm/slurm.conf
cat >"$SLURM_CONF" <<EOF
# A one-node test cluster (tests/farm/farm_test.sh).
ClusterName=skelmorphfarm
SlurmctldHost=localhost
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$sock
CredType=cred/munge
StateSaveLocation=$tmp/slurm/state
SlurmdSpoolDir=$tmp/slurm/spool
SlurmctldPidFile=$tmp/slurm/run/slurmctld.pid
SlurmdPidFile=$tmp/slurm/run/slurmd.pid
SlurmctldLogFile=$tmp/slurm/log/slurmctld.log
SlurmdLogFile=$tmp/slurm/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SlurmdParameters=config_overrides
ReturnToService=2
MinJobAge=600
KillWait=5
InactiveLimit=0
NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 RealMemory=$mem State=UNKNOWN
PartitionName=farm Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -D -i -f "$SLURM_CONF" >"$tmp/slurm/log/slurmctld.stdout" 2>&1 &
pids+=($!)
slurmd -D -N localhost -f "$SLURM_CONF" >"$tmp/slurm/log/slurmd.stdout" 2>&1 &
pids+=($!)
up=0
for _ in $(seq 150); do
  if sinfo -h -n localhost -o '%t' 2>/dev/null | grep -Eq '^(idle|mix|alloc)'; then up=1; break; fi
  sleep 0.2
done
[ "$up" = 1 ] || { echo "farm_test: the node did not come up: $(sinfo -h -o '%n %t %E' 2>&1)" >&2; exit 1; }
log "cluster up: munged, slurmctld, slurmd (PIDs ${pids[*]}), $(sinfo -h -o '%n %c CPUs %m MiB %t')"

set +e  # from here on a failed check is counted, and the others still run
# ---- helpers -----------------------------------------------------------------------------
submit() {  # submit SBATCH_ARGS... -- SCRIPT_ARGS...: prints the job id
  local a=()
  while [ "$1" != -- ]; do a+=("$1"); shift; done
  shift
  sbatch --parsable --chdir="$tmp/logs" --cpus-per-task=1 "${a[@]}" "$script" "$@" | cut -d';' -f1
}
states() {  # the JobState of every task of a job (array tasks one a line)
  scontrol -o show job "$1" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p'
}
wait_job() {  # wait_job ID [SECONDS]: until every task is finished; prints their states
  local s
  for _ in $(seq $((${2:-120} * 5))); do
    s=$(states "$1")
    if [ -n "$s" ] && ! grep -Eqv '^(COMPLETED|FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|BOOT_FAIL|DEADLINE)$' <<<"$s"; then
      sort <<<"$s" | uniq -c | awk '{ printf "%s%s x%s", (NR > 1 ? ", " : ""), $2, $1 } END { print "" }'
      return 0
    fi
    sleep 0.2
  done
  echo "TIMEOUT: $(tr '\n' ' ' <<<"$s")"
  return 1
}
tempfiles() { find "$1" -name '*.skelmorph-tmp.*' | wc -l; }
same_tree() {  # same_tree A B: the same files (records included), byte for byte
  diff -r "$1" "$2" >/dev/null
}

# A scene whose frame range only a TOML parser reads right: a dotted key, a multi-line array
# with comments and a trailing comma. A tube (point cache) and a small convolution.
write_scene() {  # write_scene FILE RADIUS
  cat >"$1" <<EOF
version = 1
timeline.fps = 24
timeline.frames = [
  3,    # first
  14,   # last
]

[output]
curves = "obj"
meshes = "ply"

[[skeleton]]
name = "arm"
samples = 30
  [[skeleton.key]]
  frame = 3
  line = { from = [0, 0, 0], to = [0, 0, 3] }
  [[skeleton.key]]
  frame = 14
  spiral = { r0 = 1.0, r1 = 0.3, height = 1.0, turns = 1.5 }

[[tube]]
name = "arm_tube"
skeleton = "arm"
radius = $2
sides = 8

[[convolution]]
name = "arm_blob"
skeletons = ["arm"]
radius = 0.15
voxel = 0.08
EOF
}
have_cache=0
"$bin" cache --help >/dev/null 2>&1 && have_cache=1
[ "$have_cache" = 1 ] || log "skelmorph has no cache command: the cache job is not tested"

# ---- 1. three chunks == one run ----------------------------------------------------------
log "1. a scene in 3 chunks against one local run"
scene=$tmp/work/arm.toml
write_scene "$scene" 0.1
"$bin" run "$scene" --out "$tmp/local1" --quiet
# Through submit.sh: the array it derives from CHUNKS, then the cache job (afterok).
ids=$("$repo/scripts/slurm/submit.sh" "$scene" "$tmp/farm" 3 --chdir="$tmp/logs" --cpus-per-task=1)
array=$(sed -n 's/^array //p' <<<"$ids")
cache=$(sed -n 's/^cache //p' <<<"$ids")
[ -n "$array" ] && ok "submit.sh queued array $array and cache job ${cache:-none}" || bad "submit.sh printed '$ids'"
[ "$have_cache" = 0 ] || [ -n "$cache" ] || bad "submit.sh queued no cache job though skelmorph has the command"
st=$(wait_job "$array")
[ "$st" = "COMPLETED x3" ] && ok "3-chunk array: $st" || bad "3-chunk array: $st"
if [ -n "$cache" ]; then
  st=$(wait_job "$cache")
  [ "$st" = "COMPLETED x1" ] && ok "cache job after the array (afterok): $st" || bad "cache job: $st"
fi
n=$(find "$tmp/farm" -maxdepth 1 -name 'arm.*.obj' | wc -l)
[ "$n" = 12 ] && ok "frames 3-14 written (12 curve files)" || bad "$n curve files, expected 12"
if [ -n "$cache" ]; then
  same_tree "$tmp/farm" "$tmp/local1" && ok "farm output (frames, records, point cache) byte-identical to one run" ||
    bad "farm output differs from one run: $(diff -rq "$tmp/farm" "$tmp/local1" | head -5)"
else
  diff -r -x '*.pc2' -x '*.mdd' -x '*.pc2.record' -x '*.mdd.record' "$tmp/farm" "$tmp/local1" >/dev/null && ok "farm frames byte-identical to one run" ||
    bad "farm output differs from one run: $(diff -rq "$tmp/farm" "$tmp/local1" | head -5)"
fi
grep -h 'chunk 0/3: frames 3-6\|chunk 1/3: frames 7-10\|chunk 2/3: frames 11-14' "$tmp"/logs/skelmorph-"$array"_*.log | wc -l | grep -qx 3 &&
  ok "the chunks are 3-6, 7-10, 11-14 (logs)" || bad "chunk ranges: $(grep -h 'chunk' "$tmp"/logs/skelmorph-"$array"_*.log)"

# ---- 2. arrays that do not match CHUNKS --------------------------------------------------
log "2. arrays that would leave frames out"
mismatch() {  # mismatch NAME ARRAY CHUNKS TEXT
  local out=$tmp/mismatch-$1 id st
  id=$(submit --array="$2" -- "$scene" "$out" "$3")
  st=$(wait_job "$id")
  if grep -Eq '^FAILED x[0-9]+$' <<<"$st" && ! grep -q COMPLETED <<<"$st"; then ok "$1 (--array=$2, CHUNKS=$3): every task $st"
  else bad "$1 (--array=$2, CHUNKS=$3): $st"; fi
  local logs=("$tmp"/logs/skelmorph-"$id"_*.log)
  if [ "$(grep -l -F -- "$4" "${logs[@]}" | wc -l)" = "${#logs[@]}" ]; then ok "$1: every task's log says '$4'"
  else bad "$1: a log lacks '$4': $(cat "${logs[@]}" | head -3)"; fi
  [ ! -e "$out" ] && ok "$1: nothing written" || bad "$1: $out was written"
  scontrol -o show job "$id" | grep -q 'ExitCode=2:0' && ok "$1: exit code 2" || bad "$1: exit $(scontrol -o show job "$id" | sed -n 's/.*ExitCode=\([0-9:]*\).*/\1/p' | head -1)"
}
mismatch "fewer tasks" 0-1 3 "has 2 task(s), indices 0-1 step 1, but CHUNKS is 3"
mismatch "1-based" 1-3 3 "indices 1-3 step 1, but CHUNKS is 3"
mismatch "a step" 0-4:2 3 "step 2, but CHUNKS is 3"
mismatch "CHUNKS=0" 0-2 0 "CHUNKS is 0"

# ---- 3. the scene edited, submitted again: the affected files are rendered again ----------
log "3. resubmission after an edit"
cp -a "$tmp/farm" "$tmp/before"
write_scene "$scene" 0.2  # a thicker tube: the tube meshes and the point cache change
"$bin" run "$scene" --out "$tmp/local2" --quiet
array=$(submit --array=0-2 -- "$scene" "$tmp/farm" 3)
st=$(wait_job "$array")
[ "$st" = "COMPLETED x3" ] && ok "resubmitted array: $st" || bad "resubmitted array: $st"
changed=0
for f in "$tmp"/farm/arm_tube.*.ply; do cmp -s "$f" "$tmp/before/$(basename "$f")" || changed=$((changed + 1)); done
[ "$changed" = 12 ] && ok "all 12 tube frames rendered again (they differ from before)" || bad "$changed of 12 tube frames changed"
kept=0
for f in "$tmp"/farm/arm.*.obj "$tmp"/farm/arm_blob.*; do
  [ "$(stat -c %Y.%s "$f")" = "$(stat -c %Y.%s "$tmp/before/$(basename "$f")")" ] && cmp -s "$f" "$tmp/before/$(basename "$f")" && kept=$((kept + 1))
done
[ "$kept" = 36 ] && ok "curves and convolution files not affected by the edit were kept (36, untouched)" || bad "$kept of 36 unaffected files kept"
grep -h "stale" "$tmp"/logs/skelmorph-"$array"_*.log | grep -q "were stale" && ok "the logs say files were stale" || bad "no log says 'stale'"
if [ "$have_cache" = 1 ]; then
  "$bin" cache "$scene" --out "$tmp/farm" --quiet  # what the dependent job does (tested in 1)
  same_tree "$tmp/farm" "$tmp/local2" && ok "resubmitted output byte-identical to a local run of the edited scene" ||
    bad "resubmitted output differs: $(diff -rq "$tmp/farm" "$tmp/local2" | head -5)"
else
  diff -r -x '*.pc2' -x '*.mdd' -x '*.pc2.record' -x '*.mdd.record' "$tmp/farm" "$tmp/local2" >/dev/null && ok "resubmitted frames byte-identical to a local run of the edited scene" ||
    bad "resubmitted output differs: $(diff -rq "$tmp/farm" "$tmp/local2" | head -5)"
fi
touch -d '2001-01-01 00:00' "$tmp"/farm/arm.*.obj
id=$(SKELMORPH_MODE=render submit --array=0-2 -- "$scene" "$tmp/farm" 3)  # sbatch passes the environment on
st=$(wait_job "$id")
[ "$st" = "COMPLETED x3" ] && ok "SKELMORPH_MODE=render array: $st" || bad "SKELMORPH_MODE=render array: $st"
n=$(find "$tmp/farm" -maxdepth 1 -name 'arm.*.obj' -newermt '2002-01-01' | wc -l)
[ "$n" = 12 ] && ok "SKELMORPH_MODE=render wrote every curve again (12)" || bad "render mode rewrote $n of 12 curves"
diff -r -x '*.pc2' -x '*.mdd' -x '*.pc2.record' -x '*.mdd.record' "$tmp/farm" "$tmp/local2" >/dev/null && ok "render-mode output byte-identical to the local run" ||
  bad "render-mode output differs: $(diff -rq "$tmp/farm" "$tmp/local2" | head -5)"

# ---- 4. a task killed mid-run and requeued -----------------------------------------------
log "4. a task killed with SIGKILL mid-run, then requeued"
slow=$tmp/work/slow.toml
cat >"$slow" <<'EOF'
version = 1
[timeline]
frames = [1, 24]
[[skeleton]]
name = "s"
samples = 40
  [[skeleton.key]]
  frame = 1
  line = { from = [0, 0, 0], to = [0, 0, 4] }
  [[skeleton.key]]
  frame = 24
  helix = { radius = 1.0, pitch = 0.8, turns = 2 }
[[tube]]
name = "s_tube"
skeleton = "s"
radius = 0.1
[[convolution]]
name = "s_blob"
skeletons = ["s"]
radius = 0.2
voxel = 0.02
EOF
t0=$(date +%s.%N)
"$bin" run "$slow" --out "$tmp/local3" --frames 1-12 --threads 1 --quiet
log "a local run of the 12 frames of chunk 0 takes $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }') s"
"$bin" run "$slow" --out "$tmp/local3" --quiet
array=$(submit --array=0-1 -- "$slow" "$tmp/slow" 2)
task=${array}_0
killed=0
for _ in $(seq 600); do
  n=$(find "$tmp/slow" -maxdepth 1 -name 's_blob.00[01][0-9].vdb' 2>/dev/null | wc -l)
  if [ "$n" -ge 2 ] && [ "$(states "$task")" = RUNNING ]; then
    scancel --batch --signal=KILL "$task" && killed=1
    break
  fi
  sleep 0.1
done
[ "$killed" = 1 ] && ok "task 0 killed with SIGKILL after $n of its frames" || bad "task 0 never ran long enough to be killed ($(states "$task"))"
for _ in $(seq 300); do grep -Eq '^(FAILED|CANCELLED|COMPLETED)$' <<<"$(states "$task")" && break; sleep 0.2; done
st0=$(states "$task")
[ "$st0" = FAILED ] || [ "$st0" = CANCELLED ] && ok "the killed task ended $st0" || bad "the killed task is $st0"
done0=$(find "$tmp/slow" -maxdepth 1 -name 's_blob.00*.vdb' | wc -l)
log "before the requeue: $done0 VDB frames, $(tempfiles "$tmp/slow") temporaries"
scontrol requeue "$task"
for _ in $(seq 300); do [ "$(states "$task")" != "$st0" ] && break; sleep 0.2; done
scontrol update jobid="$task" starttime=now >/dev/null 2>&1 || true  # requeued jobs may wait a little
st=$(wait_job "$array" 240)
[ "$st" = "COMPLETED x2" ] && ok "after the requeue, both tasks: $st" || bad "after the requeue: $st"
[ "$(tempfiles "$tmp/slow")" = 0 ] && ok "no temporaries left" || bad "$(tempfiles "$tmp/slow") temporaries left"
diff -r -x '*.pc2' -x '*.mdd' -x '*.pc2.record' -x '*.mdd.record' "$tmp/slow" "$tmp/local3" >/dev/null && ok "requeued output byte-identical to one run" ||
  bad "requeued output differs: $(diff -rq -x '*.pc2' "$tmp/slow" "$tmp/local3" | head -5)"
tlog=$tmp/logs/skelmorph-${array}_0.log
grep -c 'attempt' "$tlog" | grep -qx 2 && grep -q 'attempt 2' "$tlog" && ok "the log holds both attempts (appended on requeue)" ||
  bad "the log of task 0: $(grep attempt "$tlog")"
grep -q "kept" "$tlog" && grep -Eq '[1-9][0-9]* kept' "$tlog" && ok "the requeued task kept the frames done before: $(grep -o '[0-9]* files written.*kept' "$tlog" | tail -1)" ||
  bad "the requeued task kept nothing: $(tail -2 "$tlog")"
