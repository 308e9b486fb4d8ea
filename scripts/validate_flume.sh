#!/usr/bin/env bash
# Validation of the flume scenario against Ng et al. (2017) at the paper's resolution: runs
# examples/ng2017/angle_A90-L07-H07.toml (45,000 spheres, k_n = 1e8 N/m, dt = 5e-7 s: hours on
# 2 cores) and compares its summary with the paper (docs/validation.md):
#   bulk density of the settled hopper   1600-1700 kg/m^3 (physical tests 1680)
#   flow depth at U before impact        81 mm (+-20 %)
#   front velocity before impact         2.6 m/s (+-20 %)
#   Froude number                        3-4 (paper: "about four")
#   deadzone at 1.7 s                    bounded by the deflector tip (surface within 2 diameters of it)
# Further cases listed in CASES (file names under examples/ng2017, without .toml) run next from the
# same settled hopper, as the paper's study does.
#
# Usage: scripts/validate_flume.sh [OUT]     (default out/validate_flume; THREADS=N, CASES="...")
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-out/validate_flume}"
threads="${THREADS:-0}"
cmake --preset release >/dev/null
cmake --build --preset release --target talus
talus=build/release/talus
mkdir -p "$out"

# run DIR CONFIG [--set ...]: a rerun of this script goes on where it stopped: an interrupted case
# resumes from its checkpoint, a completed one is kept, anything else starts over.
run() {
  local dir=$1 cfg=$2
  shift 2
  if [[ -f $dir/checkpoint.bin ]]; then
    "$talus" run --resume "$dir" --threads "$threads"
  elif ! grep -q '"status": *"completed"' "$dir/summary.json" 2>/dev/null; then
    "$talus" run "$cfg" --out "$dir" --force --threads "$threads" "$@"
  fi
}
main=angle_A90-L07-H07
run "$out/$main" "examples/ng2017/$main.toml"
for c in ${CASES:-}; do
  run "$out/$c" "examples/ng2017/$c.toml" --set "flume.settled_state=\"$PWD/$out/$main/settled_state.csv\""
done

python3 - "$out/$main" <<'PY'
import csv, json, sys
run = sys.argv[1]
s = json.load(open(f"{run}/summary.json"))
g = s["geometry"]
delta = 2 * s["derived"]["max_radius_m"]
rows = []

def check(name, value, lo, hi, unit, paper):
    ok = value is not None and lo <= value <= hi
    rows.append((name, value, f"{lo:g} .. {hi:g}", unit, paper, "ok" if ok else "OFF"))
    return ok

good = True
good &= check("bulk density", s["bulk_density_kg_m3"], 1600, 1700, "kg/m^3", "1600-1700 (1680 measured)")
good &= check("flow depth at U", s["flow_depth_at_U_m"], 0.081 * 0.8, 0.081 * 1.2, "m", "0.081")
good &= check("front velocity", s["front_velocity_at_impact_m_s"], 2.6 * 0.8, 2.6 * 1.2, "m/s", "about 2.6")
good &= check("Froude number", s["froude_number"], 3.0, 4.0, "-", "about 4 (3-4)")
# Deadzone at 1.7 s: the surface height at the deflector tip's x, against the tip's height.
line = [(float(r["x_m"]), float(r["z_m"])) for r in csv.DictReader(open(f"{run}/deadzone_1.700.csv"))]
at_tip = None
for x, z in line:
    if abs(x - g["tip_x_m"]) <= delta:
        at_tip = z if at_tip is None else max(at_tip, z)
gap = None if at_tip is None else at_tip - g["tip_z_m"]
good &= check("deadzone surface - tip height at 1.7 s", gap, -2 * delta, 2 * delta, "m", "bounded by the tip")
print(f"{'quantity':40s} {'talus':>12s}  {'accepted':18s} {'unit':8s} paper")
for name, v, rng, unit, paper, verdict in rows:
    shown = "none" if v is None else f"{v:.4g}"
    print(f"{name:40s} {shown:>12s}  {rng:18s} {unit:8s} {paper}   {verdict}")
print(f"impact at {s['impact_time_s']} s after release (paper: about 0.44 s for 90 deg); "
      f"Savage number {s['savage_number']}; wall time {s['wall_time_s']:.0f} s")
sys.exit(0 if good else 1)
PY
