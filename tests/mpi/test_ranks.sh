#!/usr/bin/env bash
# One case on 1, 2, 3 and 4 MPI ranks of 1 and 2 threads each gives the bytes one process gives:
# every particle's position, velocity, spin, force and torque after N steps, the energies, the
# wall forces and the contact counts (tests/mpi/state_dump.cpp, hexadecimal floats), for
#   - the chute benchmark (periodic in x across the ranks and in y on each, a base plane), and
#   - the dense pour (a pile falling onto a floor, periodic in x and y, 3,100 spheres);
# and a run that blows up stops every rank with the same report, naming the lowest id.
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
run_case() {  # ranks threads
  [[ -d $work/run.serial ]] || "$talus" -q run "$src/tests/data/pour.toml" --out "$work/run.serial" --threads 1 \
    --set simulation.steps=1200 --set output.write_final_state=true --set output.vtk_interval=0.001 >/dev/null
  mpi "$1" "$talus" -q run "$src/tests/data/pour.toml" --out "$work/run.$1.$2" --threads "$2" \
    --set simulation.steps=1200 --set output.write_final_state=true --set output.vtk_interval=0.001
  (cd "$work/run.serial" && find . -type f ! -name summary.json ! -name config.resolved.toml | sort) >"$work/files"
  (cd "$work/run.$1.$2" && find . -type f ! -name summary.json ! -name config.resolved.toml | sort) >"$work/files.$1"
  cmp -s "$work/files" "$work/files.$1" || { echo "FAIL: talus run on $1 ranks wrote other files" >&2; diff "$work/files" "$work/files.$1" >&2; exit 1; }
  while read -r f; do
    cmp -s "$work/run.serial/$f" "$work/run.$1.$2/$f" || { echo "FAIL: talus run on $1 ranks: $f differs" >&2; exit 1; }
  done <"$work/files"
  python3 - "$work/run.serial/summary.json" "$work/run.$1.$2/summary.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
timing = ("wall_time_s", "timed_phase_s", "particle_steps_per_s", "timers_s", "segments", "segment_wall_time_s",
          "segment_timed_phase_s", "segment_particle_steps_per_s", "threads", "mpi_ranks", "mpi_traffic")
diff = [k for k in a if k not in timing and a[k] != b.get(k)]
sys.exit(f"FAIL: summary.json differs in {diff}" if diff else 0)
PY
  echo "talus run on $1 ranks x $2 threads: the same $(wc -l <"$work/files") files, byte for byte"
}
run_case 2 1
run_case 3 2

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
