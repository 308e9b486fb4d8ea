#!/usr/bin/env bash
# One case on 1, 2, 3 and 4 MPI ranks of 1 and 2 threads each gives the bytes one process gives:
# every particle's position, velocity, spin, force and torque after N steps, the energies, the
# wall forces and the contact counts (tests/mpi/state_dump.cpp, hexadecimal floats), for
#   - the chute benchmark (periodic in x across the ranks and in y on each, a base plane), and
#   - the dense pour (a pile falling onto a floor, periodic in x and y, 3,100 spheres);
# `talus run` over ranks writes every file one process writes, to the bytes (the pour, with cuts
# that move by measured work too, a small flume); a run stopped on some ranks resumes on others to
# the same bytes; and a run that blows up stops every rank with the same report, naming the
# lowest id.
# usage: test_ranks.sh STATE_DUMP TALUS SOURCE_DIR MPIRUN
set -euo pipefail
dump=$1 talus=$2 src=$3 mpirun=$4
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# Loopback on a machine with fewer cores than ranks: ranks that wait give up the core (OpenMPI's
# and OpenMP's busy waiting would starve the rank they wait for), and root may run them (CI).
export OMPI_MCA_mpi_yield_when_idle=1 OMP_WAIT_POLICY=passive
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mpi() { timeout 600 "$mpirun" --oversubscribe -np "$@"; }

check_case() {  # name config steps [--set ...]
  local name=$1 config=$2 steps=$3
  shift 3
  "$dump" "$config" "$steps" "$work/$name.serial" --threads 1 "$@"
  for threads in 1 2; do
    for ranks in 1 2 3 4; do
      mpi "$ranks" "$dump" "$config" "$steps" "$work/$name.$ranks.$threads" --threads "$threads" "$@"
      if ! cmp -s "$work/$name.serial" "$work/$name.$ranks.$threads"; then
        echo "FAIL: $name on $ranks ranks x $threads threads differs from one process:" >&2
        diff "$work/$name.serial" "$work/$name.$ranks.$threads" | head -5 >&2
        exit 1
      fi
      echo "$name: $ranks ranks x $threads threads: the same bytes ($(head -1 "$work/$name.serial"))"
    done
  done
}

check_case chute "$src/bench/chute.toml" 1500
check_case pour "$src/tests/data/pour.toml" 2000

# `talus run` over ranks writes the files one process writes, once, to the same bytes: the time
# series, the final state, the VTK snapshots (summary.json too, but for its timings).
# (the summaries name their own folder: compared with it replaced; progress.json, written by the
# wall clock, is left out)
same_files() {  # one-process-folder other-folder what
  local one=$1 many=$2 what=$3
  (cd "$one" && find . -type f ! -name summary.json ! -name progress.json | sort) >"$work/files"
  (cd "$many" && find . -type f ! -name summary.json ! -name progress.json | sort) >"$work/files.many"
  cmp -s "$work/files" "$work/files.many" || { echo "FAIL: $what wrote other files" >&2; diff "$work/files" "$work/files.many" >&2; exit 1; }
  while read -r f; do
    cmp -s "$one/$f" "$many/$f" || { echo "FAIL: $what: $f differs" >&2; exit 1; }
  done <"$work/files"
  python3 - "$one" "$many" <<'PY'
import json, sys
one, many = sys.argv[1:]
a = json.load(open(one + "/summary.json"))
b = json.loads(open(many + "/summary.json").read().replace(many, one))
timing = ("wall_time_s", "timed_phase_s", "particle_steps_per_s", "timers_s", "segments", "segment_wall_time_s",
          "segment_timed_phase_s", "segment_particle_steps_per_s", "segment_timed_steps", "threads", "mpi_ranks",
          "mpi_traffic", "mpi_balance")
diff = [k for k in a if k not in timing and a[k] != b.get(k)]
sys.exit(f"FAIL: summary.json differs in {diff}" if diff else 0)
PY
}
run_case() {  # name ranks threads talus-run-arguments...
  local name=$1 ranks=$2 threads=$3
  shift 3
  [[ -d $work/$name.serial ]] || "$talus" -q run "$@" --out "$work/$name.serial" --threads 1 >/dev/null
  mpi "$ranks" "$talus" -q run "$@" --out "$work/$name.$ranks.$threads" --threads "$threads"
  same_files "$work/$name.serial" "$work/$name.$ranks.$threads" "$name on $ranks ranks"
  echo "talus run $name on $ranks ranks x $threads threads: the same $(wc -l <"$work/files") files, byte for byte"
}
pour=("$src/tests/data/pour.toml" --set simulation.steps=1200 --set output.write_final_state=true
  --set output.vtk_interval=0.001)
