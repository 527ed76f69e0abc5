#!/usr/bin/env bash
# Files keelson writes, read by Octave 7.3 (tests/lti/mat_test.cpp, OctaveReadsWhatKeelsonWrote):
#   bash tests/lti/mat/make_keelson_files.sh build/cli/keelson
# writes keelson_diving_v73.mat and keelson_diving_v6.mat (linearize, the REMUS 100 diving
# subsystem at 1.5 m/s), keelson_K_v7.mat (lqr on the v7.3 file) and octave_reads_keelson.txt,
# what Octave printed of them (read_keelson.m). Octave is needed here only, never in the tests.
set -euo pipefail
keelson=$(realpath "${1:-build/cli/keelson}")
cd "$(dirname "$0")"
"$keelson" linearize remus100 --speed 1.5 --subsystem diving --out keelson_diving_v73.mat
"$keelson" linearize remus100 --speed 1.5 --subsystem diving --mat-version 6 \
  --out keelson_diving_v6.mat
"$keelson" lqr --plant keelson_diving_v73.mat --Q 100,100,100,4 --R 10 --mat-version 7 \
  --out keelson_K_v7.mat >/dev/null
octave --no-gui --quiet read_keelson.m > octave_reads_keelson.txt
