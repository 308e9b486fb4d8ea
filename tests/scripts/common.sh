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
