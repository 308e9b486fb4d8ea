#!/usr/bin/env bash
# Faults. Runs and sweeps killed (SIGKILL or SIGTERM) at random points, 20 times in all, each one
# resumed (or, where it left no checkpoint, started over with --force) until it ends, write the
# same bytes as an uninterrupted run, and a sweep loses no case. 25 single-bit flips of a real
# checkpoint.bin are each refused with exit 2 by a message naming the damaged section; the
# untouched file then resumes to the same bytes. A run killed while writing a checkpoint keeps the
# previous one whole (written to a temporary, synced, renamed).
#
# Usage (ctest does this): bash test_faults.sh <talus binary> <source dir>
# The random choices come from a seed printed first; TALUS_FAULT_SEED=N makes them again.
set -euo pipefail
TALUS=${1:?usage: test_faults.sh <talus binary> <source dir>}
SRC=$(cd "${2:?usage: test_faults.sh <talus binary> <source dir>}" && pwd)
# shellcheck source=common.sh
source "$SRC/tests/scripts/common.sh"
SEED=${TALUS_FAULT_SEED:-20240917}
echo "seed: $SEED (TALUS_FAULT_SEED=$SEED makes the same choices)"
RANDOM=$SEED
TMP=$(mktemp -d "${TMPDIR:-/tmp}/talus_faults.XXXXXX")
started=()  # every process this script starts in the background, stopped on exit
cleanup() {
  for p in "${started[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  rm -rf "$TMP"
}
trap cleanup EXIT
export OMP_WAIT_POLICY=passive
begin=$SECONDS

CFG=$SRC/tests/data/pour.toml  # 3,100 spheres: a lattice bed and a cloud thrown onto it
SETS=(--set simulation.steps=1500 --set output.interval=2e-5 --set output.vtk_interval=0.001)

rows() {  # rows of a CSV, header excluded; 0 when it is not there (yet, or any more)
  local n
  n=$({ wc -l < "$1"; } 2>/dev/null) || n=1
  echo $((n > 0 ? n - 1 : 0))
}
rnd() { echo $((RANDOM % $1)); }  # 0 .. $1-1
tally() { printf '%s\n' "$@" | sort | uniq -c | sed 's/^ *//' | paste -sd, - | sed 's/,/, /g'; }  # "2 a, 1 b"
completed() { grep -q '"status": "completed"' "$1/summary.json" 2>/dev/null; }

