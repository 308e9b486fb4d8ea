#!/usr/bin/env bash
# The whole test suite on a fresh machine: install, check the formatting, build with warnings as
# errors, run ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
# The C++ layout (.clang-format) and its column limit: every file, or those changed since
# TALUS_FORMAT_BASE (a commit) when it is set.
scripts/check_format.sh ${TALUS_FORMAT_BASE:+"$TALUS_FORMAT_BASE"}
cmake --preset ci >/dev/null
cmake --build --preset ci
ctest --preset ci -j2
# A short part of the suite under AddressSanitizer and UndefinedBehaviorSanitizer: the unit suites
# of the layers with the hot loops and the readers (the whole suite: ctest --preset asan, about
# 20 minutes here).
cmake --preset asan >/dev/null
cmake --build --preset asan --target talus_tests_core talus_tests_engine talus_tests_contact \
  talus_tests_neighbor talus_tests_geometry talus_tests_io
ctest --preset asan -j2 -R '^(core|engine|contact|neighbor|geometry|io)\.'
# A short fuzzing of every reader of hostile input (fuzz/README.md; clang and libFuzzer, its own
# build in build/fuzz): 15 s a target, two at a time; a crash, leak, hang or OOM fails the suite.
scripts/fuzz.sh 15
