#!/usr/bin/env bash
# What two threads give against one as each thread's share grows and its edges stay the same.
# The chute (bench/chute.toml) and the chute COPIES times as long: start.csv repeated along x every
# 0.6 m in a box periodic at 0.6 COPIES m, so the same bed, the same cross-section, and so the same
# two share boundaries (the threads' shares are slabs along x), with COPIES times the spheres
# between them. A cost that each step pays whatever the share holds (the two meetings of a step,
# the lines the shares pass each other at their edges) weighs COPIES times less in the long chute.
# Alternating, REPS rounds of: chute 1 thread, chute 2 threads, long 1 thread, long 2 threads.
# usage: bench/lengths.sh [REPS] [COPIES] [TALUS_BINARY]
# Prints the medians and, last,
#   chute_2_over_1=<x> long_2_over_1=<y> fixed_us=<f> fixed_share=<s>
# where, from step time = (1 thread's step / 2) (1 + a) + fixed on 2 threads at both lengths,
# fixed_us is the fixed cost of a 2-thread step in microseconds and fixed_share its share of the
# chute's 2-thread step (a, the part that grows with the share, follows from the same two rates).
source "$(dirname "$0")/common.sh"
reps=${1:-3}
copies=${2:-4}
talus=${3:-$root/build/release/talus}
require_talus "$talus"
[[ "$reps" =~ ^[0-9]+$ ]] && ((reps >= 1)) ||
  { echo "REPS must be a whole number of at least 1 (got '$reps')" >&2; exit 2; }
[[ "$copies" =~ ^[0-9]+$ ]] && ((copies >= 2)) ||
  { echo "COPIES must be a whole number of at least 2 (got '$copies')" >&2; exit 2; }

python3 - "$here/start.csv" "$work/long.csv" "$copies" <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
head, body, copies = rows[0], rows[1:], int(sys.argv[3])
x, ident = head.index("x_m"), head.index("id")
with open(sys.argv[2], "w", newline="") as f:
    out = csv.writer(f)
    out.writerow(head)
    for k in range(copies):
        for n, r in enumerate(body):
            r = list(r)
            r[ident] = str(k * len(body) + n + 1)
            r[x] = repr(float(r[x]) + 0.6 * k)
            out.writerow(r)
PY
long_x=$(python3 -c "print(0.6 * $copies)")
chute_variant "$long_x" "$work/long.csv" "$work/long.toml"

declare -A rate
for ((r = 1; r <= reps; r++)); do
  for c in chute long; do
    cfg="$here/chute.toml"
    [[ $c == long ]] && cfg="$work/long.toml"
    for n in 1 2; do
      rm -rf "$work/$c$n"  # talus refuses to overwrite a run
      "$talus" -q run "$cfg" --threads "$n" --out "$work/$c$n" >/dev/null
      rate[$c$n]+="$(rate_of "$work/$c$n") "
    done
  done
done

printf '%-34s %16s %s\n' "run" "particle-steps/s" "runs"
for k in chute1 chute2 long1 long2; do
  case $k in
    chute1) name="chute, 1 thread" ;; chute2) name="chute, 2 threads" ;;
    long1) name="long chute ($copies x), 1 thread" ;; long2) name="long chute ($copies x), 2 threads" ;;
  esac
  printf '%-34s %16.4g %s\n' "$name" "$(median "${rate[$k]}")" "${rate[$k]}"
done
n=$(python3 -c "import csv;print(sum(1 for _ in csv.reader(open('$here/start.csv'))) - 1)")
python3 - "$n" "$copies" "$(median "${rate[chute1]}")" "$(median "${rate[chute2]}")" \
  "$(median "${rate[long1]}")" "$(median "${rate[long2]}")" <<'PY'
import sys
n, c = int(sys.argv[1]), int(sys.argv[2])
r1, r2, l1, l2 = map(float, sys.argv[3:])
# step times in seconds: T2 = T1 (1 + a) / 2 + fixed at both lengths; two equations, two unknowns
t1, t2, u1, u2 = n / r1, n / r2, c * n / l1, c * n / l2
a = 2 * (u2 - t2) / (u1 - t1) - 1
fixed = t2 - t1 * (1 + a) / 2
print(f"chute_2_over_1={r2 / r1:.3f} long_2_over_1={l2 / l1:.3f} fixed_us={fixed * 1e6:.2f} "
      f"fixed_share={fixed / t2:.3f} a={a:.3f}")
PY