# The outputs test_resume.sh compares, and the same set of snapshots.
same_outputs() {  # dir_a dir_b what
  for f in timeseries.csv final_state.csv particles.pvd walls.pvd; do
    cmp -s "$1/$f" "$2/$f" || fail "$3: $f differs from the uninterrupted run"
  done
  [[ $(cd "$1/vtk" && ls) == "$(cd "$2/vtk" && ls)" ]] || fail "$3: not the same VTK snapshots: $(cd "$1/vtk" && ls | tr "\n" " ") against $(cd "$2/vtk" && ls -a | tr "\n" " ")"
  for f in "$1"/vtk/*.vtp; do
    cmp -s "$f" "$2/vtk/$(basename "$f")" || fail "$3: vtk/$(basename "$f") differs"
  done
}

"$TALUS" -q run "$CFG" --out "$TMP/ref" --threads 2 "${SETS[@]}" || fail "the uninterrupted run"
total=$(rows "$TMP/ref/timeseries.csv")
echo "reference run: $total rows in $((SECONDS - begin)) s"

# Starts `talus -q ARGS...` in the background, kills it with SIGKILL or SIGTERM at a random point:
# a random moment (set-up included), or once timeseries.csv of $1 passes a random row beyond row
# $2 (where the run starts). Sets rc, sig.
kill_at_random() {  # dir first-row args...
  local dir=$1 now=$2 pid
  shift 2
  "$TALUS" -q "$@" >/dev/null 2>>"$TMP/stderr.log" &
  pid=$!
  started+=("$pid")
  sig=$( (($(rnd 2))) && echo KILL || echo TERM)
  if (($(rnd 10) < 3)); then
    sleep "0.$(printf '%03d' "$(rnd 700)")"
  else
    local target=$((now + 1 + $(rnd $((total > now + 1 ? total - now - 1 : 1)))))
    while kill -0 "$pid" 2>/dev/null && (($(rows "$dir/timeseries.csv") < target)); do sleep 0.02; done
  fi
  kill -"$sig" "$pid" 2>/dev/null || true
  rc=0
  wait "$pid" 2>/dev/null || rc=$?
}

# ---- 1. one run killed 12 times: resumed from its checkpoint, or started over where none was left
# (killed before its first), on 1 or 2 threads; a finished run is checked and started over with
# --force until the kills are spent.
kills=0 runs=0 how=()
dir=$TMP/run
while ((kills < 12)); do
  had_checkpoint=0
  [[ -e $dir/checkpoint.bin ]] && had_checkpoint=1
  threads=$((1 + $(rnd 2)))
  if ((had_checkpoint)); then
    kill_at_random "$dir" "$(rows "$dir/timeseries.csv")" run --resume "$dir" --threads "$threads" --checkpoint-every 0.000001
  else
    if ls "$dir"/{summary.json,config.resolved.toml,timeseries.csv,progress.json} >/dev/null 2>&1; then
      # a finished run, or a killed one that left no checkpoint: refused without --force
      r=0; "$TALUS" -q run "$CFG" --out "$dir" "${SETS[@]}" 2>/dev/null || r=$?
      [[ $r == 2 ]] || fail "a fresh run into $dir (it holds a run): exit $r (expected 2)"
    fi
    kill_at_random "$dir" 0 run "$CFG" --out "$dir" --force --threads "$threads" --checkpoint-every 0.000001 "${SETS[@]}"
  fi
  case $rc in
    0) ;;  # it ended before the signal
    130 | 137 | 143) kills=$((kills + 1)) how+=("SIG$sig") ;;
    *) fail "run killed with SIG$sig: exit $rc (expected 130, 137 or 143)"$'\n'"$(tail -5 "$TMP/stderr.log")" ;;
  esac
  if ((had_checkpoint)) && [[ ! -e $dir/checkpoint.bin ]] && ! completed "$dir"; then
    fail "SIG$sig left a run with neither its checkpoint nor a completed summary"
  fi
  if completed "$dir" && [[ ! -e $dir/checkpoint.bin ]]; then
    same_outputs "$TMP/ref" "$dir" "run $runs (killed $kills times so far)"
    runs=$((runs + 1))
    ((kills < 12)) || break
  fi
done
until completed "$dir" && [[ ! -e $dir/checkpoint.bin ]]; do
  if [[ -e $dir/checkpoint.bin ]]; then
    "$TALUS" -q run --resume "$dir" --threads 2 || fail "the last resume"
  else
    "$TALUS" -q run "$CFG" --out "$dir" --force --threads 2 "${SETS[@]}" || fail "the last fresh start"
  fi
done
same_outputs "$TMP/ref" "$dir" "the run killed last"
runs=$((runs + 1))
grep -q '"segments"' "$dir/summary.json" || fail "summary.json does not count the segments"
ok "12 kills of runs ($(tally "${how[@]}")), each resumed or started over: $runs runs, all identical to the uninterrupted one"

# ---- 2. a sweep of three cases, two at a time, killed 8 times: the sweep itself (SIGKILL: its
# cases get SIGTERM from the kernel and checkpoint; SIGTERM: it stops them), or one of its cases
# (SIGKILL or SIGTERM), and the same command given again at once; no case may be lost.
cat > "$TMP/study.toml" <<TOML
[study]
name = "faults"
base = "$CFG"
jobs = 2
[study.set]
"simulation.steps" = 1000
"output.interval" = 2e-5
[grid]
"simulation.seed" = [1, 2, 3]
TOML
sweep_done() {  # every case completed
  for s in 1 2 3; do completed "$1/cases/seed=$s" || return 1; done
}
check_sweep() {  # dir what
  for s in 1 2 3; do
    for f in timeseries.csv final_state.csv; do
      cmp -s "$TMP/ref_sweep/cases/seed=$s/$f" "$1/cases/seed=$s/$f" ||
        fail "$2: seed=$s: $f differs from the uninterrupted sweep's"
    done
  done
  ! ls "$1"/cases/*/failed.json >/dev/null 2>&1 || fail "$2: a case was marked failed: $(cat "$1"/cases/*/failed.json)"
}
t0=$(date +%s%N)
"$TALUS" -q sweep "$TMP/study.toml" --out "$TMP/ref_sweep" || fail "the uninterrupted sweep"
sweep_ms=$((($(date +%s%N) - t0) / 1000000))
sweep_done "$TMP/ref_sweep" || fail "the uninterrupted sweep did not complete its cases"
echo "uninterrupted sweep: $sweep_ms ms"
kills=0 sweeps=0 n=0 how=()
study=$TMP/sweep
while ((kills < 8)); do
  n=$((n + 1))
  "$TALUS" sweep "$TMP/study.toml" --out "$study" > "$TMP/sweep_$n.log" 2>&1 &
  pid=$!
  started+=("$pid")
  ms=$((sweep_ms / 20 + $(rnd $((sweep_ms * 6 / 10)))))  # 5 % to 65 % of an uninterrupted sweep
  sleep "$((ms / 1000)).$(printf '%03d' $((ms % 1000)))"
  target=sweep sig=$( (($(rnd 2))) && echo KILL || echo TERM)
  if (($(rnd 3) == 0)); then  # one of its cases
    mapfile -t cases < <(pgrep -P "$pid" || true)
    if ((${#cases[@]})); then
      target=case
      kill -"$sig" "${cases[$(rnd ${#cases[@]})]}" 2>/dev/null || true
    fi
  fi
  [[ $target == sweep ]] && { kill -"$sig" "$pid" 2>/dev/null || true; }
  rc=0
  wait "$pid" 2>/dev/null || rc=$?
  case $rc in
    0) ;;
    130 | 137 | 143) kills=$((kills + 1)) how+=("SIG$sig-of-$target") ;;
    *) fail "sweep ($target killed with SIG$sig): exit $rc"$'\n'"$(cat "$TMP/sweep_$n.log")" ;;
  esac
  if [[ $rc == 0 ]] || sweep_done "$study"; then
    ((rc == 0)) || { "$TALUS" -q sweep "$TMP/study.toml" --out "$study" > "$TMP/sweep_$n.log" 2>&1 || fail "sweep after the kills"; }
    sweep_done "$study" || fail "the sweep exited 0 with unfinished cases: $(cat "$TMP/sweep_$n.log"; ls -R "$study"; cat "$study"/cases/*/summary.json)"
    check_sweep "$study" "sweep $sweeps"
    sweeps=$((sweeps + 1))
    ((kills < 8)) && rm -rf "$study"
  fi
