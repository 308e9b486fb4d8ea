#!/usr/bin/env bash
# The main job on a fresh machine: install, build (Release), run the built-in default case.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release --target talus
out="${1:-out/demo}"
build/release/talus run --out "$out"
