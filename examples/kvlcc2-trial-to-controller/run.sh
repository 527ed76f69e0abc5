#!/usr/bin/env bash
# Trial to controller: identify the KVLCC2 3-DOF manoeuvring model from the HSVA free-running
# zig-zags (captive HMRI fit first, its standard errors the priors of the zig-zag fit: see
# docs/identification.md), design heading and speed autopilots on the identified model, compare
# them on it, export the code. Needs ../shared/data/kvlcc2 (not part of the repository): skips
# with a message without it. Then the MMG model (docs/identification.md, "Identifying the MMG
# model"): its hull v'-derivatives and rudder-hull interaction from the HMRI captive tests, its
# yaw-rate derivatives from the same zig-zags, and its 35 deg turning circle predicted
# (OUT/identification/mmg-*.yaml, OUT/mmg-turn.csv and the turn's ITTC metrics).
#   bash examples/kvlcc2-trial-to-controller/run.sh [OUT]     (default OUT: kvlcc2-out)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$here/../.."
keelson="${KEELSON:-$root/build/cli/keelson}"
out="${1:-kvlcc2-out}"
if [ ! -d "$root/../shared/data/kvlcc2" ]; then
  echo "kvlcc2-trial-to-controller: skipped: $root/../shared/data/kvlcc2 is absent" >&2
  exit 0
fi
fits="$(mktemp -d)"
trap 'rm -rf "$fits"' EXIT
"$keelson" identify "$root/identification/specs/kvlcc2-captive.yaml" --output "$fits/captive.yaml" >&2
"$keelson" identify "$root/identification/specs/kvlcc2-zigzag.yaml" --vehicle "$fits/captive.yaml" \
  --priors-from "$fits/captive.yaml" --output "$fits/zigzag.yaml" >&2
"$keelson" design "$here/spec.yaml" --vehicle "$fits/zigzag.yaml" --out "$out"
mkdir -p "$out/identification"
cp "$fits/captive.yaml" "$fits/zigzag.yaml" "$out/identification/"
"$keelson" identify "$root/identification/specs/kvlcc2-mmg-captive.yaml" \
  --output "$out/identification/mmg-captive.yaml" >&2
"$keelson" identify "$root/identification/specs/kvlcc2-mmg-zigzag.yaml" \
  --vehicle "$out/identification/mmg-captive.yaml" --output "$out/identification/mmg-zigzag.yaml" >&2
# The HSVA approach: u = 1.1776 m/s at n = 10.23 rps; rudder rate 15.8 deg/s (the MMG sign:
# positive to starboard).
"$keelson" simulate "$out/identification/mmg-zigzag.yaml" --state u=1.1776 --input n=10.23 \
  --rudder-input delta --manoeuvre turn --rudder-deg 35 --rudder-rate 15.8 --t-final 400 \
  --out "$out/mmg-turn.csv" >&2
"$keelson" metrics "$out/mmg-turn.csv" --manoeuvre turn --rudder cmd_delta
