#!/usr/bin/env bash
# `vplpool farm` end to end on a real Slurm cluster (issue 14): a frame-chunked
# render submitted as a job array must come out the same as the sequential
# render of the same config, byte for byte, in one config and in a batch, and
# a task that did not run, or a chunk that lost a frame, must be redone alone.
#   tests/farm/slurm_farm_test.sh VPLPOOL_BINARY
# Exit 0 passed, 1 failed (the message names the check and the files), 77
# skipped: only when not root or when munged, slurmctld or slurmd are not
# installed (./vplpool deps test installs them). The cluster
# (tests/farm/slurm_cluster.sh) and every file live in one temp folder, removed
# on any exit; VPLPOOL_FARM_KEEP=1 keeps it for a look.
#
# The renders are pooled 64x64 frames of the generated relic room under a spot
# light that moves every frame: the VPL pool changes from frame to frame, so a
# chunk that started from an empty pool instead of the sequence's own cannot
# match (pooled frames depend on every frame before them).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"

say() { echo "slurm_farm_test: $*" >&2; }
[[ $# -eq 1 && -x "$1" ]] || { say "usage: $0 VPLPOOL_BINARY (an executable; got '${1:-}')"; exit 2; }
bin="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"

if [[ $(id -u) -ne 0 ]]; then
  echo "slurm_farm_test: skipped: needs root (the test's cluster runs slurmctld and slurmd as SlurmUser root)"
  exit 77
fi
missing=()
for b in munged mungekey slurmctld slurmd sbatch squeue sinfo scontrol; do
  command -v "$b" >/dev/null || missing+=("$b")
done
if ((${#missing[@]})); then
  echo "slurm_farm_test: skipped: not installed: ${missing[*]} (./vplpool deps test installs Slurm and munge)"
  exit 77
fi

# An outer Slurm job's variables (CI itself may run in one) must not steer this cluster's jobs.
while read -r v; do unset "$v"; done < <(compgen -e SLURM_ || true)

work="$(mktemp -d "${TMPDIR:-/tmp}/vplpool-farm.XXXXXX")"
chmod 0711 "$work"  # munged wants every folder above its socket enterable by all
watchdog=
cleanup() {
  local rc=$?
  trap - EXIT INT TERM
  [[ -z "$watchdog" ]] || kill -TERM "$watchdog" 2>/dev/null || true
  if [[ -f "$work/cluster/slurm.conf" ]]; then
    "$here/slurm_cluster.sh" stop "$work/cluster" || { say "stopping the cluster in $work/cluster failed"; rc=1; }
  fi
  if [[ "${VPLPOOL_FARM_KEEP:-0}" == 1 ]]; then
    say "kept $work"
  else
    rm -rf "$work"
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# On a failure: what Slurm and the jobs said, then the reason.
fail() {
  local f
  for f in "$work"/cluster/log/slurmctld.log "$work"/cluster/log/slurmd.log; do
    [[ -s "$f" ]] && { say "---- $f (last 20 lines) ----"; tail -n 20 "$f" >&2; }
  done
  while IFS= read -r f; do
    say "---- $f (last 20 lines) ----"
    tail -n 20 "$f" >&2
  done < <(find "$work" -path "$work/cluster" -prune -o \( -name '*.out' -o -path '*/logs/*.log' \) -type f -size +0 -print 2>/dev/null | sort)
  say "FAILED: $*"
  exit 1
}

# run LOG COMMAND...: runs it with its output in LOG; a failure shows the output.
run() {
  local log=$1
  shift
  "$@" >"$log" 2>&1 || { local rc=$?; cat "$log" >&2; fail "exit $rc from: $* (in $work)"; }
}

# kill_tree PID SKIP: SIGTERM to every process below PID, except SKIP and those below it.
# /proc, not ps: a minbase root has no procps.
kill_tree() {
  local f st pid ppid
  for f in /proc/[0-9]*/stat; do
    st=$(cat "$f" 2>/dev/null) || continue
    pid=${f#/proc/}
    pid=${pid%/stat}
    st=${st##*) }  # the fields after "(comm)", which may hold spaces
    read -r _ ppid _ <<<"$st"
    if [[ "$ppid" == "$1" && "$pid" != "$2" ]]; then
      kill_tree "$pid" "$2"
      kill -TERM "$pid" 2>/dev/null || true
    fi
  done
}

# ctest ends a test past its TIMEOUT (300 s) with SIGKILL, which runs no trap, and the
# daemons, detached, would outlive it. Before that the test stops its cluster, ends what
# it is running (sbatch --wait keeps retrying a controller that is gone) and itself, so
# the EXIT trap removes the folder.
deadline_s=${VPLPOOL_FARM_DEADLINE:-270}
(
  trap 'kill "$sleeper" 2>/dev/null; exit 0' TERM
  sleep "$deadline_s" >/dev/null 2>&1 &
  sleeper=$!
  wait "$sleeper" || exit 0
  say "FAILED: still running after $deadline_s s; stopping the cluster and the test"
  "$here/slurm_cluster.sh" stop "$work/cluster" >/dev/null 2>&1 || true
  kill -TERM $$
  kill_tree $$ "$BASHPID"
) &
watchdog=$!

# The cluster's daemons need none of the suite's preloads (.ci/sanitize preloads
# Mesa's driver); the jobs still get them, sbatch passes the caller's environment.
mkdir "$work/cluster"
env_line=$(env -u LD_PRELOAD "$here/slurm_cluster.sh" start "$work/cluster") ||
  fail "the Slurm cluster did not start in $work/cluster"
eval "$env_line"
cd "$work"  # sbatch writes the jobs' slurm-*.out here unless a script says otherwise

# A config (CONFIG FOLDER X0 X1): the spot sweeps from x=X0 to x=X1 over frames 0-9.
write_config() {
  cat >"$1" <<EOF
scene: generated:relic_room
camera:
  position: [0, 1.4, 1.8]
  target: [0, 0.85, 0]
  fov_deg: 55
gltf_lights: false
lights:
  - name: spot
    type: spot
    target: [0, 1.05, 0]
    intensity: 30
    outer_cone_deg: 40
    path:
      keys:
        - {time: 0, position: [$3, 2.4, 1.2]}
        - {time: 1, position: [$4, 2.4, 1.2]}
frames: {start: 0, end: 9, fps: 9}
resolution: [64, 64]
render: {mode: pooled, vpls: 64, unpooled_vpls: 16, shadow_map_size: 256}
output:
  folder: $2
  exr: true
EOF
}

frames_in() { find "$1" -maxdepth 1 -type f -name 'frame_*' -printf '%f\n' | sort; }

# stats.csv without the columns that time the run (frame_ms, ms_*) or say how a
# frame was computed (passes_run, passes_reused: a chunk replays, a sequence reuses).
stats_core() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) keep[i] = !($i == "frame_ms" || $i == "passes_run" || $i == "passes_reused" || $i ~ /^ms_/) }
           { line = ""; sep = ""; for (i = 1; i <= NF; i++) if (keep[i]) { line = line sep $i; sep = "," } print line }' "$1"
}

# same_render SEQ FARM: FARM (merged) holds exactly SEQ's frames, byte for byte, and the same statistics.
same_render() {
  local seq=$1 farm=$2 f
  [[ "$(frames_in "$seq")" == "$(frames_in "$farm")" ]] ||
    fail "$farm holds other frame files than the sequential $seq: $(diff <(frames_in "$seq") <(frames_in "$farm") | grep '^[<>]' | tr '\n' ' ')"
  while IFS= read -r f; do
    cmp -s "$seq/$f" "$farm/$f" || fail "$farm/$f differs from the sequential render's $seq/$f"
  done < <(frames_in "$seq")
  for f in stats.csv stats.jsonl run.json report.html contact_sheet.png; do
    [[ -s "$farm/$f" ]] || fail "the merge wrote no $farm/$f"
  done
  diff <(stats_core "$seq/stats.csv") <(stats_core "$farm/stats.csv") >"$work/stats.diff" ||
    { cat "$work/stats.diff" >&2; fail "$farm/stats.csv differs from $seq/stats.csv in the columns that do not time the run"; }
  # One line per frame, in the sequence's order: the "frame" of each line is the CSV's frame column.
  if ! diff <(sed -n 's/^{"frame":\([0-9]*\),.*/\1/p' "$farm/stats.jsonl") <(tail -n +2 "$seq/stats.csv" | cut -d, -f1) >/dev/null ||
     [[ "$(wc -l <"$farm/stats.jsonl")" -ne "$(($(wc -l <"$seq/stats.csv") - 1))" ]]; then
    fail "$farm/stats.jsonl is not one line per frame of $seq/stats.csv, in order (its frames: $(sed -n 's/^{"frame":\([0-9]*\),.*/\1/p' "$farm/stats.jsonl" | tr '\n' ' '))"
  fi
}

# The array tasks the controller knows ("ARRAYJOBID TASKID"); finished jobs stay
# listed for MinJobAge (300 s here), longer than this test.
array_tasks() { squeue -h --states=all -r -o '%F %K' | awk '$2 != "N/A"' | sort -u; }
# expect_one_array BEFORE N WHAT: exactly one array job appeared since BEFORE, with N tasks.
expect_one_array() {
  local new
  new=$(comm -13 <(echo "$1") <(array_tasks))
  [[ "$(awk '{ print $1 }' <<<"$new" | sort -u | grep -c .)" -eq 1 && "$(grep -c . <<<"$new")" -eq "$2" ]] ||
    fail "$3: expected one job array of $2 tasks, the controller lists: $(tr '\n' ';' <<<"$new")"
}

# sbatch_wait WHAT SBATCH-ARGS...: submits, waits until every task of the job has ended
# and fails, naming WHAT, unless every one COMPLETED. Not sbatch --wait: it polls ever
# more slowly (it returned 10 or 42 s after submitting jobs that had ended within 10 s);
# this looks every 0.5 s.
sbatch_wait() {
  local what=$1 jid states
  shift
  jid=$(sbatch --parsable "$@" 2>"$work/sbatch.err") || { cat "$work/sbatch.err" >&2; fail "$what: sbatch $* refused the job"; }
  jid=${jid%%;*}
  while squeue -h -j "$jid" -t PD,CF,R,CG,S -o %i 2>/dev/null | grep -q .; do sleep 0.5; done
  states=$(squeue -h -j "$jid" -t all -r -o '%i %T' | sort)
  if [[ -z "$states" ]] || grep -vq ' COMPLETED$' <<<"$states"; then
    fail "$what: not every task of job $jid completed: $(tr '\n' ';' <<<"$states")"
  fi
}

start=$SECONDS

# 1. One config, chunks of 3 frames: 4 tasks (0-2, 3-5, 6-8 and a short last chunk 9).
write_config "$work/farm.yaml" out/farm -1.4 1.4
run "$work/seq.log" "$bin" render "$work/farm.yaml" --out "$work/seq"
[[ "$(frames_in "$work/seq" | grep -c '\.png$')" -eq 10 ]] || fail "the sequential render wrote $(frames_in "$work/seq" | grep -c '\.png$') PNG frames into $work/seq, not 10"
# The light must move the frames, or the comparisons below would prove little.
! cmp -s "$work/seq/frame_0000.png" "$work/seq/frame_0009.png" || fail "frames 0 and 9 of $work/seq are identical: the light does not move"
before=$(array_tasks)
run "$work/farm1.log" "$bin" farm slurm "$work/farm.yaml" --chunk 3 --job-dir "$work/job1" --out "$work/farm1" --wait
expect_one_array "$before" 4 "farm slurm farm.yaml --chunk 3"
same_render "$work/seq" "$work/farm1"
say "one config in 4 chunks: the merged frames and statistics equal the sequential render's ($((SECONDS - start)) s so far)"

# 2. A batch of two configs (other light paths, each its own output folder) as one array of 3 + 3 tasks.
write_config "$work/b1.yaml" out/b1 1.4 -1.4
write_config "$work/b2.yaml" out/b2 -0.5 0.8
run "$work/seq_b1.log" "$bin" render "$work/b1.yaml" --out "$work/seq_b1"
run "$work/seq_b2.log" "$bin" render "$work/b2.yaml" --out "$work/seq_b2"
# Different frames, so that a merge that swapped the configs' chunks fails.
! cmp -s "$work/seq_b1/frame_0005.png" "$work/seq_b2/frame_0005.png" || fail "b1.yaml and b2.yaml render the same frame 5"
before=$(array_tasks)
run "$work/farm2.log" "$bin" farm slurm "$work/b1.yaml" "$work/b2.yaml" --chunk 4 --job-dir "$work/job2" --wait
expect_one_array "$before" 6 "farm slurm b1.yaml b2.yaml --chunk 4"
same_render "$work/seq_b1" "$work/out/b1"
same_render "$work/seq_b2" "$work/out/b2"
say "a batch of two configs in one array: both merged equal their sequential renders ($((SECONDS - start)) s so far)"

# 3. A failed task resubmitted alone: the job prepared (written, not submitted), its
# array run without task 2; merge must refuse and name it, then task 2 submitted
# alone makes it whole.
before=$(array_tasks)
run "$work/farm3.log" "$bin" farm prepare "$work/farm.yaml" --chunk 3 --job-dir "$work/job3" --out "$work/farm3"
[[ -f "$work/job3/task.sh" && -f "$work/job3/tasks.json" && -f "$work/job3/merge.sh" ]] ||
  fail "farm prepare did not write task.sh, tasks.json and merge.sh into $work/job3"
[[ "$(array_tasks)" == "$before" ]] || fail "farm prepare submitted a job array"
sbatch_wait "tasks 0, 1 and 3 of job3" --array=0,1,3 "$work/job3/task.sh"
if "$bin" farm merge "$work/job3" >"$work/merge3_incomplete.log" 2>&1; then
  fail "farm merge $work/job3 succeeded with task 2 never run"
fi
# docs/farm.md: the refusal names the resubmission, `sbatch --array=LIST .../task.sh`.
grep -qF -- "--array=2 $work/job3/task.sh" "$work/merge3_incomplete.log" ||
  { cat "$work/merge3_incomplete.log" >&2; fail "farm merge's refusal does not say to resubmit task 2 (sbatch --array=2 $work/job3/task.sh)"; }
sbatch_wait "task 2 of job3, resubmitted" --array=2 "$work/job3/task.sh"
run "$work/merge3.log" "$bin" farm merge "$work/job3"
same_render "$work/seq" "$work/farm3"
say "a task never run, resubmitted alone: the merge equals the sequential render ($((SECONDS - start)) s so far)"

# 4. A chunk that lost a frame after its task finished (its run.json says complete): merge
# must see it, name task 1 (frames 3-5) and move nothing; rerunning task 1 in place
# finishes what is missing.
run "$work/farm4.log" "$bin" farm prepare "$work/farm.yaml" --chunk 3 --job-dir "$work/job4" --out "$work/farm4"
sbatch_wait "every task of job4" "$work/job4/task.sh"
lost=$(find "$work/farm4/chunks" -type f -name frame_0004.png 2>/dev/null | head -n 1 || true)
[[ -n "$lost" ]] || fail "task 1 of job4 wrote no frame_0004.png under $work/farm4/chunks"
rm -f "$lost"
if "$bin" farm merge "$work/job4" >"$work/merge4_incomplete.log" 2>&1; then
  fail "farm merge $work/job4 succeeded with $lost removed"
fi
grep -qF -- "--array=1 $work/job4/task.sh" "$work/merge4_incomplete.log" ||
  { cat "$work/merge4_incomplete.log" >&2; fail "farm merge's refusal does not say to resubmit task 1, whose chunk lost $lost"; }
[[ -z "$(frames_in "$work/farm4")" ]] ||
  fail "farm merge refused job4 but moved frames into $work/farm4 already: $(frames_in "$work/farm4" | tr '\n' ' ')"
run "$work/task4_1.log" "$bin" farm task "$work/job4" 1
[[ -f "$lost" ]] || fail "farm task $work/job4 1 did not write the lost $lost again"
run "$work/merge4.log" "$bin" farm merge "$work/job4"
same_render "$work/seq" "$work/farm4"
say "a chunk that lost a frame, its task rerun in place: the merge equals the sequential render ($((SECONDS - start)) s in all)"
