#!/usr/bin/env bash
# Configures and builds keelson in ./build (Release; warnings are errors when CI is set).
# KEELSON_BENCHMARKS=ON also builds the Google Benchmark programs (scripts/bench.sh does).
# Arguments name the targets to build (scripts/run.sh: only the command); none builds everything.
set -euo pipefail
cd "$(dirname "$0")/.."
WERROR=OFF
[ -n "${CI:-}" ] && WERROR=ON
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DKEELSON_WERROR="$WERROR" \
  -DKEELSON_BUILD_BENCHMARKS="${KEELSON_BENCHMARKS:-OFF}" >/dev/null
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build build -j"$(nproc)" "${targets[@]}"
