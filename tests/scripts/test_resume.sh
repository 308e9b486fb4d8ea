#!/usr/bin/env bash
# Checkpoint and resume: a run stopped by SIGINT, and a run killed with SIGKILL after a periodic
# checkpoint, each continued with `talus run --resume DIR`, write the same bytes (timeseries.csv,
# final_state.csv, particles.pvd, the VTK snapshots) as the uninterrupted run, even on another
# thread count, and their summary.json sums the timings of both segments; --resume refuses a
# folder with nothing to continue and a damaged checkpoint; a fresh run refuses a folder that
# holds a run (finished, stopped, or killed before its first checkpoint) unless --force, which
# deletes its results; a refused configuration leaves no output folder.
#
# Usage (ctest does this): bash test_resume.sh <talus binary> <source dir>
set -euo pipefail
TALUS=${1:?usage: test_resume.sh <talus binary> <source dir>}
SRC=${2:?usage: test_resume.sh <talus binary> <source dir>}
TMP=$(mktemp -d "${TMPDIR:-/tmp}/talus_resume.XXXXXX")
trap 'rm -rf "$TMP"' EXIT
export OMP_WAIT_POLICY=passive
fail() { echo "FAIL: $*" >&2; exit 1; }
ok() { echo "ok: $*"; }

CFG=$SRC/tests/data/pour.toml
SETS=(--set simulation.steps=6000 --set output.interval=2e-5 --set output.vtk_interval=0.004)

