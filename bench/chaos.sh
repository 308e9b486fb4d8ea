#!/usr/bin/env bash
# How chaotic the chute benchmark's end state is: the same run (bench/chute.toml, 2 threads) from
# starting positions moved by a few 1e-12 m, x of the i-th sphere of start.csv plus
# eps * ((7919 i) mod 13 - 6) for each eps given. The spread of the results at step 22,000 is the
# least tolerance that a comparison with another code (LIGGGHTS, bench/compare.sh) can use.
# usage: bench/chaos.sh [EPS ...] (default: 1e-12 -1e-12 3e-12 -3e-12 5e-12)
# Prints, per run, eps, translational KE (J), rotational KE (J), mean vx (m/s); then min, max and
# the peak-to-peak spread of each relative to their mean.
source "$(dirname "$0")/common.sh"
talus=${TALUS:-$root/build/release/talus}
require_talus "$talus"
(($# > 0)) || set -- 1e-12 -1e-12 3e-12 -3e-12 5e-12
for eps in "$@"; do
  python3 - "$here/start.csv" "$work/start_$eps.csv" "$eps" <<'PY'
import csv, sys
src, dst, eps = sys.argv[1], sys.argv[2], float(sys.argv[3])
with open(src) as f, open(dst, "w", newline="") as g:
    rows = csv.reader(f)
    out = csv.writer(g)
    out.writerow(next(rows))
    for i, row in enumerate(rows):
        row[1] = repr(float(row[1]) + eps * ((7919 * i) % 13 - 6))
        out.writerow(row)
PY
  sed "s|^path = .*|path = \"$work/start_$eps.csv\"|" "$here/chute.toml" > "$work/chute_$eps.toml"
  rm -rf "$work/run_$eps"  # talus refuses to overwrite a run
  "$talus" -q run "$work/chute_$eps.toml" --threads 2 --out "$work/run_$eps" >/dev/null
  python3 -c "import json;s=json.load(open('$work/run_$eps/summary.json'));print('$eps',s['ke_translational_J'],s['ke_rotational_J'],s['mean_vx_m_s'])" | tee -a "$work/results"
done
python3 - "$work/results" <<'PY'
import sys
rows = [list(map(float, line.split()[1:])) for line in open(sys.argv[1])]
for k, name in enumerate(["KE_trans", "KE_rot", "mean_vx"]):
    col = [r[k] for r in rows]
    mean = sum(col) / len(col)
    print(f"{name}: min {min(col):.8g} max {max(col):.8g} spread {100 * (max(col) - min(col)) / mean:.3g} % of the mean")
PY
