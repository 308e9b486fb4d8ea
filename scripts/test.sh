#!/usr/bin/env bash
# The whole test suite on a fresh machine: install, build with warnings as errors, run ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset ci >/dev/null
cmake --build --preset ci
ctest --preset ci -j2
