#!/usr/bin/env bash
# Copies the small results of a study folder (after `talus report DIR`) into the repository, under
# docs/results/<name>/: the report (report.md, report.html, cases.csv, ratios.csv, every figure as
# PNG and SVG with its data and gnuplot script), study.json, and for each case its case.toml,
# summary.json, timeseries.csv, stations.csv, wall_forces.csv and deadzone_*.csv (with
# --pictures, also the case's side-view PNGs); a README.md already there (the discussion) is kept. Particle files, VTK, checkpoints and animation frames stay behind.
#
# Usage: scripts/ship_results.sh STUDY_DIR NAME [--pictures]   (e.g. scripts/ship_results.sh ~/runs/reference reference)
set -euo pipefail

src=${1:?usage: ship_results.sh STUDY_DIR NAME}
name=${2:?usage: ship_results.sh STUDY_DIR NAME}
pictures=${3:-}
[[ -z "$pictures" || "$pictures" == --pictures ]] || { echo "ship_results.sh: unknown option '$pictures' (expected --pictures)" >&2; exit 2; }
[[ "$name" =~ ^[A-Za-z0-9._-]+$ ]] || { echo "ship_results.sh: NAME = '$name' (expected letters, digits and ._- only)" >&2; exit 2; }
[[ -f "$src/study.json" ]] || { echo "ship_results.sh: $src holds no sweep (no study.json)" >&2; exit 2; }
[[ -f "$src/report/report.md" ]] || { echo "ship_results.sh: $src has no report (run: talus report $src)" >&2; exit 2; }

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
dest="$root/docs/results/$name"
mkdir -p "$root/docs/results"
tmp=$(mktemp -d "$root/docs/results/.$name.XXXXXX")
trap 'rm -rf "$tmp"' EXIT

cp "$src/study.json" "$tmp/"
find "$src/report" -maxdepth 1 -type f \( -name '*.md' -o -name '*.html' -o -name '*.csv' -o -name '*.png' \
  -o -name '*.svg' -o -name '*.dat' -o -name '*.gp' \) -exec cp {} "$tmp/" \;
for dir in "$src"/cases/*/; do
  case_name=$(basename "$dir")
  grep -q "\"status\": \"completed\"" "$dir/summary.json" 2>/dev/null || continue  # finished cases only
  mkdir -p "$tmp/cases/$case_name"
  for f in case.toml summary.json timeseries.csv stations.csv wall_forces.csv "$dir"/deadzone_*.csv; do
    f=$(basename "$f")
    [[ -f "$dir/$f" ]] && cp "$dir/$f" "$tmp/cases/$case_name/"
  done
  if [[ -n "$pictures" && -d "$dir/pictures" ]]; then
    mkdir -p "$tmp/cases/$case_name/pictures"
    find "$dir/pictures" -maxdepth 1 -name '*.png' -exec cp {} "$tmp/cases/$case_name/pictures/" \;
  fi
done
# The new results replace the old ones whole (a case dropped from the study does not linger); the
# hand-written discussion beside them (README.md) stays.
[[ -f "$dest/README.md" ]] && cp "$dest/README.md" "$tmp/"
rm -rf "$dest"
mv "$tmp" "$dest"
trap - EXIT
echo "ship_results.sh: $(find "$dest" -type f | wc -l) files, $(du -sh "$dest" | cut -f1) in docs/results/$name"
