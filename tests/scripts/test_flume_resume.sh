#!/usr/bin/env bash
# Checkpoint and resume of a flume run (the reduced case of test_flume.sh): stopped by SIGINT in
# the fill, settle and after_impact stages, killed with SIGKILL in the flow stage after a periodic
# checkpoint, and, from a given settled state, stopped by SIGINT in the tilt stage; each time
# continued with `talus run --resume DIR`, it writes the same bytes as the uninterrupted run
# (timeseries.csv, wall_forces.csv, stations.csv, settled_state.csv, final_state.csv, deadzone_*.csv,
# particles.pvd, walls.pvd, vtk/*.vtp) and the same summary.json but for wall-clock timings.
#
# Usage (ctest does this): bash test_flume_resume.sh <talus binary> <source dir>
set -euo pipefail

TALUS=${1:?usage: test_flume_resume.sh <talus binary> <source dir>}
SRC=${2:?usage: test_flume_resume.sh <talus binary> <source dir>}
TMP=$(mktemp -d "${TMPDIR:-/tmp}/talus_flume_resume.XXXXXX")
trap 'rm -rf "$TMP"' EXIT
export OMP_WAIT_POLICY=passive

# shellcheck source=common.sh
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

# The reduced case of test_flume.sh; no pictures (not compared, and slow).
small=("${FLUME_REDUCED[@]}" --set flume.picture_times=[] --set flume.plots=false)

