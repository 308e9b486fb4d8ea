#!/usr/bin/env bash
# Hostile but fair use of the command line: every mistake is bad input (exit 2) with a message
# that names the option or file and what is allowed, nothing hangs, and no path a user gives runs
# a command. Each check failed on the build before these were fixed.
#
# Usage (ctest does this): bash test_hostile.sh <talus binary> <source dir>
set -euo pipefail
TALUS=${1:?usage: test_hostile.sh <talus binary> <source dir>}
SRC=${2:?usage: test_hostile.sh <talus binary> <source dir>}
TMP=$(mktemp -d "${TMPDIR:-/tmp}/talus_hostile.XXXXXX")
trap 'rm -rf "$TMP"' EXIT
export OMP_WAIT_POLICY=passive
# shellcheck source=common.sh
source "$SRC/tests/scripts/common.sh"
POUR=$SRC/tests/data/pour.toml

# expect_refused WHAT REGEX COMMAND...: exit 2 within 10 s, a message matching REGEX
expect_refused() {
  local what=$1 regex=$2 rc=0 out
  shift 2
  out=$(timeout 10 "$@" 2>&1) || rc=$?
  [[ $rc == 2 ]] || fail "$what: exit $rc (expected 2): $out"
  expect_line "$out" "$regex" "$what"
}

# 1. The command line: CLI11's own codes (104-106) and its 309-digit range message are gone.
expect_refused "no command" "subcommand is required" "$TALUS"
expect_refused "unknown command" "unknown command 'bogus'" "$TALUS" bogus
expect_refused "--threads -3" "--threads: '-3' is not allowed.*0 to 4096" "$TALUS" run "$POUR" --threads -3
expect_refused "--threads abc" "--threads: 'abc' is not allowed" "$TALUS" run "$POUR" --threads abc
expect_refused "--checkpoint-every nan" "'nan' is not allowed.*finite" "$TALUS" run "$POUR" --checkpoint-every nan
expect_refused "--checkpoint-every -1" "'-1' is not allowed" "$TALUS" run "$POUR" --checkpoint-every -1
expect_refused "--jobs 1e400" "--jobs: '1e400' is not allowed" "$TALUS" sweep x.toml --jobs 1e400
out=$("$TALUS" run --threads -3 "$POUR" 2>&1 || true)
[[ ${#out} -lt 400 ]] || fail "the --threads message is ${#out} characters long: $out"
"$TALUS" --help | grep -q "Exit codes: 0 success" || fail "talus --help does not document the exit codes"
ok "command-line mistakes: exit 2, short messages naming the option; --help lists the exit codes"

# 2. Threads: 0 is all cores and says so; more than the cores is warned about.
cores=$(nproc)
out=$("$TALUS" run "$POUR" --out "$TMP/t0" --threads 0 --set simulation.steps=5 2>&1)
expect_line "$out" "--threads 0: all $cores cores" "--threads 0"
expect_line "$out" ", $cores threads\)" "--threads 0 runs on every core"
out=$("$TALUS" run "$POUR" --out "$TMP/t64" --threads $((cores + 3)) --set simulation.steps=5 2>&1)
expect_line "$out" "more than the $cores cores" "--threads above the core count"
ok "--threads 0 runs $cores threads and says so; --threads $((cores + 3)) is warned about"

# 3. Files that are not files: refused at once, not read for ever.
expect_refused "check a directory" "it is a directory, not a regular file" "$TALUS" check "$TMP"
expect_refused "check /dev/zero" "/dev/zero.*not a regular file" "$TALUS" check /dev/zero
ok "a directory and /dev/zero are refused at once"

# 4. Insertion that cannot succeed fails fast with the numbers.
cat >"$TMP/crowd.toml" <<'TOML'
[simulation]
time_step = 1e-6
steps = 10
[domain]
lo = [0, 0, 0]
hi = [0.05, 0.05, 0.05]
[[material]]
name = "sand"
density = 2500
[[contact]]
materials = ["sand", "sand"]
normal_stiffness = 1e5
[[insert]]
name = "box"
kind = "random"
material = "sand"
radius = 0.002
lo = [0, 0, 0]
hi = [0.05, 0.05, 0.05]
count = 20000
TOML
expect_refused "count 20000 in a box for ~1500" "asks for 20000 particles.*at most about 1492" "$TALUS" check "$TMP/crowd.toml"
sed -i 's/count = 20000/count = 1000000000000/' "$TMP/crowd.toml"
expect_refused "count 1e12" "count = 1000000000000 \(expected 0 < count <= 50000000\)" "$TALUS" check "$TMP/crowd.toml"
ok "impossible counts refused in well under 10 s"

# 5. Two particles at one place in a particle file are refused, naming both.
{
  echo "id,x_m,y_m,z_m,radius_m,vx_m_s,vy_m_s,vz_m_s"
  echo "1,0.01,0.01,0.01,0.002,0,0,0"
  echo "2,0.01,0.01,0.01,0.002,0,0,0"
} >"$TMP/twins.csv"
sed -e '/^\[\[insert\]\]/,$d' "$TMP/crowd.toml" >"$TMP/twins.toml"
printf '[[insert]]\nname = "bed"\nkind = "file"\nmaterial = "sand"\npath = "twins.csv"\n' >>"$TMP/twins.toml"
expect_refused "coincident particles" "particle id 2 .* overlaps particle id 1 .*one centre is inside the other" \
  "$TALUS" check "$TMP/twins.toml"
ok "coincident particles in a file are refused, naming both ids"

# 6. A flume run whose output folder a shell would execute runs nothing and draws its pictures.
hostile="$TMP/it's \$(touch PWNED) \`touch PWNED2\`"
(cd "$TMP" && "$TALUS" -q run --out "$hostile" "${FLUME_REDUCED[@]}") || fail "flume run into a hostile folder failed"
ls "$hostile"/pictures/*.png >/dev/null 2>&1 || fail "flume run into a hostile folder drew no picture"
found=$(find "$TMP" -name 'PWNED*')
[[ -z $found ]] || fail "the output folder's name ran a command: $found"
ok "a flume run into a folder named with quotes, \$(...) and backquotes runs nothing and draws its pictures"
