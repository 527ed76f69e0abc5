#!/usr/bin/env bash
# Installs every build and test dependency of keelson from Debian 12 packages.
# Idempotent: skips apt when all packages are already present. Needs root (or sudo).
set -euo pipefail
PACKAGES=(
  cmake g++ make pkg-config
  ninja-build  # the generator of a new build tree (scripts/build.sh)
  libopenblas-dev  # LAPACK (liblapack.so, lapack.pc): ordered Schur / QZ for Riccati and Lyapunov
  libeigen3-dev coinor-libipopt-dev libnlopt-cxx-dev libceres-dev libsuitesparse-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  libmatio-dev  # MATLAB .mat files, v7.3 through HDF5 (common/mat_file.hpp)
  zlib1g-dev  # the .mat checks inflate v7 variables themselves (common/src/mat_v5.cpp)
  libboost-dev  # Boost.Math, header-only (studies/: quantiles of the sampler and statistics)
  libopenmpi-dev openmpi-bin  # mpirun -n N keelson sweep (docs/scaling.md, KEELSON_MPI)
  libgtest-dev libgmock-dev libbenchmark-dev
  clang libclang-rt-14-dev  # scripts/fuzz.sh: clang++ and the libFuzzer / sanitizer runtimes
  # The Python module (python/, docs/python.md) and its pytest suite (tests/python), whose
  # oracles are numpy and scipy: scipy is a test dependency only.
  python3-dev python3-pybind11 python3-numpy python3-pytest python3-scipy
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  echo "setup: installing ${missing[*]}" >&2
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi
