#!/usr/bin/env bash
# Side-by-side chute benchmark (shared/bench/BENCH.md): talus on 1 and 2 threads and LIGGGHTS on 1
# and 2 MPI ranks (when installed: TALUS_WITH_LIGGGHTS=1 scripts/install-deps.sh), alternating, REPS
# repetitions each, in one invocation so that machine noise hits every code alike.
# usage: bench/compare.sh [REPS] [TALUS_BINARY]
# Prints a table of median particle-steps/s, peak memory, neighbour settings and, last,
#   ratio_1core=<talus 1 thread / LIGGGHTS 1 rank> ratio_2core=<talus 2 threads / LIGGGHTS 2 ranks>
source "$(dirname "$0")/common.sh"
reps=${1:-3}
talus=${2:-$root/build/release/talus}
require_talus "$talus"
have_liggghts=0
command -v liggghts >/dev/null && command -v mpirun >/dev/null && have_liggghts=1
particles=$(($(wc -l < "$shared/bench/start.csv") - 1))
timed_steps=20000

declare -A rate mem
run_talus() {  # threads rep
  local out="$work/talus_$1_$2"
  /usr/bin/time -f "%M" -o "$out.mem" "$talus" -q run "$here/chute.toml" --threads "$1" --out "$out" >/dev/null
  rate[talus_$1]+="$(rate_of "$out") "
  mem[talus_$1]+="$(cat "$out.mem") "
  python3 -c "import json;s=json.load(open('$out/summary.json'));print(s['ke_translational_J'],s['ke_rotational_J'],s['mean_vx_m_s'],s['neighbor_builds'])" > "$work/talus_$1.physics"
}
run_liggghts() {  # ranks rep
  local out="$work/lig_$1_$2"
  mkdir -p "$out" && cp "$shared/bench/liggghts/"* "$out/"
  (cd "$out" && /usr/bin/time -f "%M" -o mem mpirun --allow-run-as-root --oversubscribe -np "$1" liggghts -in bench_chute.in -var nrun $timed_steps > log 2>&1)
  local loop
  loop=$(grep "Loop time" "$out/log" | tail -1 | awk '{print $4}')
  rate[lig_$1]+="$(python3 -c "print($particles*$timed_steps/$loop)") "
  # GNU time's peak covers the largest process of the tree mpirun waits for (one rank)
  mem[lig_$1]+="$(cat "$out/mem") "
  grep -B1 "Loop time" "$out/log" | tail -2 | head -1 | awk '{print $4, $5, $6}' > "$work/lig_$1.physics"
}

for ((r = 1; r <= reps; r++)); do
  run_talus 1 $r
  ((have_liggghts)) && run_liggghts 1 $r
  run_talus 2 $r
  ((have_liggghts)) && run_liggghts 2 $r
done

printf '%-22s %16s %14s %s\n' "code" "particle-steps/s" "peak MB" "runs (particle-steps/s)"
for k in talus_1 talus_2 lig_1 lig_2; do
  [[ -n "${rate[$k]:-}" ]] || continue
  printf '%-22s %16.4g %14.1f %s\n' "$k" "$(median "${rate[$k]}")" "$(python3 -c "print($(median "${mem[$k]}")/1024)")" "${rate[$k]}"
done
echo "neighbour settings: talus skin 1 mm, rebuild when a particle moved > skin/2; LIGGGHTS skin 1 mm (bin), check every step"
echo "physics at step 22000 (KE_trans J, KE_rot J, mean vx m/s[, talus neighbour builds]):"
for k in talus_1 talus_2 lig_1 lig_2; do [[ -f "$work/$k.physics" ]] && echo "  $k: $(cat "$work/$k.physics")"; done
t1=$(median "${rate[talus_1]}"); t2=$(median "${rate[talus_2]}")
echo "talus 2 threads / 1 thread: $(python3 -c "print(round($t2/$t1,3))")"
if ((have_liggghts)); then
  l1=$(median "${rate[lig_1]}"); l2=$(median "${rate[lig_2]}")
  echo "ratio_1core=$(python3 -c "print(round($t1/$l1,3))") ratio_2core=$(python3 -c "print(round($t2/$l2,3))")"
else
  echo "ratio_1core=nan ratio_2core=nan (LIGGGHTS not installed: TALUS_WITH_LIGGGHTS=1 scripts/install-deps.sh)"
fi