done
if ! sweep_done "$study"; then
  out=$("$TALUS" sweep "$TMP/study.toml" --out "$study" 2>&1) || fail "the last sweep: $out"
  expect_line "$out" ", 0 failed, 0 stopped" "the last sweep"
  check_sweep "$study" "the sweep killed last"
  sweeps=$((sweeps + 1))
fi
ok "8 kills of sweeps or their cases ($(tally "${how[@]}")), the same command again at once: $sweeps sweeps, no case lost, all identical to the uninterrupted sweep"

# ---- 3. 25 single-bit flips of a real checkpoint: 18 anywhere, 7 in the header and the section
# frames (lengths, names, checksums); each refused (exit 2) naming the section it damaged.
dir=$TMP/flip
"$TALUS" run "$CFG" --out "$dir" --threads 2 "${SETS[@]}" 2>/dev/null &
pid=$!
started+=("$pid")
while (($(rows "$dir/timeseries.csv") < total / 3)); do sleep 0.02; done
kill -INT "$pid"
rc=0; wait "$pid" || rc=$?
[[ $rc == 130 && -s $dir/checkpoint.bin ]] || fail "SIGINT: exit $rc, no checkpoint to damage"
cp "$dir/checkpoint.bin" "$TMP/good.bin"
# offset bit flipped-byte section, one flip a line (one Python for all: it starts slowly)
python3 - "$TMP/good.bin" "$SEED" > "$TMP/flips" <<'PY'
import random, struct, sys
data = open(sys.argv[1], "rb").read()
spans, frames = [(0, 12, "header")], list(range(12))  # "TALUSCKP", format version
at = 12
while at < len(data):  # [name length u32][name][payload length u64][checksum u64][payload]
    start = at
    (n,) = struct.unpack_from("<I", data, at)
    name = data[at + 4 : at + 4 + n].decode()
    (size,) = struct.unpack_from("<Q", data, at + 4 + n)
    frames += range(start, start + 4 + n + 16)
    at = start + 4 + n + 16 + size
    spans.append((start, at, name))
