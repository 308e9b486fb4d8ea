#!/usr/bin/env bash
# The flume workload (bench/flume.toml: 22,500 spheres, half-width A90-L07-H07) side by side:
# talus on 2 MPI ranks of 1 thread and on one process of 2 threads, LIGGGHTS 3.8 on 2 MPI ranks
# (bench/liggghts/flume/bench_flume.in), from one settled hopper, alternating, REPS repetitions.
# usage: bench/flume_compare.sh [REPS] [FLOW_SECONDS] [TALUS_BINARY]
#   SETTLED=<settled_state.csv of bench/flume.toml>: start from it (default: talus's fill makes
#     one first, several minutes)
#   LIG_YSLABS=0: leave out LIGGGHTS on 2 ranks in slabs across the width (processors 1 2 1)
#   LIG_XSLABS=0: leave out LIGGGHTS on 2 ranks in slabs along x (processors * 1 1, its longest
#     run: ratio_2rank is then not printed)
#   LIG1=1: LIGGGHTS on 1 rank too (about as long as its 2 ranks in slabs along x)
#
# The span timed, the same in both codes: the whole flow system from the settled hopper, i.e. the
# tilt (tilt_duration / dt = 40,000 steps), the hold (20,000) and FLOW_SECONDS / dt steps after
# the gate's removal; particle-steps/s = particles x those steps / their wall-clock seconds.
#   talus: summary.json particle_steps_per_s = the particles inserted (22,500) x timed_steps /
#     timed_phase_s (src/scenario/flume_run.cpp, runner.cpp): the flow system's loop from its
#     first step to the end of the run, with its outputs on the way (timeseries.csv every 0.01 s,
#     VTK every 0.02 s, the final state and pictures); reading the settled state and building the
#     system come before it.
#   LIGGGHTS: the sum of atoms x steps over the sum of "Loop time" of bench_flume.in's three runs
#     (tilt, hold, flow), thermo every 0.01 s; reading the data and the meshes and each run's
#     setup come outside them.
# Prints the CPU, a table of median particle-steps/s with each run's timed and wall seconds,
# ratio_2rank=<talus 2 ranks / LIGGGHTS 2 ranks (slabs along x, as talus's)> and, with the y
# slabs, ratio_2rank_yslabs=<talus 2 ranks / LIGGGHTS 2 ranks in y slabs>, then the physics
# check: both codes' kinetic energy, mean x, flow front and particles past the gate and the
# barrier at the end of the flow (bench/liggghts/flume/physics.py).
source "$(dirname "$0")/common.sh"
reps=${1:-1} flow=${2:-0.3}
talus=${3:-$root/build/release/talus}
require_talus "$talus"
check_flume_args "$reps" "$flow"
if ! command -v liggghts >/dev/null || ! command -v mpirun >/dev/null; then
  echo "needs liggghts and mpirun (TALUS_WITH_LIGGGHTS=1 scripts/install-deps.sh)" >&2; exit 2