same_outputs() {  # dir what [uninterrupted run's dir]
  local f whole=${3:-$TMP/whole}
  for f in timeseries.csv wall_forces.csv stations.csv settled_state.csv final_state.csv deadzone_0.300.csv particles.pvd walls.pvd; do
    [[ -e $whole/$f ]] || continue  # settled_state.csv: not when reusing one
    cmp -s "$whole/$f" "$1/$f" || fail "$2: $f differs from the uninterrupted run"
  done
  for f in "$whole"/vtk/*.vtp; do
    cmp -s "$f" "$1/vtk/$(basename "$f")" || fail "$2: vtk/$(basename "$f") differs"
  done
  [[ ! -e $1/checkpoint.bin ]] || fail "$2: the completed run left its checkpoint behind"
  python3 - "$whole/summary.json" "$1/summary.json" <<'PY' || fail "$2: summary.json differs"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
# The timings are totals over the segments: as many steps timed as the uninterrupted run's.
assert b["segments"] >= 2 and a["segments"] == 1, (a.get("segments"), b.get("segments"))
assert b["timed_steps"] == a["timed_steps"], (a["timed_steps"], b["timed_steps"])
# Wall-clock timings and where the files are differ; the rest is the run's.
for s in (a, b):
    for k in ["wall_time_s", "timed_phase_s", "particle_steps_per_s", "timed_steps", "timers_s", "threads",
              "pictures", "settled_state", "segments", "segment_wall_time_s", "segment_timed_phase_s",
              "segment_timed_steps", "segment_particle_steps_per_s"]:
        s.pop(k, None)
assert a == b, [k for k in a if a.get(k) != b.get(k)]
PY
}

rows() { echo $(($(wc -l <"$1") - 1)); }

# Starts `talus run ARGS...` in the background, its stderr (log, stop message) into $1.err; sets pid.
launch() {
  local dir=$1
  shift
  "$TALUS" run "$@" >/dev/null 2>"$dir.err" &
  pid=$!
}
# Waits until the run's timeseries.csv has a row of stage $2.
wait_for_stage() {
  until grep -q "^$2," "$1/timeseries.csv" 2>/dev/null; do
    kill -0 "$pid" 2>/dev/null || fail "the run into $1 ended before stage $2"
    sleep 0.01
  done
}
# SIGINT: checkpoint, summary.json "stopped", exit 130 with the command that continues.
interrupt() {  # dir what
  kill -INT "$pid"
  local rc=0
  wait "$pid" || rc=$?
  [[ $rc == 130 ]] || fail "$2: exit code $rc (expected 130): $(tail -3 "$1.err")"
  grep -q -- "--resume $1" "$1.err" || fail "$2: the message does not say how to continue"
  [[ -s $1/checkpoint.bin ]] || fail "$2: no checkpoint written"
  grep -q '"status": "stopped"' "$1/summary.json" || fail "$2: summary.json does not say stopped"
}

SECONDS=0
"$TALUS" -q run "${small[@]}" --out "$TMP/whole" --threads 2 || fail "uninterrupted run"
[[ ! -e $TMP/whole/checkpoint.bin ]] || fail "a completed flume run leaves its checkpoint behind"
total=$(rows "$TMP/whole/timeseries.csv")
ok "uninterrupted run: $total rows (${SECONDS} s)"

# 1. One run stopped by SIGINT three times: while filling (the fill System), while settling (the
#    resumed run skips the finished fill stage) and after the impact (the flow System built from
#    the run's settled_state.csv, the recorder's impact and peaks, the ledger, the deadzone event
#    done); resumed each time, the last time on another thread count
dir=$TMP/int
launch "$dir" "${small[@]}" --out "$dir" --threads 2
stops=()
for st in fill settle after_impact; do
  wait_for_stage "$dir" $st
  interrupt "$dir" "SIGINT in stage $st"
  n=$(rows "$dir/timeseries.csv")
  ((n < total)) || fail "SIGINT in stage $st came too late ($n of $total rows)"
  if [[ $st != after_impact ]]; then
    grep -q "^tilt," "$dir/timeseries.csv" && fail "SIGINT in stage $st came after the fill phase"
    [[ ! -e $dir/settled_state.csv ]] || fail "SIGINT in stage $st: a settled state already"
  fi
  stops+=("$st at row $n")
  launch "$dir" --resume "$dir" --threads $([[ $st == after_impact ]] && echo 1 || echo 2)
done
wait "$pid" || fail "the last resume: exit $?: $(tail -3 "$dir.err")"
same_outputs "$dir" "SIGINT in ${stops[*]}"
ok "stopped by SIGINT in ${stops[*]} (of $total rows), resumed each time: identical bytes"

# 2. SIGKILL in the flow stage after periodic checkpoints (one at every progress tick): rows
#    written after the last checkpoint are dropped and measured again
dir=$TMP/kill
launch "$dir" "${small[@]}" --out "$dir" --threads 2 --checkpoint-every 0.000001
wait_for_stage "$dir" flow
kill -KILL "$pid"
wait "$pid" 2>/dev/null || true
[[ -s $dir/checkpoint.bin ]] || fail "SIGKILL: no periodic checkpoint"
n=$(rows "$dir/timeseries.csv")
((n < total)) || fail "SIGKILL came too late ($n of $total rows)"
"$TALUS" -q run --resume "$dir" --threads 2 || fail "resume after SIGKILL"
same_outputs "$dir" "SIGKILL at row $n"
ok "killed (SIGKILL) in the flow stage at row $n, resumed from the last periodic checkpoint: identical bytes"

# 3. From a given settled state (no fill phase), SIGINT in the tilt stage
reuse=("${small[@]}" --set "flume.settled_state=\"$TMP/whole/settled_state.csv\"")
"$TALUS" -q run "${reuse[@]}" --out "$TMP/reuse_whole" --threads 2 || fail "uninterrupted run from a settled state"
dir=$TMP/reuse
launch "$dir" "${reuse[@]}" --out "$dir" --threads 2
wait_for_stage "$dir" tilt
interrupt "$dir" "SIGINT in the tilt stage from a settled state"
n=$(rows "$dir/timeseries.csv")
"$TALUS" -q run --resume "$dir" --threads 2 || fail "resume in the tilt stage from a settled state"
same_outputs "$dir" "SIGINT in the tilt stage from a settled state at row $n" "$TMP/reuse_whole"
ok "from a given settled state, stopped by SIGINT in the tilt stage at row $n, resumed: identical bytes"

# 4. a completed flume run has nothing to resume
rc=0
out=$("$TALUS" -q run --resume "$TMP/whole" 2>&1) || rc=$?
[[ $rc == 2 ]] || fail "--resume of a completed flume run: exit $rc (expected 2)"
grep -q 'no checkpoint.bin.*"completed"' <<<"$out" || fail "--resume of a completed flume run: unclear message: $out"
ok "refused: --resume of a completed flume run (${SECONDS} s in all)"
