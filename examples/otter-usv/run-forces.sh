#!/usr/bin/env bash
# The Otter USV on VIRTUAL generalised forces: a heading loop on the yaw moment N and a speed
# loop on the surge force X (forces.yaml), allocated to n1, n2 by a QP in thrust with the thrust
# inverted exactly; LQR, PID, H-infinity and MPC verified on the nonlinear 6-DOF model in a
# current. The table's last column counts the samples the allocation could not meet. The loops'
# headers and the allocation header (code/allocation.hpp: the same QP and thrust inversion) are
# exported (docs/export.md, "Force virtual inputs").
#   bash examples/otter-usv/run-forces.sh [OUT]     (default OUT: otter-forces-out)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
keelson="${KEELSON:-$here/../../build/cli/keelson}"
"$keelson" design "$here/forces.yaml" --out "${1:-otter-forces-out}"