run_case run_pour 2 1 "${pour[@]}"
run_case run_pour 3 2 "${pour[@]}"
# The cuts moved by measured work every 100 steps (at every check: threshold 1), so that particles
# change rank by the hundred, to any rank: the same bytes.
run_case run_pour_balanced 3 1 "${pour[@]}" --set neighbor.balance_every=100 --set neighbor.balance_threshold=1
moves=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["mpi_balance"]["cut_moves"])' \
  "$work/run_pour_balanced.3.1/summary.json")
((moves > 0)) || { echo "FAIL: the balanced pour never moved its cuts" >&2; exit 1; }
echo "the balanced pour moved its cuts $moves times"
# The flume (the built-in case made small: 300 grains, 3 cm wide, 0.3 m to a 2 cm barrier): fill,
# settle, tilt, flow and the impact, its time series, stations, wall forces, dead zone, settled
# state, VTK and pictures.
flume=(--set flume.particles=300 --set flume.radius=0.004 --set flume.width=0.03 --set flume.hopper_length=0.1
  --set flume.hopper_volume=0.0003 --set flume.gate_to_barrier=0.3 --set flume.channel_after_barrier=0.3
  --set flume.barrier_height=0.02 --set flume.deflector_length=0.01 --set flume.tilt_duration=0.05
  --set flume.tilt_hold=0.05 --set flume.run_after_impact=0.3 --set flume.max_flow_time=1.0
  --set "flume.deadzone_times=[0.4]" --set "flume.picture_times=[0.4]")
run_case run_flume 2 1 "${flume[@]}"
run_case run_flume 3 1 "${flume[@]}"
# A warning is printed once, by rank 0, with -q as without (a flow stopped before the impact).
mpi 2 "$talus" -q run "${flume[@]}" --set flume.flow_duration=0.05 --out "$work/warned" 2>"$work/warned.err" >/dev/null
warned=$(grep -c "^warning: flow: flow_duration" "$work/warned.err" || true)
[[ $warned == 1 ]] || { echo "FAIL: 2 ranks printed the warning $warned times (expected once):" >&2; cat "$work/warned.err" >&2; exit 1; }
echo "talus -q run on 2 ranks: its warning printed once"
# The same with the cuts moved at every check, every 200 steps: the settled and tilting hopper
# builds seldom, so most moves come between builds (System::move_cuts_now: the last build repeated
# under the new cuts), and the bytes stay one process's.
run_case run_flume_balanced 2 1 "${flume[@]}" --set neighbor.balance_every=200 --set neighbor.balance_threshold=1
between=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["mpi_balance"]["moves_between_builds"])' \
  "$work/run_flume_balanced.2.1/summary.json")
((between > 0)) || { echo "FAIL: the balanced flume never moved its cuts between builds" >&2; exit 1; }
echo "the balanced flume moved its cuts $between times between builds"

# Checkpoint and resume onto another rank count, to the bytes of the uninterrupted run: a run on
# 3 ranks stopped by SIGTERM (sent to its ranks) and resumed on 2 ranks of 2 threads, and a run
# of one process stopped by SIGINT and resumed on 4 ranks.
rows() { if [[ -f $1 ]]; then echo $(($(wc -l <"$1") - 1)); else echo 0; fi; }
long=("$src/tests/data/pour.toml" --set simulation.steps=6000 --set output.interval=2e-5
  --set output.write_final_state=true --set output.vtk_interval=0.004)
