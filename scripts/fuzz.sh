#!/usr/bin/env bash
# Fuzzes every reader of hostile input (fuzz/README.md) for SECONDS each (default 60): builds the
# `fuzz` preset (clang, libFuzzer, ASan + UBSan), runs each target on a scratch copy of its seed
# corpus (fuzz/corpus/<target>/ is never written), prints per target the inputs executed and the
# coverage reached, and exits 1 if any target crashed, leaked, timed out or ran out of memory,
# naming the file that holds the input (build/fuzz/run/<target>/crash-..., oom-..., timeout-...).
#
# Usage: scripts/fuzz.sh [SECONDS]        FUZZ_JOBS=N: targets at once (default: the cores)
#        FUZZ_TARGETS="fuzz_stl ...": only these
# Rerun one input: build/fuzz/fuzz/<target> <file>
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
[[ $seconds =~ ^[0-9]+$ && $seconds -gt 0 ]] || { echo "usage: scripts/fuzz.sh [SECONDS > 0]" >&2; exit 2; }

scripts/install-deps.sh
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz --target fuzz_all

# -max_len per target: a little above its largest seed, so that mutations can grow an input but
# the time goes into inputs of the size the reader sees (the checkpoint seed is some 20 KB).
declare -A max_len=(
  [fuzz_config]=16384 [fuzz_particle_csv]=8192 [fuzz_stl]=8192
  [fuzz_checkpoint]=65536 [fuzz_report]=16384 [fuzz_study]=8192
)
targets=(${FUZZ_TARGETS:-fuzz_config fuzz_particle_csv fuzz_stl fuzz_checkpoint fuzz_report fuzz_study})
jobs=${FUZZ_JOBS:-$(nproc)}
run=build/fuzz/run
rm -rf "$run"
mkdir -p "$run"
# Readable stack traces when the symbolizer is there (Debian's llvm package).
for s in llvm-symbolizer /usr/lib/llvm-14/bin/llvm-symbolizer; do
  if command -v "$s" >/dev/null; then export ASAN_SYMBOLIZER_PATH=$(command -v "$s"); break; fi
done
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

fuzz_one() {
  local t=$1 dir=$run/$1
  mkdir -p "$dir/corpus"
  cp fuzz/corpus/"$t"/* "$dir/corpus/"
  # Inputs the fuzzer finds go to the scratch corpus; crash, leak, timeout and OOM inputs to $dir/.
  local rc=0
  TMPDIR="$dir" build/fuzz/fuzz/"$t" "$dir/corpus" -max_total_time="$seconds" -max_len="${max_len[$t]}" \
    -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 -artifact_prefix="$dir/" >"$dir/log" 2>&1 || rc=$?
  echo "$rc" >"$dir/status"
}

for t in "${targets[@]}"; do
  [[ -n ${max_len[$t]:-} ]] || { echo "unknown fuzz target $t" >&2; exit 2; }
  while (($(jobs -rp | wc -l) >= jobs)); do wait -n || true; done
  fuzz_one "$t" &
done
wait

failed=0
printf '%-18s %12s %8s  %s\n' target executions cov result
for t in "${targets[@]}"; do
  log=$run/$t/log
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  result=ok
  rc=$(cat "$run/$t/status" 2>/dev/null || echo "?")
  if [[ $rc != 0 ]]; then
    failed=1
    kind=$(grep -m1 -oE 'ERROR: (libFuzzer: [a-z-]+|AddressSanitizer: [a-z-]+|LeakSanitizer: [a-z-]+)|runtime error|deadly signal' "$log" || true)
    artifact=$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "$log" | tail -1)
    result="FAILED (exit $rc${kind:+: $kind}); input: ${artifact:-none written}; log: $log"
  fi
  printf '%-18s %12s %8s  %s\n' "$t" "${execs:-?}" "${cov:-?}" "$result"
done
if ((failed)); then
  echo "fuzzing found a failure: rerun an input with build/fuzz/fuzz/<target> <input>" >&2
  exit 1
fi
