#!/usr/bin/env bash
# Side-by-side chute benchmark (bench/README.md): talus on 1 and 2 threads and on 2 MPI ranks of
# 1 thread (a build with MPI), and LIGGGHTS on 1 and 2 MPI ranks (when installed:
# TALUS_WITH_LIGGGHTS=1 scripts/install-deps.sh), alternating, REPS repetitions each, in one
# invocation so that machine noise hits every code alike.
# usage: bench/compare.sh [REPS] [TALUS_BINARY] [SIMD...]
#   SIMD: one or more targets of `talus --version` (default: best, the widest), each run in turn
#   within every repetition, e.g. `bench/compare.sh 5 build/release/talus avx512 avx2`.
# The 1-thread and 1-rank runs are pinned to one vCPU (BENCH_CPU, default 0): a shared host runs
# its vCPUs at different speeds at times, and both codes then meet the same one.
# Prints the CPU, a table of median particle-steps/s and peak memory, the physics at the end and,
# last, for each target:
#   ratio_1core=<talus 1 thread / LIGGGHTS 1 rank> ratio_2core=<talus 2 threads / LIGGGHTS 2 ranks>
#   mpi2_over_1thread=<talus 2 ranks / 1 thread> mpi2_over_2threads=<talus 2 ranks / 2 threads>
#   ratio_2rank=<talus 2 ranks / LIGGGHTS 2 ranks>
source "$(dirname "$0")/common.sh"
reps=${1:-3}
talus=${2:-$root/build/release/talus}
targets=("${@:3}")
((${#targets[@]})) || targets=(best)
require_talus "$talus"
[[ $reps =~ ^[1-9][0-9]*$ ]] || { echo "REPS = '$reps' (expected a whole number >= 1)" >&2; exit 2; }
for simd in "${targets[@]}"; do
  # (best passes no flag: a build from before the flag runs too, for an A/B)
  [[ $simd == best ]] || "$talus" -q --simd "$simd" check "$here/chute.toml" >/dev/null || exit 2
done
have_liggghts=0
command -v liggghts >/dev/null && command -v mpirun >/dev/null && have_liggghts=1
particles=$(($(wc -l < "$here/start.csv") - 1))
timed_steps=20000

cpu=${BENCH_CPU:-0}
pin() {  # threads: the command prefix that pins a one-thread run
  if [[ $1 == 1 ]] && command -v taskset >/dev/null; then echo "taskset -c $cpu"; fi
}
declare -A rate mem
run_talus() {  # target threads rep
  local out="$work/talus_$1_$2_$3" flag=()
  [[ $1 == best ]] || flag=(--simd "$1")
  # shellcheck disable=SC2046
  /usr/bin/time -f "%M" -o "$out.mem" $(pin "$2") "$talus" -q "${flag[@]}" run "$here/chute.toml" --threads "$2" --out "$out" >/dev/null
  rate[talus_$1_$2]+="$(rate_of "$out") "
  mem[talus_$1_$2]+="$(cat "$out.mem") "
  python3 -c "import json;s=json.load(open('$out/summary.json'));print(s.get('simd_target','?'),s['ke_translational_J'],s['ke_rotational_J'],s['mean_vx_m_s'],s['neighbor_builds'])" > "$work/talus_$1_$2.physics"
}
have_mpi=0
command -v mpirun >/dev/null && "$talus" --version | grep -q "mpi: yes" && have_mpi=1
run_talus_mpi() {  # target rep: 2 ranks of 1 thread
  local out="$work/talus_$1_mpi2_$2" flag=()
  [[ $1 == best ]] || flag=(--simd "$1")
  OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 /usr/bin/time -f "%M" -o "$out.mem" \
    mpirun --oversubscribe --bind-to none -np 2 "$talus" -q "${flag[@]}" run "$here/chute.toml" --threads 1 --out "$out" >/dev/null
  rate[talus_$1_mpi2]+="$(rate_of "$out") "
  mem[talus_$1_mpi2]+="$(cat "$out.mem") "
}
run_liggghts() {  # ranks rep
  local out="$work/lig_$1_$2"
  mkdir -p "$out" && cp "$here/liggghts/bench_chute.in" "$here/liggghts/start.data" "$out/"
  # shellcheck disable=SC2046
  (cd "$out" && /usr/bin/time -f "%M" -o mem $(pin "$1") mpirun --allow-run-as-root --oversubscribe --bind-to none -np "$1" liggghts -in bench_chute.in -var nrun $timed_steps > log 2>&1)
  local loop
  loop=$(grep "Loop time" "$out/log" | tail -1 | awk '{print $4}')
  rate[lig_$1]+="$(python3 -c "print($particles*$timed_steps/$loop)") "
  # GNU time's peak covers the largest process of the tree mpirun waits for (one rank)
  mem[lig_$1]+="$(cat "$out/mem") "
  grep -B1 "Loop time" "$out/log" | tail -2 | head -1 | awk '{print $4, $5, $6}' > "$work/lig_$1.physics"
}

for ((r = 1; r <= reps; r++)); do
  for threads in 1 2; do
    for simd in "${targets[@]}"; do run_talus "$simd" $threads $r; done
    ((have_liggghts)) && run_liggghts $threads $r
  done
  if ((have_mpi)); then for simd in "${targets[@]}"; do run_talus_mpi "$simd" $r; done; fi
done

echo "one-thread runs pinned: $( [[ -n $(pin 1) ]] && echo "to vCPU $cpu" || echo "no (taskset missing)")"
echo "CPU: $(lscpu | sed -n 's/^Model name: *//p' | head -1); AVX-512: $(grep -q avx512f /proc/cpuinfo && echo yes || echo no); AVX2: $(grep -q avx2 /proc/cpuinfo && echo yes || echo no)"
keys=()
for simd in "${targets[@]}"; do keys+=("talus_${simd}_1" "talus_${simd}_2" "talus_${simd}_mpi2"); done
keys+=(lig_1 lig_2)
printf '%-22s %16s %14s %s\n' "code" "particle-steps/s" "peak MB" "runs (particle-steps/s)"
for k in "${keys[@]}"; do
  [[ -n "${rate[$k]:-}" ]] || continue
  printf '%-22s %16.4g %14.1f %s\n' "$k" "$(median "${rate[$k]}")" "$(python3 -c "print($(median "${mem[$k]}")/1024)")" "${rate[$k]}"
done
echo "neighbour settings: talus skin 1 mm, rebuild when a particle moved > skin/2; LIGGGHTS skin 1 mm (bin), check every step"
echo "physics at step 22000 ([talus SIMD target,] KE_trans J, KE_rot J, mean vx m/s[, talus neighbour builds]):"
for k in "${keys[@]}"; do [[ -f "$work/$k.physics" ]] && echo "  $k: $(cat "$work/$k.physics")"; done
for simd in "${targets[@]}"; do
  t1=$(median "${rate[talus_${simd}_1]}"); t2=$(median "${rate[talus_${simd}_2]}")
  line="$simd: talus 2 threads / 1 thread: $(python3 -c "print(round($t2/$t1,3))")"
  if ((have_liggghts)); then
    l1=$(median "${rate[lig_1]}"); l2=$(median "${rate[lig_2]}")
    line+=" ratio_1core=$(python3 -c "print(round($t1/$l1,3))") ratio_2core=$(python3 -c "print(round($t2/$l2,3))")"
  else
    line+=" ratio_1core=nan ratio_2core=nan (LIGGGHTS not installed: TALUS_WITH_LIGGGHTS=1 scripts/install-deps.sh)"
  fi
  if ((have_mpi)); then
    m2=$(median "${rate[talus_${simd}_mpi2]}")
    line+=" mpi2_over_1thread=$(python3 -c "print(round($m2/$t1,3))") mpi2_over_2threads=$(python3 -c "print(round($m2/$t2,3))")"
    ((have_liggghts)) && line+=" ratio_2rank=$(python3 -c "print(round($m2/$l2,3))")"
  fi
  echo "$line"
done
