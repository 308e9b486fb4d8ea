# Sourced by the bench scripts: where the repository is, a scratch folder removed on
# exit, and the helpers they share.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# Stops with a message unless the talus binary $1 is there.
require_talus() {
  [[ -x "$1" ]] || { echo "talus binary not found at $1 (build: cmake --preset release && cmake --build --preset release)" >&2; exit 2; }
}
# The median of the numbers in $1 (separated by spaces).
median() { python3 -c "import statistics,sys;print(statistics.median(float(x) for x in sys.argv[1:]))" $1; }
# particle_steps_per_s of the talus run whose output folder is $1.
rate_of() { python3 -c "import json;print(json.load(open('$1/summary.json'))['particle_steps_per_s'])"; }
# Writes to $3 the chute benchmark's configuration (bench/chute.toml) with its box ending at
# x = $1 m and its spheres read from the file $2; stops if chute.toml no longer has the two lines
# this edits.
chute_variant() {
  local hi_x=$1 csv=$2 out=$3
  sed -e "s#^hi = \[0.6,#hi = [$hi_x,#" -e "s#^path = .*#path = \"$csv\"#" "$here/chute.toml" > "$out"
  grep -q "^hi = \[$hi_x," "$out" && grep -qF "path = \"$csv\"" "$out" ||
    { echo "bench/chute.toml no longer has the lines this script edits (domain hi, insert path)" >&2; exit 2; }
}
# Stops with a message unless $1 (REPS) is a whole number >= 1 and $2 (FLOW_SECONDS) lies in
# (0, 2] (the flume workload's flow after the gate: bench/flume.toml runs 2 s).
check_flume_args() {
  [[ $1 =~ ^[1-9][0-9]*$ ]] || { echo "REPS = '$1' (expected a whole number >= 1)" >&2; exit 2; }
  python3 -c "import sys; sys.exit(not (0 < float(sys.argv[1]) <= 2))" "$2" 2>/dev/null ||
    { echo "FLOW_SECONDS = '$2' (expected a number in (0, 2])" >&2; exit 2; }
}
