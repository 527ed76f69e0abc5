#!/usr/bin/env bash
# Builds and runs every benchmark program (figures go to docs/performance.md by hand).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
KEELSON_BENCHMARKS=ON bash scripts/build.sh
# One OpenBLAS thread, as the tests: the figures are single-core (docs/performance.md).
export OPENBLAS_NUM_THREADS=1
for b in build/benchmarks/*_bench; do "$b" "$@"; done