same_outputs() {  # dir_a dir_b what
  for f in timeseries.csv final_state.csv particles.pvd; do
    cmp -s "$1/$f" "$2/$f" || fail "$3: $f differs from the uninterrupted run"
  done
  for f in "$1"/vtk/*.vtp; do
    cmp -s "$f" "$2/vtk/$(basename "$f")" || fail "$3: $(basename "$f") differs"
  done
}

# rows in a CSV, header excluded
rows() { echo $(($(wc -l < "$1") - 1)); }

"$TALUS" -q run "$CFG" --out "$TMP/whole" --threads 2 "${SETS[@]}"
[[ ! -e $TMP/whole/checkpoint.bin ]] || fail "a completed run leaves its checkpoint behind"
total=$(rows "$TMP/whole/timeseries.csv")

# 1. SIGINT part-way: the run checkpoints, says how to continue and exits 130
"$TALUS" run "$CFG" --out "$TMP/int" --threads 2 "${SETS[@]}" 2> "$TMP/int.err" &
pid=$!
while (($(rows "$TMP/int/timeseries.csv" 2>/dev/null || echo 0) < 20)); do sleep 0.05; done
kill -INT $pid
rc=0; wait $pid || rc=$?
[[ $rc == 130 ]] || fail "SIGINT: exit code $rc (expected 130)"
grep -q -- "--resume" "$TMP/int.err" || fail "SIGINT: the message does not say how to continue"
[[ -s $TMP/int/checkpoint.bin ]] || fail "SIGINT: no checkpoint written"
grep -q '"status": "stopped"' "$TMP/int/summary.json" || fail "SIGINT: summary.json does not say stopped"
stopped_rows=$(rows "$TMP/int/timeseries.csv")
((stopped_rows < total)) || fail "SIGINT came too late to test anything ($stopped_rows of $total rows)"
cp "$TMP/int/checkpoint.bin" "$TMP/int.bin"
rc=0; out=$("$TALUS" -q run "$CFG" --out "$TMP/int" "${SETS[@]}" 2>&1) || rc=$?
[[ $rc == 2 ]] || fail "a fresh run into a stopped run's folder: exit $rc (expected 2)"
grep -qF "talus run --resume $TMP/int" <<<"$out" || fail "refusing a stopped run's folder: no resume command: $out"
grep -q -- "--force" <<<"$out" || fail "refusing a stopped run's folder: does not name --force: $out"
cmp -s "$TMP/int/checkpoint.bin" "$TMP/int.bin" || fail "the refused run touched the checkpoint"
"$TALUS" -q run --resume "$TMP/int" --threads 1
same_outputs "$TMP/whole" "$TMP/int" "SIGINT at row $stopped_rows, resumed on 1 thread"
ok "stopped by SIGINT at row $stopped_rows of $total, resumed: identical bytes"

# 2. SIGKILL after periodic checkpoints: rows written after the last checkpoint are dropped and
#    measured again
"$TALUS" -q run "$CFG" --out "$TMP/kill" --threads 2 --checkpoint-every 0.000001 "${SETS[@]}" &
pid=$!
while [[ ! -e $TMP/kill/checkpoint.bin ]] || (($(rows "$TMP/kill/timeseries.csv") < 40)); do sleep 0.05; done
kill -KILL $pid
wait $pid 2>/dev/null || true
killed_rows=$(rows "$TMP/kill/timeseries.csv")
((killed_rows < total)) || fail "SIGKILL came too late to test anything"
"$TALUS" -q run --resume "$TMP/kill" --threads 2
same_outputs "$TMP/whole" "$TMP/kill" "SIGKILL at row $killed_rows"
ok "killed (SIGKILL) at row $killed_rows, resumed from the last periodic checkpoint: identical bytes"

# 3. refusals
rc=0; out=$("$TALUS" -q run --resume "$TMP/whole" 2>&1) || rc=$?
[[ $rc == 2 ]] || fail "--resume of a completed run: exit $rc (expected 2)"
grep -q "no checkpoint.bin" <<<"$out" || fail "--resume of a completed run: unclear message: $out"
rc=0; out=$("$TALUS" -q run "$CFG" --resume "$TMP/whole" 2>&1) || rc=$?
[[ $rc == 2 ]] || fail "--resume with a CONFIG: exit $rc (expected 2)"
"$TALUS" run "$CFG" --out "$TMP/damaged" --threads 2 "${SETS[@]}" 2>/dev/null &
pid=$!
while (($(rows "$TMP/damaged/timeseries.csv" 2>/dev/null || echo 0) < 20)); do sleep 0.05; done
kill -INT $pid; wait $pid || true
head -c 1000 "$TMP/damaged/checkpoint.bin" > "$TMP/cut.bin" && mv "$TMP/cut.bin" "$TMP/damaged/checkpoint.bin"
rc=0; out=$("$TALUS" -q run --resume "$TMP/damaged" 2>&1) || rc=$?
[[ $rc == 2 ]] || fail "truncated checkpoint: exit $rc (expected 2: bad input)"
grep -q "truncated" <<<"$out" || fail "truncated checkpoint: unclear message: $out"
ok "refused: completed run, CONFIG with --resume, truncated checkpoint"

# 4. timings over the segments: wall_time_s, timed_steps, timed_phase_s are the whole run's,
#    segment_* this process's (the lost rows after the SIGKILL's last checkpoint are not counted)
python3 - "$TMP/whole/summary.json" "$TMP/int/summary.json" "$TMP/kill/summary.json" <<'PY' || fail "timings over segments"
import json, sys
whole, *resumed = (json.load(open(p)) for p in sys.argv[1:])
assert whole["segments"] == 1, whole["segments"]
assert whole["timed_steps"] == whole["segment_timed_steps"] == whole["steps"] == 6000
assert whole["wall_time_s"] == whole["segment_wall_time_s"]
for s in resumed:
    assert s["segments"] == 2, s["segments"]
    assert s["timed_steps"] == s["steps"] == 6000, (s["timed_steps"], s["steps"])
    assert 0 < s["segment_timed_steps"] < 6000, s["segment_timed_steps"]
    assert s["wall_time_s"] > s["segment_wall_time_s"] > 0, (s["wall_time_s"], s["segment_wall_time_s"])
    assert s["timed_phase_s"] > s["segment_timed_phase_s"] > 0
    assert abs(s["particle_steps_per_s"] - s["particles"] * 6000 / s["timed_phase_s"]) < 1e-6 * s["particle_steps_per_s"]
PY
ok "summary.json after a resume: wall_time_s, timed_steps, timed_phase_s over both segments, segment_* for the last"

# 5. a fresh run into a folder that holds a run: refused (exit 2) and untouched, or replaced with --force
cp "$TMP/whole/summary.json" "$TMP/whole.json"
rc=0; out=$("$TALUS" -q run "$CFG" --out "$TMP/whole" "${SETS[@]}" 2>&1) || rc=$?
[[ $rc == 2 ]] || fail "a fresh run into a finished run's folder: exit $rc (expected 2)"
grep -q "finished run" <<<"$out" && grep -q -- "--force" <<<"$out" || fail "refusing a finished run's folder: $out"
cmp -s "$TMP/whole/summary.json" "$TMP/whole.json" || fail "the refused run touched summary.json"
rc=0; out=$("$TALUS" -q run --resume "$TMP/whole" --force 2>&1) || rc=$?
[[ $rc == 2 ]] || fail "--resume with --force: exit $rc (expected 2)"
"$TALUS" -q run "$CFG" --out "$TMP/nockp" --threads 2 --checkpoint-every 0 "${SETS[@]}" &
pid=$!
while (($(rows "$TMP/nockp/timeseries.csv" 2>/dev/null || echo 0) < 20)); do sleep 0.05; done
kill -KILL $pid
wait $pid 2>/dev/null || true
rc=0; out=$("$TALUS" -q run "$CFG" --out "$TMP/nockp" "${SETS[@]}" 2>&1) || rc=$?
[[ $rc == 2 ]] || fail "a fresh run into a killed run's folder: exit $rc (expected 2)"
grep -q "no checkpoint" <<<"$out" && grep -q -- "--force" <<<"$out" || fail "refusing a killed run's folder: $out"
echo '{"error": "an older failure"}' > "$TMP/nockp/failure.json"
touch "$TMP/nockp/vtk/particles_999999.vtp" "$TMP/nockp/checkpoint.bin.tmp.999999"
"$TALUS" -q run "$CFG" --out "$TMP/nockp" --force --threads 2 "${SETS[@]}" || fail "--force over a killed run"
same_outputs "$TMP/whole" "$TMP/nockp" "--force over a killed run"
[[ ! -e $TMP/nockp/failure.json && ! -e $TMP/nockp/vtk/particles_999999.vtp && ! -e $TMP/nockp/checkpoint.bin.tmp.999999 ]] ||
  fail "--force kept files of the earlier run: $(ls "$TMP/nockp" "$TMP/nockp/vtk")"
mkdir "$TMP/empty"
"$TALUS" -q run "$CFG" --out "$TMP/empty" --set simulation.steps=20 || fail "a run into an empty folder"
ok "refused without --force: finished, stopped and killed runs' folders (exit 2, untouched); --force replaces a run; an empty folder is used"

# 6. a refused configuration leaves no output folder (the checks of the set-up and of the flume's
#    first stage run before anything is written)
rc=0; out=$("$TALUS" -q run "$CFG" --out "$TMP/bad_plain" --set 'domain.hi=[0.003,0.04,0.06]' \
  --set 'insert.bed.hi=[0.003,0.04,0.02]' --set 'insert.cloud.hi=[0.003,0.04,0.04]' 2>&1) || rc=$?
[[ $rc == 2 ]] && grep -q "periodic length" <<<"$out" || fail "a periodic box too short: exit $rc: $out"
[[ ! -e $TMP/bad_plain ]] || fail "a refused run left $(ls "$TMP/bad_plain")"
rc=0; out=$("$TALUS" -q run --set simulation.time_step=0.01 --out "$TMP/bad_flume" 2>&1) || rc=$?
[[ $rc == 2 ]] && grep -q "time_step = 0.01" <<<"$out" || fail "a flume with too long a time step: exit $rc: $out"
[[ ! -e $TMP/bad_flume ]] || fail "a refused flume run left $(ls "$TMP/bad_flume")"
ok "refused configurations (set-up, flume stage) leave no output folder"
