#!/usr/bin/env bash
# `talus sweep`: cases run two at a time, a failing case is marked failed with its error while the
# rest go on, a second sweep skips what is done, and after a kill -9 of the sweep mid-way the same
# command finishes the study with every case's results identical to a run of that case alone; a
# case killed from outside is stopped, not failed, and the next sweep runs it; bad study files are
# refused before anything runs.
#
# Usage (ctest does this): bash test_sweep.sh <talus binary> <source dir>
set -euo pipefail
TALUS=${1:?usage: test_sweep.sh <talus binary> <source dir>}
SRC=${2:?usage: test_sweep.sh <talus binary> <source dir>}
TMP=$(mktemp -d "${TMPDIR:-/tmp}/talus_sweep.XXXXXX")
trap 'rm -rf "$TMP"' EXIT
export OMP_WAIT_POLICY=passive
fail() { echo "FAIL: $*" >&2; exit 1; }
ok() { echo "ok: $*"; }

cat > "$TMP/study.toml" <<TOML
[study]
name = "tiny"
base = "$SRC/tests/data/pour.toml"
jobs = 2
[study.set]
"simulation.steps" = 2500
[[case]]
name = "runaway"
set = { "simulation.max_velocity" = 0.5 }
[grid]
"simulation.seed" = [1, 2, 3]
TOML

rc=0; "$TALUS" sweep "$TMP/study.toml" --out "$TMP/out" > "$TMP/log1" 2>&1 || rc=$?
[[ $rc == 1 ]] || fail "a sweep with a failing case: exit $rc (expected 1)"$'\n'"$(cat "$TMP/log1")"
for c in seed=1 seed=2 seed=3; do
  grep -q '"status": "completed"' "$TMP/out/cases/$c/summary.json" || fail "case $c did not complete"
done
grep -q "runaway velocity" "$TMP/out/cases/runaway/failed.json" || fail "failed.json does not give the error"
grep -Eq "runaway +failed" "$TMP/log1" || fail "the status table does not show the failed case"
ok "3 cases done, the failing one marked failed with its error"

before=$(stat -c %Y "$TMP/out/cases/seed=1/summary.json")
rc=0; "$TALUS" sweep "$TMP/study.toml" --out "$TMP/out" > "$TMP/log2" 2>&1 || rc=$?
grep -q "0 cases run, 3 already done, 1 failed" "$TMP/log2" || fail "rerun did not skip: $(tail -1 "$TMP/log2")"
[[ $(stat -c %Y "$TMP/out/cases/seed=1/summary.json") == "$before" ]] || fail "rerun touched a finished case"
ok "a second sweep skips the finished cases and keeps the failed one"

# The study changes (every case's steps): the cases run again, and the finished results of the
# earlier configuration are moved to superseded/, not deleted.
sed 's/"simulation.steps" = 2500/"simulation.steps" = 2400/' "$TMP/study.toml" > "$TMP/changed.toml"
rc=0; "$TALUS" sweep "$TMP/changed.toml" --out "$TMP/out" > "$TMP/log2b" 2>&1 || rc=$?
[[ $rc == 1 ]] || fail "the changed study: exit $rc (expected 1: the failing case)"$'\n'"$(cat "$TMP/log2b")"
for c in seed=1 seed=2 seed=3; do
  grep -q '"steps": 2500' "$TMP/out/superseded/$c-1/summary.json" || fail "the earlier results of $c were not kept"
  grep -q '"steps": 2400' "$TMP/out/cases/$c/summary.json" || fail "case $c did not run the changed study"
done
grep -q "its configuration changed; the earlier finished results are kept in .*superseded/seed=1-1" "$TMP/log2b" \
  || fail "no note of where the earlier results went: $(cat "$TMP/log2b")"
[[ ! -e "$TMP/out/superseded/runaway-1" ]] || fail "a failed case's folder counted as finished results"
ok "a changed study keeps the earlier finished results in superseded/"

# kill -9 mid-way, then the same command again
sed -i 's/"simulation.steps" = 2500/"simulation.steps" = 12000/; /runaway/,+1d' "$TMP/study.toml"
sed -i '/^\[\[case\]\]$/d' "$TMP/study.toml"
"$TALUS" sweep "$TMP/study.toml" --out "$TMP/k" > "$TMP/log3" 2>&1 &
pid=$!
while [[ ! -s $TMP/k/cases/seed=1/timeseries.csv ]] || (($(wc -l < "$TMP/k/cases/seed=1/timeseries.csv") < 30)); do
  sleep 0.05
done
kill -KILL $pid
wait $pid 2>/dev/null || true
sleep 0.5  # the cases get SIGTERM from the kernel when the sweep dies: they checkpoint and stop
for c in seed=1 seed=2; do
  ! grep -q '"status": "completed"' "$TMP/k/cases/$c/summary.json" 2>/dev/null ||
    fail "$c looks finished after the kill"
