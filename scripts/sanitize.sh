#!/usr/bin/env bash
# Builds keelson and its test suites under AddressSanitizer + UndefinedBehaviorSanitizer with
# clang in ./build-san and runs them (docs/reliability.md, "Sanitizers and warnings"):
#   scripts/sanitize.sh [SUITE ...]     SUITE: common modeling lti linearize synthesis identification
#                                       verification export studies hil cli mpi (default: all, and
#                                       the fuzzers; mpi in a build with MPI only)
# scripts/fuzz.sh runs the libFuzzer targets of the same tree. The CLI suite spawns
# build-san/cli/keelson, so the command runs sanitized too. Any finding fails its test: UBSan
# does not recover, ASan and LeakSanitizer exit with code 99 (distinct from keelson's own exit
# codes 1 and 2, which the CLI tests check). The mpi suite's MPI processes run with
# detect_leaks=0 (tests/mpi/sweep_mpi_test.cpp passes it through mpirun -x): Open MPI leaks
# ~116 KB a rank at MPI_Finalize from no module a suppression can name; ASan and UBSan stay on,
# and the case loop's threads are also covered in-process, leaks included (studies suite).
# clang rather than GCC: GCC 12's UBSan misses offsets applied to null pointers, which clang's
# pointer-overflow check reports (cmake/ubsan_ignorelist.txt). -O1 with line tables keeps the
# build affordable and the stack traces readable; NDEBUG stays undefined so that Eigen's bounds
# and size assertions are checked as well.
# Left out by default: 24 NLopt tuning loops of the synthesis suite (PID tuning with its margin
# constraints, multi-loop, cascade and dynamic-decoupler tunings, the 40-tuning benchmark batch:
# 378 s and 420 s, two PI-then-PID searches: 110 s and 72 s, the multi-model tunings and the
# cascade with an input delay) and the tuning studies of the
# studies suite (TunePidStudy: the same tuners on specs), which repeat one closed-loop
# evaluation thousands of times; under ASan + UBSan each takes 20 s to 820 s (1312 s for the
# lot with -j2, docs/reliability.md), and the evaluation they repeat is covered once by the
# other tests, including the tuners' infeasible-bound and unreachable-margin refusals.
# KEELSON_SANITIZE_EXCLUDE replaces that ctest -E regex (empty: run every test).
# KEELSON_JOBS overrides the parallelism (default: all cores).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
JOBS="${KEELSON_JOBS:-$(nproc)}"
start=$(date +%s)
bash scripts/configure_sanitized.sh
ctest_args=()
if [ $# -eq 0 ]; then
  cmake --build build-san -j"$JOBS"
else
  targets=()
  for suite in "$@"; do targets+=("${suite}_tests"); done  # cli_tests depends on keelson
  cmake --build build-san -j"$JOBS" --target "${targets[@]}"
  ctest_args=(-L "^($(IFS='|'; echo "$*"))\$")
fi
tuning='^PidTuning\.(NegativeGain|ComplementarySensitivity|IseObjective|FourthOrderLag|FirstOrderWithDelay|IntegratingPlantPi|BeatsSimcAndAmigo)|^PidMarginConstraints\.GainAndPhase|^MultiloopPid\.(JointDecoupler|PerLoopPeak|ExactIse)|^PidCascade\.Tunes|^DynamicDecoupler\.WoodBerryLoopsTuned|^TunePidStudy\.|^PidBenchmark\.|^PidTuningSearch\.(PidIsNeverWorseThanItsOwnPi|GainBoxComesFromThePlantNotTheHold)|^PidMultiModel\.(OneController|CopiesOf|NegativeGain|EachModel|Infeasible)|^MultiloopPid\.OneSetOfLoops|^PidCascade\.AnInputDelay'
exclude="${KEELSON_SANITIZE_EXCLUDE-$tuning}"
if [ -n "$exclude" ]; then ctest_args+=(-E "$exclude"); fi
built=$(date +%s)
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:exitcode=99:strict_string_checks=1:check_initialization_order=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
rc=0
ctest --test-dir build-san --output-on-failure -j"$JOBS" "${ctest_args[@]}" || rc=$?
echo "sanitize: build $((built - start)) s, tests $(($(date +%s) - built)) s" >&2
exit "$rc"
