#!/usr/bin/env bash
# The main job on a fresh machine: install, build (Release), run the built-in default case, the
# quick look at flume run A90-L07-H07 of Ng et al. (2017) (a few minutes on 2 cores); it prints
# where the results and pictures are.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release --target talus
out="${1:-out/demo}"
build/release/talus run --out "$out" --force --threads "${TALUS_THREADS:-0}"  # a rerun replaces it
