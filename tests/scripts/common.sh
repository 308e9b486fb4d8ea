# Functions shared by the script tests (sourced, not run: ctest runs only test_*.sh).

fail() {
  echo "FAIL: $*" >&2
  exit 1
}
ok() { echo "ok: $*"; }

# A line of command output matching an extended regex, or fail.
expect_line() {
  local text=$1 regex=$2 what=$3
  grep -Eq -- "$regex" <<<"$text" || fail "$what: no line matching /$regex/ in:"$'\n'"$text"
}

# The reduced flume case of the flume script tests (200 particles, a few seconds): every stage,
# an impact, a deadzone and VTK snapshots.
# shellcheck disable=SC2034
FLUME_REDUCED=(--set flume.particles=200 --set flume.hopper_length=0.12 --set flume.gate_to_barrier=0.4
  --set flume.channel_after_barrier=0.3 --set flume.barrier_height=0.04 --set flume.deflector_length=0.02
  --set flume.tilt_duration=0.05 --set flume.tilt_hold=0.02 --set flume.run_after_impact=0.15
  --set flume.max_flow_time=1.0 --set flume.settle_max_time=0.5 --set flume.deadzone_times=[0.3]
  --set flume.stations=[0.1,0.25] --set output.interval=0.01)  # VTK: the flume default, every 0.02 s
# The same as the lines of a study's [study.set] table ("key" = value).
flume_reduced_study_set() {
  local a
  for a in "${FLUME_REDUCED[@]}"; do [[ $a == --set ]] || echo "\"${a%%=*}\" = ${a#*=}"; done
}
