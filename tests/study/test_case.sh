#!/usr/bin/env bash
# `talus sweep STUDY --case I` and `--list`, the building blocks any scheduler drives a study with:
# a case that starts from another's settled hopper is refused until that one has settled (naming
# it); an index out of range, a folder of another study and a folder planned from another version
# of the study are refused; a case stopped by SIGTERM resumes from its checkpoint on the same
# command to the bytes of the local sweep; a case already running is not run twice; and the
# study driven as GNU parallel would (xargs -P from --list: the settling cases, then the rest) ends
# with every case the bytes of the local sweep.
#
# Usage (ctest does this): bash test_case.sh <talus binary> <source dir>
set -euo pipefail
TALUS=${1:?usage: test_case.sh <talus binary> <source dir>}
SRC=${2:?usage: test_case.sh <talus binary> <source dir>}
source "$SRC/tests/scripts/common.sh"
TMP=$(mktemp -d "${TMPDIR:-/tmp}/talus_case.XXXXXX")
trap 'rm -rf "$TMP"' EXIT
export OMP_WAIT_POLICY=passive

study() {  # name steps
  cat <<TOML
[study]
name = "$1"
base = "$SRC/examples/quick_look.toml"
[study.set]
"output.vtk_interval" = 0
"flume.animation_interval" = 0
$(flume_reduced_study_set)
"flume.picture_times" = []
"flume.plots" = false
[[case]]
name = "pour"
base = "$SRC/tests/data/pour.toml"
common = false
set = { "simulation.steps" = $2 }
[grid]
"flume.deflector_angle_deg" = [90, 60]
TOML
}
study cases 6000 > "$TMP/study.toml"
S=$TMP/study.toml
D=$TMP/d

list=$("$TALUS" sweep "$S" --list)
expect_line "$list" $'^0\tpour\tcase\t-$' "--list"
expect_line "$list" $'^1\tdeflector_angle_deg=90\tcase\t-$' "--list"
expect_line "$list" $'^2\tdeflector_angle_deg=60\tcase\t1$' "--list"
ok "--list: index, case, role and the case each waits for"

refused() {  # what expected-text command...
  local what=$1 text=$2
  shift 2
  local rc=0 out
  out=$("$@" 2>&1) || rc=$?
  [[ $rc == 2 ]] || fail "$what: exit $rc (expected 2): $out"
  grep -q -- "$text" <<<"$out" || fail "$what: message lacks '$text': $out"
  ok "refused: $what ($(grep -- "$text" <<<"$out" | head -1 | cut -c1-150))"
}
refused "a case before its settled hopper" "which is not settled yet .*run case 1 first" "$TALUS" sweep "$S" --out "$D" --case 2
refused "an index out of range" "\-\-case = 3: study 'cases' has 3 cases (expected 0 to 2" "$TALUS" sweep "$S" --out "$D" --case 3
refused "a negative index" "\-\-case = -1: study 'cases' has 3 cases (expected 0 to 2" "$TALUS" sweep "$S" --out "$D" --case -1
refused "two uses at once" "give one" "$TALUS" sweep "$S" --out "$D" --case 0 --list
refused "a Slurm option without the scheduler" "\-\-partition is an option of --scheduler slurm" \
  "$TALUS" sweep "$S" --out "$D" --partition p
refused "a bad time limit" "\-\-time = '2 hours' is not a Slurm time limit" \
  "$TALUS" sweep "$S" --out "$D" --scheduler slurm --time "2 hours"
refused "--sbatch-arg that is no option (and the study file after it stays the study file)" \
  "\-\-sbatch-arg = 'x' (expected one sbatch option" "$TALUS" sweep --scheduler slurm --sbatch-arg=x "$S" --out "$D"
[[ -z $(ls -A "$D/cases") ]] || fail "a refusal made a case folder: $(ls "$D/cases")"

"$TALUS" -q sweep "$S" --out "$D" --case 1 || fail "case 1 failed"
"$TALUS" -q sweep "$S" --out "$D" --case 2 || fail "case 2 failed after case 1"
before=$(stat -c %Y "$D/cases/deflector_angle_deg=60/summary.json")
out=$("$TALUS" sweep "$S" --out "$D" --case 2 2>&1) || fail "a done case: $out"
grep -q "is done" <<<"$out" || fail "a done case: $out"
[[ $(stat -c %Y "$D/cases/deflector_angle_deg=60/summary.json") == "$before" ]] || fail "a done case was run again"
ok "the settling case, then the one that reuses its hopper; a done case is left alone"

