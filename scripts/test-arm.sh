#!/usr/bin/env bash
# The same bits on ARM: cross-builds talus for 64-bit ARM (Debian's g++-aarch64-linux-gnu and the
# arm64 -dev packages) and runs its C++ test suites under qemu-aarch64, on the targets an ARMv8
# CPU has (neon and scalar). The chute's regression reference (tests/physics/test_simd_targets.cpp)
# then checks that an ARM build gives the x86 builds' bits. Not part of CI (it installs a cross
# toolchain and takes some 20 minutes); run it after changing the vector loops.
# usage: scripts/test-arm.sh [CTEST_REGEX]   (default: the suites of the vector loops and the
#        cross-target and thread-count comparisons; '.' for every C++ suite, some hours)
set -euo pipefail
cd "$(dirname "$0")/.."
regex=${1:-^(core\.Kick|contact\.|neighbor\.|physics\.SimdTargets|physics\.Determinism)}

sudo=""
[[ $(id -u) -ne 0 ]] && sudo="sudo"
if ! dpkg --print-foreign-architectures | grep -qx arm64; then
  $sudo dpkg --add-architecture arm64
  $sudo apt-get update -qq
fi
packages=(g++-aarch64-linux-gnu qemu-user ninja-build cmake libcli11-dev nlohmann-json3-dev
  libhwy-dev:arm64 libxxhash-dev:arm64 libfmt-dev:arm64 libtomlplusplus-dev:arm64 libgtest-dev:arm64 libgomp1:arm64)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake -S . -B build/arm64 -G Ninja -DCMAKE_TOOLCHAIN_FILE=cmake/aarch64-linux-gnu.cmake \
  -DCMAKE_BUILD_TYPE=Release -DTALUS_BUILD_BENCH=OFF -DTALUS_WERROR=ON >/dev/null
cmake --build build/arm64
qemu-aarch64 -L /usr/aarch64-linux-gnu build/arm64/talus --version
# (the one test that starts the talus binary from a shell cannot: this machine runs ARM
# programs only through qemu-aarch64)
# One thread: qemu-aarch64 7.2 (Debian 12) never starts a second thread of a program here (a
# plain std::thread hangs), so OpenMP is held to one (the runs take the threads they get) and the
# thread-count comparisons are left to the native suite.
OMP_THREAD_LIMIT=1 OMP_NUM_THREADS=1 ctest --test-dir build/arm64 -R "$regex" \
  -E "Determinism.SameBytesForAnyThreadCount" --output-on-failure
