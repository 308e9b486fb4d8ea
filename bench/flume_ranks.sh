#!/usr/bin/env bash
# The flume workload (bench/flume.toml: 22,500 spheres, half-width A90-L07-H07) on one process of 1
# and of 2 threads and on 2 MPI ranks of 1 thread, alternating, from one settled hopper: the tilt
# and FLOW seconds of flow after the gate opens (the mass moves from the hopper to the deposit, and
# the cuts between the ranks follow it: neighbor.balance_every). Prints particle-steps/s (the
# summary's, over the flow system's timed steps), the wall time, the ranks' balance, and checks
# that all runs wrote the same timeseries.csv.
# Each repetition also runs two copies of the 1-thread run at once, pinned one to each vCPU: the
# same work twice with nothing shared and no meeting between them. Their rates together over one
# copy alone is what two cores of this host give this workload at that moment (the load of the
# host moves each vCPU's speed; bench/ceiling.sh does the same for the chute): 2 ranks and
# 2 threads against one thread are read beside it (`copies_over_1thread`). A copy holds the whole
# case, twice a rank's share, so a rank may fit the caches better and pass it.
# usage: bench/flume_ranks.sh [REPS] [FLOW_SECONDS] [TALUS_BINARY]
source "$(dirname "$0")/common.sh"
reps=${1:-1} flow=${2:-0.3}
talus=${3:-$root/build/release/talus}
require_talus "$talus"
command -v taskset >/dev/null || { echo "taskset not found (Debian package util-linux)" >&2; exit 2; }
(($(nproc) >= 2)) || { echo "needs 2 vCPUs (nproc: $(nproc))" >&2; exit 2; }
check_flume_args "$reps" "$flow"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

# The settled hopper, once (2 threads; or SETTLED=<a settled_state.csv of bench/flume.toml>): the
# fill stops where the flow would begin.
settled=${SETTLED:-$work/fill/settled_state.csv}
[[ -n ${SETTLED:-} ]] ||
  "$talus" -q run "$here/flume.toml" --threads 2 --out "$work/fill" --set flume.flow_duration=0.001 >/dev/null 2>&1
[[ -s $settled ]] || { echo "the fill wrote no settled_state.csv" >&2; exit 1; }
sets=(--set "flume.settled_state=$settled" --set "flume.flow_duration=$flow")

declare -A rate wall
run() {  # name rep threads [launcher...]
  local name=$1 rep=$2 threads=$3 out=$work/$1_$2
  shift 3
  "$@" "$talus" -q run "$here/flume.toml" "${sets[@]}" --threads "$threads" --out "$out" >/dev/null
  rate[$name]+="$(rate_of "$out") "
  wall[$name]+="$(python3 -c "import json;print(round(json.load(open('$out/summary.json'))['wall_time_s'],1))") "
  cmp -s "$out/timeseries.csv" "$work/thread1_1/timeseries.csv" ||
    { echo "FAIL: $name (repetition $rep) wrote another timeseries.csv than one thread" >&2; exit 1; }
}
copies() {  # rep: two 1-thread runs at once, one on each vCPU
  local c out
  for c in 0 1; do
    out=$work/copy${c}_$1
    taskset -c $c "$talus" -q run "$here/flume.toml" "${sets[@]}" --threads 1 --out "$out" >/dev/null &
  done
  wait
  for c in 0 1; do
    out=$work/copy${c}_$1
    cmp -s "$out/timeseries.csv" "$work/thread1_1/timeseries.csv" ||
      { echo "FAIL: copy $c (repetition $1) wrote another timeseries.csv than one thread" >&2; exit 1; }
  done
  rate[copies]+="$(python3 -c "print($(rate_of "$work/copy0_$1") + $(rate_of "$work/copy1_$1"))") "
  wall[copies]+="$(python3 -c "import json;print(round(max(json.load(open('$work/copy%d_$1/summary.json' % c))['wall_time_s'] for c in (0, 1)),1))") "
}
for ((r = 1; r <= reps; r++)); do
  run thread1 $r 1
  run thread2 $r 2
  run mpi2 $r 1 mpirun --oversubscribe --bind-to none -np 2
  copies $r
done
echo "CPU: $(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc) vCPUs; flow $flow s after the gate, from one settled hopper"
printf '%-10s %16s %s\n' run "particle-steps/s" "wall s (each repetition)"
for k in thread1 thread2 mpi2 copies; do printf '%-10s %16.4g %s\n' $k "$(median "${rate[$k]}")" "${wall[$k]}"; done
python3 -c "import json;s=json.load(open('$work/mpi2_$reps/summary.json'));print('2 ranks: balance', s['mpi_balance'], 'particles', [r['particles'] for r in s['mpi_traffic']], 'slabs', [r['slab_x_m'] for r in s['mpi_traffic']])"
t1=$(median "${rate[thread1]}") t2=$(median "${rate[thread2]}") m2=$(median "${rate[mpi2]}") c2=$(median "${rate[copies]}")
echo "mpi2_over_1thread=$(python3 -c "print(round($m2/$t1,3))") mpi2_over_2threads=$(python3 -c "print(round($m2/$t2,3))") threads2_over_1=$(python3 -c "print(round($t2/$t1,3))")"
echo "copies_over_1thread=$(python3 -c "print(round($c2/$t1,3))") mpi2_over_copies=$(python3 -c "print(round($m2/$c2,3))") (copies: the two 1-thread copies' rates together)"
echo "all runs: the same timeseries.csv"