fi
"$talus" --version | grep -q "mpi: yes" || { echo "$talus is built without MPI" >&2; exit 2; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
lig=$here/liggghts/flume
yslabs=${LIG_YSLABS:-1} xslabs=${LIG_XSLABS:-1} lig1=${LIG1:-0}
for v in LIG_YSLABS=$yslabs LIG_XSLABS=$xslabs LIG1=$lig1; do
  [[ ${v#*=} =~ ^[01]$ ]] || { echo "${v%%=*} = '${v#*=}' (expected 0 or 1)" >&2; exit 2; }
done
((xslabs || yslabs)) || { echo "LIG_XSLABS=0 and LIG_YSLABS=0 leave no LIGGGHTS run on 2 ranks" >&2; exit 2; }
start_s=$(date +%s)
skin=$("$talus" check "$here/flume.toml" | sed -n 's/^skin: \([0-9.e+-]*\) m$/\1/p')
[[ -n $skin ]] || { echo "talus check printed no skin" >&2; exit 1; }

# The settled hopper, once (2 threads; or SETTLED=...): the fill stops where the flow would begin.
settled=${SETTLED:-$work/fill/settled_state.csv} fill_note="given: $settled"
if [[ -z ${SETTLED:-} ]]; then
  "$talus" -q run "$here/flume.toml" --threads 2 --out "$work/fill" --set flume.flow_duration=0.001 >/dev/null 2>&1
  fill_note="made by talus's fill (2 threads) in $(($(date +%s) - start_s)) s"
fi
[[ -s $settled ]] || { echo "no settled state at $settled" >&2; exit 1; }
settled=$(cd "$(dirname "$settled")" && pwd)/$(basename "$settled")
sets=(--set "flume.settled_state=$settled" --set "flume.flow_duration=$flow")

declare -A rate timed wall
seconds_since() { python3 -c "import sys,time;print(round(time.time()-float(sys.argv[1]),1))" "$1"; }
run_talus() {  # name rep threads [launcher...]
  local name=$1 threads=$3 out=$work/$1_$2 t0
  shift 3
  t0=$(date +%s.%N)
  "$@" "$talus" -q run "$here/flume.toml" "${sets[@]}" --threads "$threads" --out "$out" >/dev/null
  wall[$name]+="$(seconds_since "$t0") "
  rate[$name]+="$(rate_of "$out") "
  timed[$name]+="$(python3 -c "import json;print(round(json.load(open('$out/summary.json'))['timed_phase_s'],1))") "
}
# The LIGGGHTS input's files, from the first talus run (its walls and resolved configuration)
# and the settled hopper; the flow steps as many as talus took after the release.
prepare_liggghts() {  # talus_run_dir
  python3 "$lig/prepare.py" "$1" "$settled" "$skin" "$work/lig" >/dev/null
  cp "$lig/bench_flume.in" "$work/lig/"
  read -r total_steps flow_steps dt < <(python3 -c "
import json, tomllib
c = tomllib.load(open('$1/config.resolved.toml', 'rb'))
dt, f = c['simulation']['time_step'], c['flume']
n = json.load(open('$1/summary.json'))['timed_steps']
print(n, n - round(f['tilt_duration'] / dt) - round(f['tilt_hold'] / dt), dt)")
}
run_liggghts() {  # name rep ranks px py
  local name=$1 out=$work/$1_$2 t0 lrate ltimed
  mkdir -p "$out" && cp "$work/lig/"* "$out/"
  t0=$(date +%s.%N)
  (cd "$out" && mpirun --allow-run-as-root --oversubscribe --bind-to none -np "$3" liggghts -in bench_flume.in \
    -log none -var flow_steps "$flow_steps" -var px "$4" -var py "$5" >log 2>&1) ||
    { tail -5 "$out/log" >&2; echo "LIGGGHTS failed ($name, repetition $2)" >&2; exit 1; }
  wall[$name]+="$(seconds_since "$t0") "
  # "Loop time of X on N procs for S steps with A atoms", one line per run
  read -r lrate ltimed < <(python3 -c "
import re, sys
runs = re.findall(r'Loop time of (\S+) on \d+ procs for (\d+) steps with (\d+) atoms', open(sys.argv[1]).read())
assert len(runs) == 3, runs
s = sum(float(x) for x, _, _ in runs)
print(sum(int(n) * int(a) for _, n, a in runs) / s, round(s, 1))" "$out/log")
  rate[$name]+="$lrate " timed[$name]+="$ltimed "
}

for ((r = 1; r <= reps; r++)); do
  run_talus talus_mpi2 $r 1 mpirun --oversubscribe --bind-to none -np 2
  ((r > 1)) || prepare_liggghts "$work/talus_mpi2_1"
  if ((xslabs)); then run_liggghts lig_2 $r 2 '*' 1; fi
  run_talus talus_thr2 $r 2
  if ((yslabs)); then run_liggghts lig_2y $r 2 1 2; fi
  if ((lig1)); then run_liggghts lig_1 $r 1 1 1; fi
done

echo "CPU: $(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc) vCPUs"
echo "flow $flow s after the gate: $total_steps steps from the settled hopper (tilt, hold, $flow_steps of flow; dt $dt s), $reps repetition(s); settled hopper $fill_note"
printf '%-34s %16s %s\n' run "particle-steps/s" "timed s | wall s (each repetition)"
declare -A what=([talus_mpi2]="talus, 2 MPI ranks x 1 thread" [talus_thr2]="talus, 1 process x 2 threads"
  [lig_2]="LIGGGHTS, 2 ranks (x slabs)" [lig_2y]="LIGGGHTS, 2 ranks (y slabs)" [lig_1]="LIGGGHTS, 1 rank")
for k in talus_mpi2 talus_thr2 lig_2 lig_2y lig_1; do
  [[ -n ${rate[$k]:-} ]] || continue
  printf '%-34s %16.4g %s| %s\n' "${what[$k]}" "$(median "${rate[$k]}")" "${timed[$k]}" "${wall[$k]}"
done
python3 -c "import json;s=json.load(open('$work/talus_mpi2_$reps/summary.json'));print('talus 2 ranks: balance', s['mpi_balance'], 'particles', [r['particles'] for r in s['mpi_traffic']], 'slabs', [r['slab_x_m'] for r in s['mpi_traffic']])"
for k in lig_2 lig_2y; do
  [[ -f $work/${k}_$reps/log ]] || continue
  echo "LIGGGHTS ${what[$k]#LIGGGHTS, }: atoms per rank at the end (ave max min): $(grep -a '^Nlocal:' "$work/${k}_$reps/log" | tail -1 | awk '{print $2, $4, $6}')"
done
m2=$(median "${rate[talus_mpi2]}") line=""
if ((xslabs)); then
  l2=$(median "${rate[lig_2]}")
  line+="ratio_2rank=$(python3 -c "print(round($m2/$l2,3))") "
  line+="talus_2threads_over_lig_2rank=$(python3 -c "print(round($(median "${rate[talus_thr2]}")/$l2,3))") "
fi
((yslabs)) && line+="ratio_2rank_yslabs=$(python3 -c "print(round($m2/$(median "${rate[lig_2y]}"),3))")"
echo "$line"
ligs=()
((xslabs)) && ligs+=("lig_2=$work/lig_2_$reps")
((yslabs)) && ligs+=("lig_2y=$work/lig_2y_$reps")
((lig1)) && ligs+=("lig_1=$work/lig_1_$reps")
python3 "$lig/physics.py" "$work/talus_mpi2_$reps" "${ligs[@]}"
echo "end to end: $(($(date +%s) - start_s)) s"