"$talus" -q run "${long[@]}" --out "$work/long.serial" --threads 1
total=$(rows "$work/long.serial/timeseries.csv")
stop_and_resume() {  # name ranks-before ranks-after signal
  local name=$1 before=$2 after=$3 sig=$4 dir=$work/$1 pid rc=0
  if ((before > 1)); then
    mpi "$before" "$talus" -q run "${long[@]}" --out "$dir" --threads 1 2>"$work/$name.err" &
  else
    "$talus" -q run "${long[@]}" --out "$dir" --threads 1 2>"$work/$name.err" &
  fi
  pid=$!
  while (($(rows "$dir/timeseries.csv") < 40)); do sleep 0.05; done
  # (the ranks are the children of mpirun, itself the child of timeout: mpirun would end them)
  if ((before > 1)); then pkill "-$sig" -P "$(pgrep -P "$pid")"; else kill "-$sig" "$pid"; fi
  wait "$pid" || rc=$?
  # (one process exits with 130; mpirun with 1 when its ranks exit with anything but 0)
  [[ $rc != 0 && ($before -gt 1 || $rc == 130) && -s $dir/checkpoint.bin ]] && grep -q "stopped by signal" "$work/$name.err" ||
    { echo "FAIL: $name: stopped with exit code $rc (expected a stop and a checkpoint):" >&2; cat "$work/$name.err" >&2; exit 1; }
  local stopped
  stopped=$(rows "$dir/timeseries.csv")
  ((stopped < total)) || { echo "FAIL: $name: the signal came too late to test anything" >&2; exit 1; }
  mpi "$after" "$talus" -q run --resume "$dir" --threads 2
  same_files "$work/long.serial" "$dir" "$name (stopped on $before, resumed on $after ranks)"
  echo "stopped on $before rank(s) by SIG$sig at row $stopped of $total, resumed on $after ranks: the same $(wc -l <"$work/files") files"
}
stop_and_resume resume_3_2 3 2 TERM
stop_and_resume resume_1_4 1 4 INT

# A velocity limit the falling grains pass: every rank reports the same particle and exits with an error.
set +e
msg=$(mpi 3 "$dump" "$src/tests/data/pour.toml" 2000 "$work/bad" --threads 1 --set simulation.max_velocity=0.55 2>&1)
rc=$?
set -e
"$dump" "$src/tests/data/pour.toml" 2000 "$work/bad" --threads 1 --set simulation.max_velocity=0.55 >"$work/bad.serial" 2>&1 && {
  echo "FAIL: the unstable run did not fail on one process" >&2
  exit 1
}
expected=$(grep -o 'particle id [0-9]*' "$work/bad.serial" | head -1)
[[ $rc != 0 && -n $expected ]] || { echo "FAIL: rc $rc, one process said: $(cat "$work/bad.serial")" >&2; exit 1; }
reports=$(grep -c "$expected " <<<"$msg" || true)
[[ $reports == 3 ]] || { echo "FAIL: expected 3 ranks to report '$expected', got $reports:" >&2; echo "$msg" >&2; exit 1; }
echo "unstable run: all 3 ranks stopped with '$expected' (rc $rc)"

# The same unstable case through `talus run`: the failure files are one process's, byte for byte
# (last_good_state.csv, kept as a share on each rank and gathered to rank 0 when it is written,
# failure.json, the time series so far, the summary).
bad=("$src/tests/data/pour.toml" --set simulation.steps=2000 --set simulation.max_velocity=0.55)
set +e
"$talus" -q run "${bad[@]}" --out "$work/bad_run.serial" --threads 1 2>/dev/null
rc1=$?
mpi 3 "$talus" -q run "${bad[@]}" --out "$work/bad_run.3" --threads 1 2>/dev/null
rc3=$?
set -e
[[ $rc1 == 3 && $rc3 != 0 && -s $work/bad_run.serial/last_good_state.csv ]] ||
  { echo "FAIL: the unstable talus run: rc $rc1 on one process, $rc3 on 3 ranks (expected 3 and an error)" >&2; exit 1; }
same_files "$work/bad_run.serial" "$work/bad_run.3" "the unstable talus run on 3 ranks"
echo "unstable talus run on 3 ranks: the same $(wc -l <"$work/files") files as one process, last_good_state.csv among them"
