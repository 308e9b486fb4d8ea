#!/usr/bin/env bash
# End-to-end tests of the flume scenario through the command line: `talus check` prints the
# structure (B, l, L, R_c, highest point) and the particle count, for the built-in case, the
# benchmark and a paper case; the examples generator reproduces examples/ng2017 byte for byte; a
# reduced run writes every output (time series, wall forces, deadzone, summary, settled state,
# pictures, VTK read back through VTK's reader) and a second case reuses the settled state; a run
# without gnuplot says so and keeps its results; bad input exits with 2 before any step.
#
# Usage (ctest does this): bash test_flume.sh <talus binary> <source dir>
set -euo pipefail

TALUS=${1:?usage: test_flume.sh <talus binary> <source dir>}
SRC=${2:?usage: test_flume.sh <talus binary> <source dir>}
TMP=$(mktemp -d "${TMPDIR:-/tmp}/talus_flume.XXXXXX")
trap 'rm -rf "$TMP"' EXIT
export OMP_WAIT_POLICY=passive

# shellcheck source=common.sh
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

# ---- talus check ----------------------------------------------------------------------------------
out=$("$TALUS" check "$SRC/examples/quick_look.toml") || fail "check quick_look.toml"
expect_line "$out" "^B = 0.1000 m, l = 0.0700 m, L = 0.0700 m, R_c = 0.0659 m, alpha = 90 deg$" "quick look geometry"
expect_line "$out" "^highest point of the structure: 0.1000 m above the barrier foot" "quick look highest point"
expect_line "$out" "^particles: 4000 \(0 fixed\)$" "quick look particles"
out=$("$TALUS" check "$SRC/bench/flume.toml") || fail "check bench/flume.toml"
expect_line "$out" "^particles: 22500 \(0 fixed\)$" "bench particles"
expect_line "$out" "width 0.0333 m" "bench width"
expect_line "$out" "^time step: 5e-06 s" "bench time step"
out=$("$TALUS" check "$SRC/examples/ng2017/angle_A30-L07-H14.toml") || fail "check a paper case"
# Table 3: A30-L07-H14, B = 100 mm, L = 35 mm: l = 70 mm, R_c = 143.6 mm
expect_line "$out" "^B = 0.1000 m, l = 0.0700 m, L = 0.0350 m, R_c = 0.1436 m, alpha = 30 deg$" "A30 geometry"
expect_line "$out" "^particles: 45000 \(0 fixed\)$" "paper particles"
expect_line "$out" "^time step: 5e-07 s" "paper time step"
out=$("$TALUS" check "$SRC/examples/ng2017/control_B065.9mm.toml") || fail "check a control case"
expect_line "$out" "R_c = 0.0659 m, alpha = 0 deg \(no deflector: control barrier\)$" "control"
ok "talus check: built-in case, benchmark, paper and control cases"

