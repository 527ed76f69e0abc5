#!/usr/bin/env bash
# Set-up, build, and the main job on its built-in default: the README's first command.
# `keelson design` with no spec runs the built-in REMUS 100 autopilot study and writes keelson-out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh >&2
exec ./build/cli/keelson design "$@"
