#!/usr/bin/env bash
# Set-up, build, and the main job on its built-in default: the README's first command.
# `keelson design` with no spec runs the built-in REMUS 100 autopilot study and writes keelson-out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh keelson >&2  # the command only, not the test suite
exec ./build/cli/keelson design "$@"