done
pgrep -f "$TMP/k/cases" >/dev/null && fail "cases still running after the sweep was killed"
ls "$TMP"/k/cases/*/checkpoint.bin >/dev/null 2>&1 || fail "no running case left a checkpoint when the sweep died"
"$TALUS" sweep "$TMP/study.toml" --out "$TMP/k" > "$TMP/log4" 2>&1 || fail "resumed sweep failed: $(cat "$TMP/log4")"
for c in seed=1 seed=2 seed=3; do
  seed=${c#seed=}
  "$TALUS" -q run "$SRC/tests/data/pour.toml" --out "$TMP/alone_$seed" --threads 1 \
    --set simulation.steps=12000 --set simulation.seed="$seed"
  for f in timeseries.csv final_state.csv; do
    cmp -s "$TMP/alone_$seed/$f" "$TMP/k/cases/$c/$f" || fail "$c: $f differs from the case run alone"
  done
done
ok "killed with -9 mid-way, the same command finished the study: results identical to each case alone"

# a case killed from outside (SIGKILL: the OOM killer, a user) is stopped, not failed: the sweep
# goes on with the others, exits 130, and the same command again at once (it waits for any case
# still stopping) restarts it, with the same results
cat > "$TMP/oom.toml" <<TOML
[study]
name = "oom"
base = "$SRC/tests/data/pour.toml"
jobs = 2
[study.set]
"simulation.steps" = 3000
[grid]
"simulation.seed" = [1, 2]
TOML
"$TALUS" sweep "$TMP/oom.toml" --out "$TMP/oom" > "$TMP/log5" 2>&1 &
pid=$!
while [[ ! -s $TMP/oom/cases/seed=1/timeseries.csv ]] || (($(wc -l < "$TMP/oom/cases/seed=1/timeseries.csv") < 30)); do
  sleep 0.05
done
victim=$(pgrep -P $pid -f "cases/seed=1") || fail "no process for case seed=1"
kill -KILL "$victim"
rc=0; wait $pid || rc=$?
[[ $rc == 130 ]] || fail "a sweep whose case was killed: exit $rc (expected 130)"$'\n'"$(cat "$TMP/log5")"
[[ ! -e $TMP/oom/cases/seed=1/failed.json ]] || fail "the killed case was marked failed"
grep -q "killed by signal 9" "$TMP/log5" || fail "the sweep does not say the case was killed: $(cat "$TMP/log5")"
grep -q '"status": "completed"' "$TMP/oom/cases/seed=2/summary.json" || fail "the other case did not finish"
out=$("$TALUS" sweep "$TMP/oom.toml" --out "$TMP/oom" 2>&1) || fail "the sweep after the kill: $out"
grep -q "1 cases run, 1 already done, 0 failed, 0 stopped" <<<"$out" || fail "the sweep after the kill: $out"
"$TALUS" -q run "$SRC/tests/data/pour.toml" --out "$TMP/oom_alone" --threads 1 --set simulation.steps=3000 --set simulation.seed=1
for f in timeseries.csv final_state.csv; do
  cmp -s "$TMP/oom_alone/$f" "$TMP/oom/cases/seed=1/$f" || fail "the killed case, run again: $f differs from the case alone"
done
ok "a case killed with -9 is stopped, not failed (exit 130); the next sweep restarts it: same results as alone"

# refusals before anything runs
bad() {  # what expected-text toml-body
  printf '%s\n' "$3" > "$TMP/bad.toml"
  rc=0; out=$("$TALUS" sweep "$TMP/bad.toml" --out "$TMP/bad_out" 2>&1) || rc=$?
  [[ $rc == 2 ]] || fail "$1: exit $rc (expected 2): $out"
  grep -q -- "$2" <<<"$out" || fail "$1: message lacks '$2': $out"
  [[ ! -e $TMP/bad_out/cases ]] || fail "$1: something ran"
  ok "refused: $1"
}
bad "unknown key in a case" "simulaton" "[study]
base = \"$SRC/tests/data/pour.toml\"
[[case]]
name = \"a\"
set = { \"simulaton.steps\" = 10 }"
bad "empty grid" "non-empty array" "[study]
base = \"$SRC/tests/data/pour.toml\"
[grid]
\"simulation.seed\" = []"
bad "conflicting cases" "same keys to the same values" "[study]
base = \"$SRC/tests/data/pour.toml\"
[[case]]
name = \"a\"
set = { \"simulation.seed\" = 4 }
[[case]]
name = \"b\"
set = { \"simulation.seed\" = 4 }"
bad "duplicate names" "two cases are named" "[study]
base = \"$SRC/tests/data/pour.toml\"
[[case]]
name = \"a\"
set = { \"simulation.seed\" = 4 }
[[case]]
name = \"a\"
set = { \"simulation.seed\" = 5 }"
