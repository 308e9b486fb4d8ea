#!/usr/bin/env bash
# Checkpoint and resume: a run stopped by SIGINT, and a run killed with SIGKILL after a periodic
# checkpoint, each continued with `talus run --resume DIR`, write the same bytes (timeseries.csv,
# final_state.csv, particles.pvd, the VTK snapshots) as the uninterrupted run, even on another
# thread count; --resume refuses a folder with nothing to continue and a damaged checkpoint.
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