assert at == len(data), "the checkpoint's sections do not add up to the file"
rng = random.Random(int(sys.argv[2]))
offsets = [rng.randrange(len(data)) for _ in range(18)] + [rng.choice(frames) for _ in range(7)]
for off in offsets:
    bit = rng.randrange(8)
    print(off, bit, data[off] ^ (1 << bit), next(name for s, e, name in spans if s <= off < e))
PY
sections=()
while read -r off bit byte section; do
  cp "$TMP/good.bin" "$dir/checkpoint.bin"
  # shellcheck disable=SC2059
  printf "\\x$(printf '%02x' "$byte")" | dd of="$dir/checkpoint.bin" bs=1 seek="$off" conv=notrunc status=none
  cmp -s "$TMP/good.bin" "$dir/checkpoint.bin" && fail "byte $off was not changed"
  rc=0; out=$("$TALUS" -q run --resume "$dir" 2>&1) || rc=$?
  [[ $rc == 2 ]] || fail "bit $bit of byte $off ($section) flipped: exit $rc (expected 2): $out"
  grep -qF "section '$section'" <<<"$out" || fail "bit $bit of byte $off flipped: the message does not name section '$section': $out"
  sections+=("$section")
done < "$TMP/flips"
[[ $(wc -l < "$TMP/flips") == 25 ]] || fail "expected 25 flips"
cp "$TMP/good.bin" "$dir/checkpoint.bin"
"$TALUS" -q run --resume "$dir" --threads 1 || fail "the untouched checkpoint does not resume"
same_outputs "$TMP/ref" "$dir" "resumed from the untouched checkpoint after 25 refusals"
ok "25 bit flips refused (exit 2) naming the section ($(tally "${sections[@]}")); the untouched file resumes to the same bytes"

# ---- 4. SIGKILL while a checkpoint is being written (its temporary on disk, not yet renamed):
# the previous checkpoint stays whole, the next resume continues from it (and removes the
# temporary), and the run ends with the same bytes.
dir=$TMP/crash
caught=0
for attempt in 1 2 3 4 5 6 7 8; do
  if [[ -e $dir/checkpoint.bin ]]; then
    args=(run --resume "$dir" --threads 2 --checkpoint-every 0.000001)
  else
    args=(run "$CFG" --out "$dir" --force --threads 2 --checkpoint-every 0.000001 "${SETS[@]}")
  fi
  # Kills the run the moment a checkpoint temporary appears beside an earlier checkpoint; prints
  # "caught" when the temporary is still there after the kill (the write was cut short).
  res=$(python3 - "$dir" "$TALUS" -q "${args[@]}" <<'PY'
import os, signal, subprocess, sys, time
d, cmd = sys.argv[1], sys.argv[2:]
p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
tmp = f"checkpoint.bin.tmp.{p.pid}"
while p.poll() is None:
    try:
        names = os.listdir(d)
    except FileNotFoundError:
        names = []
    if tmp not in names:
        time.sleep(0.0003)
        continue
    if tmp in names and "checkpoint.bin" in names:
        os.kill(p.pid, signal.SIGKILL)
        p.wait()
        print("caught" if os.path.exists(os.path.join(d, tmp)) else "late")
        sys.exit(0)
print("ended", p.returncode)
PY
  )
  case $res in
    caught)
      caught=$((caught + 1))
      [[ -s $dir/checkpoint.bin ]] || fail "killed while writing a checkpoint: the previous one is gone"
      ;;
    late) ;;
    "ended 0")  # no checkpoint left to write: the run is over; check it and start another
      same_outputs "$TMP/ref" "$dir" "a run killed while writing checkpoints"
      rm -rf "$dir"
      ;;
    *) fail "attempt $attempt: the run ended with $res" ;;
  esac
  ((caught < 3)) || break
done
((caught > 0)) || fail "no kill landed while a checkpoint was being written (8 tries)"
if [[ -e $dir/checkpoint.bin ]]; then
  "$TALUS" -q run --resume "$dir" --threads 2 || fail "resume after the kills while writing"
else
  "$TALUS" -q run "$CFG" --out "$dir" --force --threads 2 "${SETS[@]}" || fail "a run after the kills while writing"
fi
same_outputs "$TMP/ref" "$dir" "killed $caught times while writing a checkpoint"
! ls "$dir"/*.tmp.* >/dev/null 2>&1 || fail "temporaries of the killed writes are left: $(ls "$dir")"
ok "killed $caught times while a checkpoint was being written: the previous one stayed whole; same bytes"

echo "test_faults.sh: $((SECONDS - begin)) s"
