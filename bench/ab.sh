#!/usr/bin/env bash
# A/B of talus builds (or SIMD targets) on the chute benchmark: each variant on 1 and 2 threads,
# alternating within every repetition, the one-thread runs pinned to one vCPU (BENCH_CPU, default
# 0) as in compare.sh. A build from before --simd runs too (give it no target).
# usage: bench/ab.sh REPS NAME=BINARY[:SIMD] NAME=BINARY[:SIMD] ...
#   e.g. bench/ab.sh 5 old=/tmp/old/talus new=build/release/talus new_avx2=build/release/talus:avx2
# Prints each variant's median particle-steps/s and phase times on 1 and 2 threads, and its
# physics at the end (the same bits for every variant of one engine).
source "$(dirname "$0")/common.sh"
reps=${1:-}
[[ $reps =~ ^[1-9][0-9]*$ ]] || { echo "REPS = '$reps' (expected a whole number >= 1); usage: $0 REPS NAME=BINARY[:SIMD] ..." >&2; exit 2; }
shift
(($# >= 1)) || { echo "usage: $0 REPS NAME=BINARY[:SIMD] ..." >&2; exit 2; }
names=()
declare -A bin simd rate
for v in "$@"; do
  [[ $v == *=* ]] || { echo "variant '$v' (expected NAME=BINARY[:SIMD])" >&2; exit 2; }
  name=${v%%=*} rest=${v#*=}
  bin[$name]=${rest%%:*}
  simd[$name]=$([[ $rest == *:* ]] && echo "${rest#*:}" || true)
  require_talus "${bin[$name]}"
  names+=("$name")
done
cpu=${BENCH_CPU:-0}
for ((r = 1; r <= reps; r++)); do
  for threads in 1 2; do
    for name in "${names[@]}"; do
      out="$work/${name}_${threads}_$r" flag=() pin=()
      [[ -n ${simd[$name]} ]] && flag=(--simd "${simd[$name]}")
      [[ $threads == 1 ]] && command -v taskset >/dev/null && pin=(taskset -c "$cpu")
      "${pin[@]}" "${bin[$name]}" -q "${flag[@]}" run "$here/chute.toml" --threads $threads --out "$out" >/dev/null
      rate[${name}_$threads]+="$(rate_of "$out") "
    done
  done
done
echo "CPU: $(lscpu | sed -n 's/^Model name: *//p' | head -1); one-thread runs pinned to vCPU $cpu"
printf '%-14s %8s %16s  %s\n' variant threads "particle-steps/s" "phases of the median run (s) / physics"
for name in "${names[@]}"; do
  for threads in 1 2; do
    med=$(median "${rate[${name}_$threads]}")
    # the run closest to the median, for its phase timers
    best=$(for ((r = 1; r <= reps; r++)); do echo "$(python3 -c "print(abs($(rate_of "$work/${name}_${threads}_$r") - $med))") $r"; done | sort -g | head -1 | cut -d' ' -f2)
    python3 - "$work/${name}_${threads}_$best/summary.json" "$name" "$threads" "$med" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
t = " ".join(f"{k} {v:.3f}" for k, v in s["timers_s"].items() if k != "output")
print(f"{sys.argv[2]:<14} {sys.argv[3]:>8} {float(sys.argv[4]):16.4g}  {t} / {s.get('simd_target', '?')} "
      f"KE {s['ke_translational_J']!r} J, builds {s['neighbor_builds']}")
PY
  done
done
