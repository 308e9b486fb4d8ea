#!/usr/bin/env bash
# End-to-end tests of the talus command line: `check` on every example, a tiny `run` and its
# outputs (timeseries, summary, resolved config, VTK read back through VTK's own reader), the
# same bytes for 1 and 2 threads, and bad inputs: exit code 2 and a message naming key and value.
#
# Usage (ctest does this): bash test_cli.sh <talus binary> <source dir>
set -euo pipefail

TALUS=${1:?usage: test_cli.sh <talus binary> <source dir>}
SRC=${2:?usage: test_cli.sh <talus binary> <source dir>}
TMP=$(mktemp -d "${TMPDIR:-/tmp}/talus_cli.XXXXXX")
trap 'rm -rf "$TMP"' EXIT
# Two threads on a 2-core machine busy with other tests: passive waiting keeps the run short.
export OMP_WAIT_POLICY=passive

# shellcheck source=common.sh
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

# ---- talus check on every example ------------------------------------------------------------------
RATIO_PY=$(cat <<'EOF'
import re, sys
text = sys.stdin.read()
tc = float(re.search(r"^shortest contact time: (\S+) s$", text, re.M).group(1))
m = re.search(r"^time step: (\S+) s \(contact time / time step = (\S+);", text, re.M)
dt, ratio = float(m.group(1)), float(m.group(2))
sys.exit(0 if abs(tc / dt - ratio) <= 0.006 + 1e-5 * ratio else 1)
EOF
)
n_examples=0
for cfg in "$SRC"/examples/*.toml; do
  grep -q '^\[study\]' "$cfg" && continue  # study files: tests/scripts/test_study.sh
  out=$("$TALUS" check "$cfg") || fail "talus check $cfg exited with $?"
  num='[0-9][0-9.]*(e[-+]?[0-9]+)?'
  expect_line "$out" "^particles: [1-9][0-9]* \([0-9]+ fixed\)$" "$cfg particle count"
  expect_line "$out" "^total mass: $num kg$" "$cfg mass"
  expect_line "$out" "^contact time .+: $num s \(max overlap" "$cfg contact time"
  expect_line "$out" "^time step: $num s \(contact time / time step = $num; safe bound $num s\)$" "$cfg time step"
  # The printed ratio is the shortest contact time over the time step.
  python3 -c "$RATIO_PY" <<<"$out" || fail "$cfg: contact time / time step does not match the printed values"
  n_examples=$((n_examples + 1))
done
[[ $n_examples -ge 3 ]] || fail "expected at least 3 examples, found $n_examples"
out=$("$TALUS" check "$SRC/examples/pile.toml")
expect_line "$out" "^particles: 1500 \(0 fixed\)$" "pile.toml: 1500 particles"
expect_line "$out" "contact time / time step = 50.00;" "pile.toml: default time_step_fraction 0.02"
out=$("$TALUS" check "$SRC/examples/hertz_drop.toml")
# 4 glass spheres, R = 5 mm, 2500 kg/m^3: 4 * 2500 * 4/3 pi 0.005^3 = 0.00523599 kg
expect_line "$out" "^particles: 4 \(0 fixed\)$" "hertz_drop.toml: 4 particles"
expect_line "$out" "^total mass: 0.00523599 kg$" "hertz_drop.toml: mass"
ok "talus check on $n_examples examples"

# ---- a tiny run and its outputs --------------------------------------------------------------------
cat >"$TMP/tiny.toml" <<'EOF'
[simulation]
duration = 0.02
seed = 3

[domain]
lo = [0.0, 0.0, -0.01]
hi = [0.05, 0.05, 0.05]
periodic = [true, true, false]

[[material]]
name = "grain"
density = 2650.0

[[material]]
name = "floor"

[[contact]]
materials = ["grain", "grain"]
normal_stiffness = 1e4

[[contact]]
materials = ["grain", "floor"]
normal_stiffness = 1e4

[[insert]]
name = "drop"
kind = "random"
material = "grain"
lo = [0.002, 0.002, 0.003]
hi = [0.048, 0.048, 0.03]
count = 20
radius = 0.002

[[wall]]
name = "floor"
material = "floor"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]

[output]
interval = 0.002
vtk_interval = 0.01
EOF
"$TALUS" -q run "$TMP/tiny.toml" --out "$TMP/run" --threads 1 || fail "talus run tiny.toml exited with $?"
for f in timeseries.csv summary.json config.resolved.toml final_state.csv particles.pvd walls.pvd \
         vtk/particles_000000.vtp vtk/walls_000000.vtp; do
  [[ -s "$TMP/run/$f" ]] || fail "talus run did not write $f"
done
version=$("$TALUS" --version | awk 'NR == 1 {print $2}')
simd=$("$TALUS" --version | awk '/^SIMD target:/ {print $3}')
python3 - "$TMP/run" "$version" "$simd" <<'EOF' || fail "summary.json / timeseries.csv content"
import csv, json, math, sys
run, version, simd = sys.argv[1], sys.argv[2], sys.argv[3]
s = json.load(open(f"{run}/summary.json"))
for key in ["particles", "steps", "simulated_time_s", "wall_time_s", "particle_steps_per_s", "threads",
            "talus_version"]:
    assert key in s, f"summary.json lacks {key}"
assert s["status"] == "completed", s["status"]
assert s["particles"] == 20, s["particles"]
assert s["threads"] == 1, s["threads"]
assert s["talus_version"] == version, (s["talus_version"], version)
assert s["simd_target"] == simd and simd in ("avx512", "avx2", "neon", "scalar"), (s["simd_target"], simd)
assert s["steps"] > 0 and abs(s["simulated_time_s"] - 0.02) < 0.02 * 1e-2, (s["steps"], s["simulated_time_s"])
assert s["wall_time_s"] > 0 and s["particle_steps_per_s"] > 0
rows = list(csv.DictReader(open(f"{run}/timeseries.csv")))
assert rows[0]["time_s"] == "0" and len(rows) >= 10, len(rows)
assert abs(float(rows[-1]["time_s"]) - s["simulated_time_s"]) < 1e-12
assert all(int(float(r["particles"])) == 20 for r in rows)
assert int(float(rows[-1]["step"])) == s["steps"]
final = list(csv.DictReader(open(f"{run}/final_state.csv")))
assert len(final) == 20
EOF
# The resolved configuration is complete: it checks, and says the same.
out=$("$TALUS" check "$TMP/run/config.resolved.toml") || fail "config.resolved.toml does not check"
expect_line "$out" "^particles: 20 \(0 fixed\)$" "config.resolved.toml particle count"
CHECK_VTK=(python3 "$SRC/tests/scripts/check_vtk.py")
# Snapshots at step 0, every round(vtk_interval / dt) steps, and at the last step.
snapshots=$(python3 -c "
import json, sys
s = json.load(open(sys.argv[1]))
steps, every = s['steps'], round(0.01 / s['derived']['time_step_s'])
print(1 + steps // every + (1 if steps % every else 0))" "$TMP/run/summary.json")
[[ $snapshots -ge 3 ]] || fail "expected at least 3 VTK snapshots, computed $snapshots"
"${CHECK_VTK[@]}" "$TMP/run/particles.pvd" --datasets "$snapshots" --points 20 --verts 20 --array id \
  --array radius --min 0.002 --max 0.002 --array velocity --array speed --min 0 --components velocity 3 \
  || fail "particles.pvd"
"${CHECK_VTK[@]}" "$TMP/run/walls.pvd" --datasets "$snapshots" --polys 1 --poly-sizes 4 --cell-array wall_index \
  || fail "walls.pvd"
"${CHECK_VTK[@]}" "$TMP/run/vtk/particles_000000.vtp" --points 20 --array radius --min 0.002 --max 0.002 \
  || fail "particles_000000.vtp"
ok "talus run: timeseries, summary, resolved config, VTK"

# The built-in quick look runs without a file (shrunk here: tests/scripts/test_flume.sh runs it).
"$TALUS" -q run --set flume.particles=150 --set flume.hopper_length=0.1 --set flume.settle_max_time=0.02 \
  --set flume.flow_duration=0.02 --set flume.tilt_duration=0.01 --set flume.tilt_hold=0 --set flume.plots=false \
  --set flume.picture_times=[] --set flume.deadzone_times=[] --out "$TMP/demo" || fail "talus run (built-in case)"
python3 -c "import json,sys; s=json.load(open(sys.argv[1])); sys.exit(0 if s['particles']==150 and s['geometry']['alpha_deg']==90 else 1)" \
  "$TMP/demo/summary.json" || fail "built-in case: 150 particles, A90"
ok "talus run without a config (built-in quick look)"

# ---- the same bytes with 1 and 2 threads (3,100 particles, so the loops are threaded) ----------------
for t in 1 2; do
  "$TALUS" -q run "$SRC/tests/data/pour.toml" --set simulation.steps=250 --threads "$t" \
    --out "$TMP/pour$t" || fail "pour with $t threads"
done
cmp -s "$TMP/pour1/timeseries.csv" "$TMP/pour2/timeseries.csv" || fail "timeseries.csv differs for 1 and 2 threads"
cmp -s "$TMP/pour1/final_state.csv" "$TMP/pour2/final_state.csv" || fail "final_state.csv differs for 1 and 2 threads"
python3 - "$TMP/pour1" "$TMP/pour2" <<'EOF' || fail "pour runs: threads / contacts"
import csv, json, sys
for run, threads in zip(sys.argv[1:], [1, 2]):
    s = json.load(open(f"{run}/summary.json"))
    assert s["particles"] == 3100 and s["threads"] == threads, (s["particles"], s["threads"])
rows = list(csv.DictReader(open(f"{sys.argv[1]}/timeseries.csv")))
assert float(rows[-1]["contacts"]) > 100, rows[-1]["contacts"]
EOF
ok "talus run: identical timeseries.csv and final_state.csv for 1 and 2 threads"

# ---- bad inputs: exit code 2, and the message names the key and the value ---------------------------
# bad <substring> <substring> -- <talus arguments...>
bad() {
  local want=()
  while [[ $1 != "--" ]]; do
    want+=("$1")
    shift
  done
  shift
  local msg rc=0
  msg=$("$TALUS" "$@" 2>&1 >/dev/null) || rc=$?
  [[ $rc -eq 2 ]] || fail "talus $*: exit code $rc (expected 2); output: $msg"
  for w in "${want[@]}"; do
    grep -Fq -- "$w" <<<"$msg" || fail "talus $*: message lacks '$w': $msg"
  done
  ok "exit 2: $msg"
}
E="$SRC/examples/pile.toml"
bad "[simulation]" "unknown key 'durration'" -- check "$E" --set simulation.durration=1
bad "[simulation]" 'duration = "abc"' "expected a number" -- check "$E" --set 'simulation.duration="abc"'
bad "[insert.pour]" "count = 10.5" "integer" -- check "$E" --set insert.pour.count=10.5
bad "[insert.pour]" "radius = 0 " "radius > 0" -- check "$E" --set insert.pour.radius=0
bad "[insert.pour]" "radius = -0.002" "radius > 0" -- run "$E" --set insert.pour.radius=-0.002 --out "$TMP/bad"
bad "[contact.sand-sand]" "normal_stiffness = 0 " "normal_stiffness > 0" -- check "$E" --set contact.sand-sand.normal_stiffness=0
bad "[contact.sand-floor]" "normal_stiffness = -1000" "normal_stiffness > 0" -- check "$E" --set contact.sand-floor.normal_stiffness=-1000
bad "[contact.sand-sand]" "restitution = 1.4" "0 < restitution <= 1" -- check "$E" --set contact.sand-sand.restitution=1.4
bad "[contact.sand-sand]" "restitution = 0 " "0 < restitution <= 1" -- check "$E" --set contact.sand-sand.restitution=0
bad "[contact.sand-floor]" "friction = -0.1" "friction >= 0" -- check "$E" --set contact.sand-floor.friction=-0.1
# The safe bound: max_time_step_fraction (default 0.1, docs/config.md) x the shortest contact time,
# the sand-sand one: a linear spring-dashpot with LIGGGHTS damping, t_c = pi / (omega0
# sqrt(1 - zeta^2)), omega0 = sqrt(k_n / m*), m* = m/2, zeta = -ln e / sqrt(pi^2 + ln^2 e)
# (docs/verification.md R1), from the values in pile.toml.
bad "[simulation]" "time_step = 0.001" "max_time_step_fraction" -- check "$E" --set simulation.time_step=1e-3
msg=$("$TALUS" check "$E" --set simulation.time_step=1e-3 2>&1 >/dev/null) || true
python3 - "$E" "$msg" <<'EOF_PY' || fail "the safe time-step bound in '$msg' is not 0.1 t_c"
import math, re, sys, tomllib
cfg = tomllib.load(open(sys.argv[1], "rb"))
grain = next(m for m in cfg["material"] if m["name"] == "sand")
contact = next(c for c in cfg["contact"] if c["materials"] == ["sand", "sand"])
radius = cfg["insert"][0]["radius"]
mstar = grain["density"] * 4 / 3 * math.pi * radius**3 / 2
zeta = -math.log(contact["restitution"]) / math.sqrt(math.pi**2 + math.log(contact["restitution"])**2)
tc = math.pi / (math.sqrt(contact["normal_stiffness"] / mstar) * math.sqrt(1 - zeta**2))
bound = 0.1 * tc
found = [float(x) for x in re.findall(r"([0-9.]+e[-+]?[0-9]+) s", sys.argv[2])]
# The message prints 6 significant digits.
sys.exit(0 if any(abs(x - bound) <= 1e-5 * bound for x in found) else 1)
EOF_PY
[[ ! -e "$TMP/bad/summary.json" ]] || fail "a rejected run wrote summary.json"
# A particle from a file through the floor.
cat >"$TMP/bed.csv" <<'EOF'
id,x_m,y_m,z_m,radius_m,vx_m_s,vy_m_s,vz_m_s
1,0.01,0.01,0.01,0.002,0,0,0
7,0.02,0.02,-0.001,0.002,0,0,0
EOF
sed -e '/^\[\[insert\]\]/,/^radius = /d' "$TMP/tiny.toml" >"$TMP/through.toml"
cat >>"$TMP/through.toml" <<'EOF'

[[insert]]
name = "bed"
kind = "file"
material = "grain"
path = "bed.csv"
EOF
bad "[insert.bed]" "particle id 7" "wall 'floor'" -- check "$TMP/through.toml"
bad "[insert.bed]" "particle id 7" "wall 'floor'" -- run "$TMP/through.toml" --out "$TMP/bad2"
bad "--simd = 'avx1024'" "scalar" -- --simd avx1024 check "$E"

# ---- a thread limit below --threads: the run takes the threads it gets (it used to wait for ever
# in the threads' shared region, or leave the missing thread's share undone) ------------------------
CHUTE=(run "$SRC/bench/chute.toml" --set simulation.steps=100 --set simulation.warmup_steps=0
  --set output.write_final_state=true)
"$TALUS" -q "${CHUTE[@]}" --threads 1 --out "$TMP/chute1" || fail "the short chute on 1 thread"
msg=$(OMP_THREAD_LIMIT=1 timeout -s KILL 120 "$TALUS" "${CHUTE[@]}" --threads 2 --out "$TMP/limited" 2>&1) ||
  fail "OMP_THREAD_LIMIT=1 --threads 2: exit $?: $msg"
expect_line "$msg" "OpenMP gives 1 threads of the 2 asked" "a thread limit below --threads"
cmp -s "$TMP/limited/final_state.csv" "$TMP/chute1/final_state.csv" || fail "the thread-limited run's final state differs"
ok "OMP_THREAD_LIMIT=1 with --threads 2: warned, ran on 1 thread, same final state"

# ---- the SIMD target: any one the CPU runs, the same bits as one lane ------------------------------
targets=$("$TALUS" --version | sed -n 's/.*this CPU runs: \([^;]*\);.*/\1/p')
[[ " $targets " == *" scalar "* ]] || fail "talus --version lists no scalar target: $targets"
for target in $targets; do
  "$TALUS" -q --simd "$target" run "$TMP/tiny.toml" --threads 1 --out "$TMP/simd_$target" >/dev/null ||
    fail "talus --simd $target run failed"
  python3 -c "import json,sys;s=json.load(open(sys.argv[1]));assert s['simd_target']==sys.argv[2],s['simd_target']" \
    "$TMP/simd_$target/summary.json" "$target" || fail "summary.json of --simd $target names another target"
