#!/usr/bin/env bash
# What two cores of this machine give the chute benchmark at the moment, and how much of it talus's
# two threads get. The host's load moves the speed of each vCPU from minute to minute, so the
# "2 threads / 1 thread" of bench/compare.sh is only meaningful beside what the same two vCPUs
# could give at the same time. Alternating, REPS rounds of:
#   - the chute (bench/chute.toml) on 1 thread, and on 2 threads;
#   - two processes at once, pinned one to each vCPU, each running the chute's first half (the
#     spheres of start.csv with x < 0.2915 m in a box periodic at 0.3 m: 3,493 spheres, one
#     thread's share, with no sphere touching its own image across the new seam): the same work
#     split in two with nothing shared and no meeting between them.
# usage: bench/ceiling.sh [REPS] [TALUS_BINARY]
# Prints the medians and, last,
#   halves=<the two halves' rates together / the chute on 1 thread> of_halves=<the chute on 2 threads / the halves together>
# `halves` is the most that 2 threads against 1 could be on this host then (more than 2 where a
# half fits a core's cache better than the whole); `of_halves` is the share of it that the
# threads get, the rest going to what they pass between them each step.
source "$(dirname "$0")/common.sh"
reps=${1:-3}
talus=${2:-$root/build/release/talus}
require_talus "$talus"
command -v taskset >/dev/null || { echo "taskset not found (Debian package util-linux)" >&2; exit 2; }
(($(nproc) >= 2)) || { echo "needs 2 vCPUs (nproc: $(nproc))" >&2; exit 2; }

# The half: its spheres, and the chute's configuration with the box and the file changed.
python3 - "$here/start.csv" "$work/half.csv" <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
x = rows[0].index("x_m")
with open(sys.argv[2], "w", newline="") as f:
    csv.writer(f).writerows([rows[0]] + [r for r in rows[1:] if float(r[x]) < 0.3 - 0.0085])
PY
chute_variant 0.3 "$work/half.csv" "$work/half.toml"

declare -A rate
for ((r = 1; r <= reps; r++)); do
  rm -rf "$work/one" "$work/two" "$work/h0" "$work/h1"  # talus refuses to overwrite a run
  "$talus" -q run "$here/chute.toml" --threads 1 --out "$work/one" >/dev/null
  rate[one]+="$(rate_of "$work/one") "
  "$talus" -q run "$here/chute.toml" --threads 2 --out "$work/two" >/dev/null
  rate[two]+="$(rate_of "$work/two") "
  taskset -c 0 "$talus" -q run "$work/half.toml" --threads 1 --out "$work/h0" >/dev/null &
  taskset -c 1 "$talus" -q run "$work/half.toml" --threads 1 --out "$work/h1" >/dev/null
  wait
  a=$(rate_of "$work/h0") b=$(rate_of "$work/h1")
  rate[h0]+="$a " rate[h1]+="$b " rate[halves]+="$(python3 -c "print($a + $b)") "
done

printf '%-34s %16s %s\n' "run" "particle-steps/s" "runs"
for k in one two h0 h1 halves; do
  case $k in
    one) name="chute, 1 thread" ;; two) name="chute, 2 threads" ;;
    h0) name="half on vCPU 0 (both at once)" ;; h1) name="half on vCPU 1 (both at once)" ;;
    halves) name="the two halves together" ;;
  esac
  printf '%-34s %16.4g %s\n' "$name" "$(median "${rate[$k]}")" "${rate[$k]}"
done
one=$(median "${rate[one]}") two=$(median "${rate[two]}") halves=$(median "${rate[halves]}")
echo "chute 2 threads / 1 thread: $(python3 -c "print(round($two / $one, 3))")"
echo "halves=$(python3 -c "print(round($halves / $one, 3))") of_halves=$(python3 -c "print(round($two / $halves, 3))")"
