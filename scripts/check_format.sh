#!/usr/bin/env bash
# Checks that the C++ files (src apps tests bench fuzz) are formatted as .clang-format says, and
# that no line of them is longer than its ColumnLimit (clang-format leaves some long lines alone:
# raw strings, long tokens). Prints each file and line at fault; exits 1 if there is any.
#
#   scripts/check_format.sh            # every C++ file of the tree
#   scripts/check_format.sh BASE       # those changed since BASE (git diff BASE, new files too)
#
# Fix a file with `clang-format -i FILE` (clang-format 14, Debian package clang-format).
set -euo pipefail
cd "$(dirname "$0")/.."

dirs=(src apps tests bench fuzz)
is_cpp() { [[ "$1" =~ \.(cpp|hpp|h|cc)$ ]]; }

files=()
if (($# == 0)); then
  while IFS= read -r f; do files+=("$f"); done < <(git ls-files -- "${dirs[@]}" | grep -E '\.(cpp|hpp|h|cc)$' || true)
else
  base=$1
  git rev-parse --verify --quiet "$base^{commit}" >/dev/null || {
    echo "check_format.sh: '$base' is not a commit (give a branch, tag or commit to compare with)" >&2
    exit 2
  }
  while IFS= read -r f; do
    is_cpp "$f" && [[ -f "$f" ]] && files+=("$f")
  done < <({ git diff --name-only "$base" -- "${dirs[@]}"; git ls-files --others --exclude-standard -- "${dirs[@]}"; } | sort -u)
fi
if ((${#files[@]} == 0)); then
  echo "check_format.sh: no C++ files to check"
  exit 0
fi

command -v clang-format >/dev/null || {
  echo "check_format.sh: clang-format not found (scripts/install-deps.sh installs it)" >&2
  exit 2
}
limit=$(sed -n 's/^ColumnLimit: *\([0-9]*\).*/\1/p' .clang-format)
[[ -n "$limit" ]] || { echo "check_format.sh: no ColumnLimit in .clang-format" >&2; exit 2; }

status=0
unformatted=0
for f in "${files[@]}"; do
  # --dry-run -Werror: a warning for each place clang-format would change, and a failure
  if ! out=$(clang-format --dry-run -Werror "$f" 2>&1); then
    n=$(grep -c 'Wclang-format-violations' <<<"$out" || true)
    echo "$f: not formatted ($n places; clang-format -i $f)"
    unformatted=$((unformatted + 1))
    status=1
  fi
done
# Characters, not bytes: the comments hold UTF-8 (degrees, Greek letters).
long=$(LC_ALL=C.UTF-8 grep -nE ".{$((limit + 1)),}" "${files[@]}" /dev/null | cut -d: -f1,2 || true)
if [[ -n "$long" ]]; then
  sed "s/\$/: longer than $limit columns/" <<<"$long"
  status=1
fi
if ((status)); then
  echo "check_format.sh: of ${#files[@]} files, $unformatted not formatted, $(grep -c . <<<"$long") lines over $limit columns" >&2
else
  echo "check_format.sh: ${#files[@]} files formatted, no line over $limit columns"
fi
exit $status