done
for target in $targets; do
  cmp -s "$TMP/simd_$target/final_state.csv" "$TMP/simd_scalar/final_state.csv" ||
    fail "--simd $target: final_state.csv differs from the scalar target's"
  ok "--simd $target: summary.json names it; final state the same as one lane's"
done

# ---- damaged particle, STL and study files: exit 2, naming the file, the line or field and what was
# expected (the readers gave exit 1, "error: ...", and the report nlohmann's own
# "[json.exception.type_error.306]") -----------------------------------------------------------------
printf 'id,x_m,y_m,z_m,radius_m,vx_m_s,vy_m_s,vz_m_s\n1,0.01,0.01,0.01,nan,0,0,0\n' >"$TMP/nan.csv"
sed -e 's/^path = "bed.csv"/path = "nan.csv"/' "$TMP/through.toml" >"$TMP/nan.toml"
bad "nan.csv" "line 2" "column 'radius_m'" "expected a finite number" -- check "$TMP/nan.toml"
# A binary STL whose header claims 2^32 - 1 triangles (214 GB) over one facet's bytes.
python3 -c 'import sys; sys.stdout.buffer.write(b"mesh".ljust(80) + b"\xff\xff\xff\xff" + bytes(50))' >"$TMP/huge.stl"
cp "$TMP/tiny.toml" "$TMP/stl.toml"
cat >>"$TMP/stl.toml" <<'EOF'

[[wall]]
name = "mesh"
kind = "stl"
material = "floor"
path = "huge.stl"
EOF
bad "huge.stl" "declares 4294967295 triangles" "the file has 134 bytes" -- check "$TMP/stl.toml"
mkdir -p "$TMP/sweep"
printf '{"name": "s", "cases": [5]}\n' >"$TMP/sweep/study.json"
bad "$TMP/sweep/study.json" '"cases"[0] is the number 5' "expected an object" -- report "$TMP/sweep"
printf 'garbage' >"$TMP/sweep/study.json"
bad "$TMP/sweep/study.json" "not valid JSON" -- report "$TMP/sweep"

echo "all CLI tests passed"