# ---- the examples generator reproduces the committed files ---------------------------------------------
python3 "$SRC/scripts/make_flume_examples.py" --out "$TMP/ng2017" 2>/dev/null || fail "make_flume_examples.py"
diff -r -x study.toml "$TMP/ng2017" "$SRC/examples/ng2017" >/dev/null || fail "examples/ng2017 differs from the generator's output: run scripts/make_flume_examples.py"
n=$(ls "$SRC"/examples/ng2017/*.toml | grep -vc /study.toml)
[[ $n -ge 33 ]] || fail "expected at least 33 paper cases and controls, found $n"
for cfg in "$SRC"/examples/ng2017/length_A90-L10-H10.toml "$SRC"/examples/ng2017/barrier_height_A45-L07-H04.toml; do
  "$TALUS" -q check "$cfg" >/dev/null || fail "talus check $cfg"
done
ok "scripts/make_flume_examples.py reproduces examples/ng2017 ($n cases)"

# ---- a reduced run and all its outputs -------------------------------------------------------------------
small=("${FLUME_REDUCED[@]}" --set flume.picture_times=[0.2])
"$TALUS" -q run "${small[@]}" --out "$TMP/run" --threads 2 || fail "reduced flume run"
for f in config.resolved.toml timeseries.csv wall_forces.csv stations.csv deadzone_0.300.csv summary.json settled_state.csv \
  settled_state.json final_state.csv particles.pvd walls.pvd; do
  [[ -s "$TMP/run/$f" ]] || fail "reduced run: $f missing or empty"
done
python3 - "$TMP/run" <<'PY' || fail "reduced run: summary and time series"
import csv, json, math, sys
run = sys.argv[1]
s = json.load(open(f"{run}/summary.json"))
assert s["status"] == "completed"
for k in ["impact_time_s", "front_velocity_at_impact_m_s", "flow_depth_at_U_m", "froude_number", "bulk_density_kg_m3",
          "peak_ke_U_J", "peak_overflow_velocity_m_s", "peak_overflow_time_s", "retained_mass_kg", "overflow_mass_kg",
          "savage_number", "peak_barrier_force_N", "geometry", "particle_steps_per_s", "wall_time_s", "derived"]:
    assert k in s, k
assert s["impact_time_s"] is not None and s["impact_time_s"] > 0, s["impact_time_s"]
assert s["froude_number"] > 0 and s["front_velocity_at_impact_m_s"] > 0
assert abs(s["mass_in_kg"] - s["mass_present_kg"] - s["removed_mass_kg"]) <= 1e-12 * s["mass_in_kg"]
rows = list(csv.DictReader(open(f"{run}/timeseries.csv")))
stages = [r["stage"] for r in rows]
for st in ["fill", "settle", "tilt", "flow", "after_impact"]:
    assert st in stages, (st, sorted(set(stages)))
assert all(r["time_after_release_s"] == "" for r in rows if r["stage"] in ("fill", "settle"))
last = rows[-1]
assert int(last["particles"]) + int(last["removed"]) == 200
forces = list(csv.DictReader(open(f"{run}/wall_forces.csv")))
assert max(float(r["barrier_normal_N"]) for r in forces) > 0
assert "deflector_normal_N" in forces[0] and "overflow_discharge_kg_s" in forces[0]
dz = list(csv.DictReader(open(f"{run}/deadzone_0.300.csv")))
assert all(float(r["z_m"]) > 0 for r in dz)
# Stations: one row per station and output time; the head reaches the farther one first.
st = list(csv.DictReader(open(f"{run}/stations.csv")))
assert len(st) == 2 * len(rows), (len(st), len(rows))
assert [float(r["distance_upstream_m"]) for r in st[:2]] == [0.1, 0.25]
assert len(s["stations"]) == 2 and all(q["depth_before_impact_m"] is not None for q in s["stations"])
def arrival(k):
    return min(float(r["time_after_release_s"]) for r in st if r["station"] == k and float(r["flow_depth_m"]) > 0)
assert arrival("2") < arrival("1"), (arrival("2"), arrival("1"))
assert any(float(r["depth_averaged_velocity_m_s"]) > 0.1 for r in st)
PY
CHECK_VTK=(python3 "$SRC/tests/scripts/check_vtk.py")
"${CHECK_VTK[@]}" "$TMP/run/particles.pvd" --points 200 --array id --array speed --min 0 || fail "flume particles.pvd"
"${CHECK_VTK[@]}" "$TMP/run/walls.pvd" --cell-array wall_index || fail "flume walls.pvd"
if command -v gnuplot >/dev/null; then
  for p in pictures/settled.png pictures/side_0.200.png pictures/side_final.png timeseries.png pictures/flow.gif; do
    [[ -s "$TMP/run/$p" ]] || fail "picture $p not drawn"
  done
  grep -q 'flow.gif' "$TMP/run/summary.json" || fail "summary.json does not list pictures/flow.gif"
fi
# The flume's defaults: a VTK snapshot every 0.02 s of the run clock, an animation frame every
# 0.02 s after release.
python3 - "$TMP/run" <<'PY' || fail "reduced run: VTK snapshots and animation frames at their defaults"
import json, os, re, sys
run = sys.argv[1]
s = json.load(open(f"{run}/summary.json"))
times = [float(t) for t in re.findall(r'timestep="([^"]+)"', open(f"{run}/particles.pvd").read())]
assert len(times) >= 10 and all(abs((b - a) - 0.02) < 1e-9 for a, b in zip(times, times[1:])), times[:5]
after = max(float(r.split(",")[2]) for r in open(f"{run}/timeseries.csv").read().splitlines()[1:] if r.split(",")[2])
frames = sorted(os.listdir(f"{run}/pictures/frames"))
assert len(frames) == int(after / 0.02 + 1e-9) + 1, (len(frames), after)
PY
ok "reduced flume run: outputs, mass balance, impact, VTK, pictures"

# The next case starts from that settled hopper.
out=$("$TALUS" run "${small[@]}" --set flume.barrier_height=0.05 --set flume.plots=false \
  --set output.vtk_interval=0 --set flume.animation_interval=0 \
  --set "flume.settled_state=\"$TMP/run/settled_state.csv\"" --out "$TMP/reuse" 2>&1) || fail "run from a settled state"
grep -q "^fill:" <<<"$out" && fail "a run from a settled state filled the hopper again"
[[ ! -e "$TMP/reuse/settled_state.csv" ]] || fail "a run from a settled state wrote a new one"
[[ ! -e "$TMP/reuse/particles.pvd" && ! -e "$TMP/reuse/pictures/frames" ]] \
  || fail "output.vtk_interval = 0 and flume.animation_interval = 0 still wrote snapshots or frames"
ok "a second case reuses the settled state (and writes no VTK or animation when told so)"

# Without gnuplot: a clear message, the results are kept.
out=$(PATH=/nonexistent "$TALUS" run "${small[@]}" --set flume.picture_times=[] --out "$TMP/nognuplot" 2>&1) \
  || fail "run without gnuplot: exit $?"
grep -q "gnuplot not found" <<<"$out" || fail "no message about the missing gnuplot: $out"
[[ -s "$TMP/nognuplot/summary.json" && -s "$TMP/nognuplot/timeseries.gp" ]] || fail "run without gnuplot lost its results"
ok "without gnuplot: told, results kept"

# An instability while filling: exit 3, failure.json names the stage, the rows so far are kept, and
# last_good_state.csv holds the particles of the last sample.
rc=0
"$TALUS" -q run "${small[@]}" --set simulation.max_velocity=0.3 --out "$TMP/unstable" 2>/dev/null || rc=$?
[[ $rc -eq 3 ]] || fail "unstable fill: exit $rc (expected 3)"
grep -q '"stage": "fill"' "$TMP/unstable/failure.json" || fail "unstable fill: failure.json lacks the stage"
[[ $(wc -l <"$TMP/unstable/timeseries.csv") -ge 2 ]] || fail "unstable fill: no time-series rows kept"
[[ -s $TMP/unstable/last_good_state.csv ]] || fail "unstable fill: no last_good_state.csv"
good=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["last_good_time_s"])' "$TMP/unstable/failure.json")
failed=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["time_s"])' "$TMP/unstable/failure.json")
python3 -c "import sys; sys.exit(0 if 0 <= $good < $failed else 1)" ||
  fail "unstable fill: last good time $good is not before the failure at $failed"
ok "an unstable fill stops with exit 3, failure.json and last_good_state.csv"

# ---- bad input: exit 2 before any step, the message names key and value ------------------------------------
bad() {
  local want=$1
  shift
  local msg rc=0
  msg=$("$TALUS" "$@" --out "$TMP/bad" 2>&1 >/dev/null) || rc=$?
  [[ $rc -eq 2 ]] || fail "talus $*: exit $rc (expected 2): $msg"
  grep -Fq -- "$want" <<<"$msg" || fail "talus $*: message lacks '$want': $msg"
  [[ ! -e "$TMP/bad/timeseries.csv" ]] || fail "talus $*: stepped before refusing"
  ok "exit 2: $msg"
}
Q="$SRC/examples/quick_look.toml"
bad "barrier_height = 0 " run "$Q" --set flume.barrier_height=0
bad "deflector_angle_deg = 120" run "$Q" --set flume.deflector_angle_deg=120
bad "deflector_length = 0.07 and effective_height = 0.08" run "$Q" --set flume.effective_height=0.08
bad "upstream of the gate" run "$Q" --set flume.deflector_angle_deg=20 --set flume.deflector_length=2.0
bad "too small for particles = 40000" run "$Q" --set flume.particles=40000
bad "region U" run "$Q" --set flume.region_u_offset=0.9
bad "region D" run "$Q" --set flume.region_d_length=1.5
bad "does not match this flume" run "$Q" --set "flume.settled_state=\"$TMP/run/settled_state.csv\""
bad "[domain] is given together with [flume]" run "$Q" --set domain.lo=[0,0,0]
