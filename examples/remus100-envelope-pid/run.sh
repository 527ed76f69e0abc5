#!/usr/bin/env bash
# REMUS 100 heading and depth PID cascades tuned once for the whole speed envelope 1.0-2.0 m/s
# (multi-model tuning), each beside the single-point tuning at 1.5 m/s on the same three models
# (tests/cli/examples_cli_test.cpp runs it).
#   bash examples/remus100-envelope-pid/run.sh [OUT]     (default OUT: remus100-envelope-out)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
keelson="${KEELSON:-$here/../../build/cli/keelson}"
out="${1:-remus100-envelope-out}"
mkdir -p "$out"
# The report ($loop.json: loops[0].multi_model has every model's margins and the single-point
# tuning's) and the controller ($loop-controller.json, for keelson export).
for loop in heading depth; do
  "$keelson" tune-pid "$here/$loop.yaml" --out "$out/$loop-controller.json" --json > "$out/$loop.json"
  echo "wrote $out/$loop.json and $out/$loop-controller.json"
done