# SIGTERM mid-run (as a scheduler stops a task): a checkpoint, exit 130; the same command resumes
"$TALUS" sweep "$S" --out "$D" --case 0 > "$TMP/stop.log" 2>&1 &
pid=$!
while [[ ! -s $D/cases/pour/timeseries.csv ]] || (($(wc -l < "$D/cases/pour/timeseries.csv") < 40)); do sleep 0.05; done
refused "the same case twice at once" "another process runs case 0" "$TALUS" sweep "$S" --out "$D" --case 0
kill -TERM $pid
rc=0; wait $pid || rc=$?
[[ $rc == 130 && -s $D/cases/pour/checkpoint.bin ]] || fail "SIGTERM: exit $rc, no checkpoint?"$'\n'"$(cat "$TMP/stop.log")"
grep -q "or the same talus sweep --case 0 again" "$TMP/stop.log" || fail "the stop does not say how to go on: $(cat "$TMP/stop.log")"
out=$("$TALUS" sweep "$S" --out "$D" --case 0 2>&1) || fail "the resumed case: $out"
grep -q "resumed in" <<<"$out" || fail "the case did not resume: $out"
"$TALUS" -q sweep "$S" --out "$TMP/local" --jobs 2
same_as_local() {  # folder what
  for dir in "$TMP"/local/cases/*/; do
    c=$(basename "$dir")
    for f in "$dir"*.csv; do
      cmp -s "$f" "$1/cases/$c/$(basename "$f")" || fail "$2: $c: $(basename "$f") differs from the local sweep's"
    done
  done
}
same_as_local "$D" "run by --case"
ok "stopped by SIGTERM (exit 130, a checkpoint), the same --case command resumed it; every case the bytes of the local sweep"

study other 6000 > "$TMP/other.toml"
refused "another study's folder (--case)" "holds the study 'cases'" "$TALUS" sweep "$TMP/other.toml" --out "$D" --case 0
refused "another study's folder (sweep)" "holds the study 'cases'" "$TALUS" sweep "$TMP/other.toml" --out "$D"
study cases 5000 > "$TMP/changed.toml"
refused "a folder planned from another version of the study" "the study file changed since the folder was planned" \
  "$TALUS" sweep "$TMP/changed.toml" --out "$D" --case 0
grep -q '"status": "completed"' "$D/cases/pour/summary.json" || fail "a refusal touched a finished case"

# As GNU parallel would drive it: the cases that wait for none, then the others
"$TALUS" sweep "$S" --list | awk -F'\t' '!/^#/ && $4 == "-" {print $1}' |
  xargs -P 2 -I{} "$TALUS" -q sweep "$S" --out "$TMP/p" --case {}
"$TALUS" sweep "$S" --list | awk -F'\t' '!/^#/ && $4 != "-" {print $1}' |
  xargs -P 2 -I{} "$TALUS" -q sweep "$S" --out "$TMP/p" --case {}
same_as_local "$TMP/p" "driven by xargs"
status=$("$TALUS" sweep "$TMP/p" --status)
expect_line "$status" "3 cases \(3 done\)" "--status of the folder"
ok "driven by xargs -P 2 from --list: every case the bytes of the local sweep; --status: $(head -1 <<<"$status")"

# A case that fails: failed.json with the error and the run's exit code; the same command leaves it
# failed (exit 1) and --retry-failed runs it again; the report names it with its error
cat > "$TMP/failing.toml" <<TOML
[study]
name = "failing"
base = "$SRC/tests/data/pour.toml"
[[case]]
name = "runaway"
set = { "simulation.steps" = 2500, "simulation.max_velocity" = 0.5 }
TOML
F=$TMP/f
rc=0; "$TALUS" -q sweep "$TMP/failing.toml" --out "$F" --case 0 2>/dev/null || rc=$?
[[ $rc == 3 ]] || fail "an unstable case: exit $rc (expected 3)"
grep -q '"exit_code": 3' "$F/cases/runaway/failed.json" && grep -q "runaway velocity" "$F/cases/runaway/failed.json" ||
  fail "failed.json: $(cat "$F/cases/runaway/failed.json")"
rc=0; out=$("$TALUS" sweep "$TMP/failing.toml" --out "$F" --case 0 2>&1) || rc=$?
[[ $rc == 1 ]] && grep -q "failed in an earlier run" <<<"$out" || fail "a failed case again: exit $rc: $out"
rc=0; "$TALUS" -q sweep "$TMP/failing.toml" --out "$F" --case 0 --retry-failed 2>/dev/null || rc=$?
[[ $rc == 3 ]] || fail "--retry-failed: exit $rc (expected 3: it ran again)"
report=$("$TALUS" report "$F")
expect_line "$report" "missing case: runaway .*failed: .*runaway velocity" "the report on a failed case"
ok "a failing case: failed.json (exit 3), kept failed, run again with --retry-failed, named by the report with its error"
