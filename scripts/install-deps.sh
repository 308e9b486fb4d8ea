#!/usr/bin/env bash
# Installs every Debian package that building, testing, formatting, benchmarking and the figures
# need.
# Idempotent: packages already present are skipped, and `apt-get update` runs at most once.
set -euo pipefail

packages=(
  build-essential g++ cmake ninja-build pkg-config
  libomp-dev                      # OpenMP runtime headers (g++ brings libgomp)
  libtomlplusplus-dev             # configuration (TOML)
  libcli11-dev                    # command line
  libfmt-dev                      # formatting
  nlohmann-json3-dev              # summary.json
  libgtest-dev libgmock-dev       # tests
  libbenchmark-dev                # micro-benchmarks
  python3 python3-vtk9            # tests read VTK output back with VTK's own reader
  gnuplot-nox                     # figures
  libhwy-dev                      # portable SIMD with run-time dispatch (Google Highway)
  libxxhash-dev                   # checkpoint checksums
  libopenmpi-dev openmpi-bin      # one case over MPI ranks (TALUS_MPI; tests/mpi on loopback)
  clang libclang-rt-dev llvm      # fuzzing (scripts/fuzz.sh): clang, libFuzzer + sanitizer runtimes, llvm-symbolizer
  clang-format clang-tidy         # scripts/check_format.sh (.clang-format); clang-tidy -p BUILD (.clang-tidy)
  slurm-wlm munge                 # tests/study/test_slurm.sh: a one-node Slurm runs a study as job arrays
)
# Optional, for bench/compare.sh (side-by-side with LIGGGHTS); not needed to build or test.
if [[ "${TALUS_WITH_LIGGGHTS:-0}" == 1 ]]; then packages+=(liggghts); fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo=""
  [[ $(id -u) -ne 0 ]] && sudo="sudo"
  echo "installing: ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
