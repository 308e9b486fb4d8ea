#!/usr/bin/env bash
# The chute benchmark made large (bench/README.md): its 7,166 spheres tiled NX times along x and
# NY times along y (14 x 10: 1,003,240 spheres over 8.4 m x 0.667 m, periodic as the original),
# run by talus over 2 MPI ranks of 1 thread and by LIGGGHTS on 2 MPI ranks, from the same spheres,
# with the same contact law and time step. Prints particle-steps/s and each rank's peak memory.
# usage: bench/big_chute.sh [NX] [NY] [TIMED_STEPS] [TALUS_BINARY]
#   (WARM, default 200: the untimed steps before; RANKS, default 2)
source "$(dirname "$0")/common.sh"
nx=${1:-14} ny=${2:-10} steps=${3:-1000}
talus=${4:-$root/build/release/talus}
warm=${WARM:-200} ranks=${RANKS:-2}
require_talus "$talus"
for v in "$nx" "$ny" "$steps" "$warm" "$ranks"; do
  [[ $v =~ ^[1-9][0-9]*$ ]] || { echo "NX, NY, TIMED_STEPS, WARM and RANKS must be whole numbers >= 1 (got '$v')" >&2; exit 2; }
done
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

# The tiled spheres, for talus (CSV) and for LIGGGHTS (its data file), ids numbered tile by tile.
python3 - "$here" "$work" "$nx" "$ny" <<'PY'
import csv, sys
here, work, nx, ny = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
lx, ly = 0.6, 0.0667
rows = list(csv.DictReader(open(f"{here}/start.csv")))
with open(f"{work}/start.csv", "w") as f, open(f"{work}/atoms", "w") as a, open(f"{work}/vels", "w") as v:
    f.write("id,x_m,y_m,z_m,radius_m,vx_m_s,vy_m_s,vz_m_s\n")
    n = 0
    for i in range(nx):
        for j in range(ny):
            for r in rows:
                n += 1
                x, y = float(r["x_m"]) + i * lx, float(r["y_m"]) + j * ly
                f.write(f"{n},{x!r},{y!r},{r['z_m']},{r['radius_m']},{r['vx_m_s']},{r['vy_m_s']},{r['vz_m_s']}\n")
                a.write(f"{n} 1 {2 * float(r['radius_m'])!r} 2650 {x!r} {y!r} {r['z_m']}\n")
                v.write(f"{n} {r['vx_m_s']} {r['vy_m_s']} {r['vz_m_s']} 0 0 0\n")
with open(f"{work}/start.data", "w") as d:
    d.write(f"talus big chute benchmark ({nx} x {ny} tiles of bench/start.csv)\n\n{n} atoms\n2 atom types\n\n")
    d.write(f"0 {lx * nx!r} xlo xhi\n0 {ly * ny!r} ylo yhi\n-0.002 0.4 zlo zhi\n\nAtoms\n\n")
    d.write(open(f"{work}/atoms").read())
    d.write("\nVelocities\n\n")
    d.write(open(f"{work}/vels").read())
print(n, file=open(f"{work}/count", "w"))
PY
particles=$(cat "$work/count")
hi_x=$(python3 -c "print(repr(0.6 * $nx))") hi_y=$(python3 -c "print(repr(0.0667 * $ny))")
sed -e "s#^hi = \[0.6, 0.0667,#hi = [$hi_x, $hi_y,#" -e "s#^path = .*#path = \"$work/start.csv\"#" \
  -e "s#^steps = .*#steps = $((warm + steps))#" -e "s#^warmup_steps = .*#warmup_steps = $warm#" \
  "$here/chute.toml" >"$work/chute.toml"
grep -q "^hi = \[$hi_x, $hi_y," "$work/chute.toml" && grep -q "^warmup_steps = $warm" "$work/chute.toml" ||
  { echo "bench/chute.toml no longer has the lines this script edits (domain hi, insert path, steps)" >&2; exit 2; }

# Each rank's peak resident memory (GNU time around each rank's process).
peaks() { local m=(); for f in "$1".*; do m+=("$(($(cat "$f") / 1024)) MB"); done; echo "${m[*]}"; }
echo "talus: $particles spheres, $warm + $steps steps on $ranks ranks x 1 thread"
mpirun --oversubscribe --bind-to none -np "$ranks" sh -c \
  '/usr/bin/time -f %M -o "$0.$OMPI_COMM_WORLD_RANK" "$@"' "$work/talus_mem" \
  "$talus" -q run "$work/chute.toml" --threads 1 --out "$work/talus" >/dev/null
talus_rate=$(rate_of "$work/talus")
echo "talus: $talus_rate particle-steps/s; peak memory per rank: $(peaks "$work/talus_mem")"
python3 -c "import json;s=json.load(open('$work/talus/summary.json'));print('talus physics: KE', s['ke_translational_J'], 'J, mean vx', s['mean_vx_m_s'], 'm/s; ranks:', [(r['particles'], round(r['mpi_s'], 2)) for r in s['mpi_traffic']])"

if command -v liggghts >/dev/null; then
  mkdir -p "$work/lig" && cp "$here/liggghts/bench_chute.in" "$work/start.data" "$work/lig/"
  echo "LIGGGHTS: the same spheres, $warm + $steps steps on $ranks ranks"
  (cd "$work/lig" && mpirun --oversubscribe --bind-to none -np "$ranks" sh -c \
    '/usr/bin/time -f %M -o "$0.$OMPI_COMM_WORLD_RANK" "$@"' "$work/lig_mem" \
    liggghts -in bench_chute.in -var nwarm "$warm" -var nrun "$steps" >log 2>&1)
  loop=$(grep "Loop time" "$work/lig/log" | tail -1 | awk '{print $4}')
  lig_rate=$(python3 -c "print($particles * $steps / $loop)")
  echo "LIGGGHTS: $lig_rate particle-steps/s; peak memory per rank: $(peaks "$work/lig_mem")"
  echo "ratio talus / LIGGGHTS: $(python3 -c "print(round($talus_rate / $lig_rate, 2))")"
else
  echo "LIGGGHTS not installed (TALUS_WITH_LIGGGHTS=1 scripts/install-deps.sh): talus alone"
fi
echo "CPU: $(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc) vCPUs"
