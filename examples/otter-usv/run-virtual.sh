#!/usr/bin/env bash
# The Otter USV on VIRTUAL inputs of its two propellers: a heading loop on n_diff and a speed
# loop on n_sum (virtual-inputs.yaml), each single-input, so LQR, PID, H-infinity and MPC all
# apply; the loops superpose on n1, n2 and are verified on the nonlinear 6-DOF model in a current.
#   bash examples/otter-usv/run-virtual.sh [OUT]     (default OUT: otter-virtual-out)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
keelson="${KEELSON:-$here/../../build/cli/keelson}"
"$keelson" design "$here/virtual-inputs.yaml" --out "${1:-otter-virtual-out}"
