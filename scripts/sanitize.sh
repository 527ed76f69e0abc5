#!/usr/bin/env bash
# Builds keelson and its whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer in
# ./build-asan and runs ctest there (docs/reliability.md, "Sanitizers and warnings"). The CLI
# tests spawn build-asan/cli/keelson, so the command runs sanitized too. Any finding fails its
# test: UBSan does not recover, ASan and LeakSanitizer exit with code 99 (distinct from keelson's
# own exit codes 1 and 2, which the CLI tests check).
# -O1 -g1 keeps the build affordable and the stack traces readable; NDEBUG stays undefined so
# that Eigen's bounds and size assertions are checked as well.
# KEELSON_JOBS overrides the parallelism (default: all cores).
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS="${KEELSON_JOBS:-$(nproc)}"
WERROR=OFF
[ -n "${CI:-}" ] && WERROR=ON
start=$(date +%s)
cmake -S . -B build-asan -DCMAKE_CXX_COMPILER=g++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" -DKEELSON_SANITIZE=address,undefined \
  -DKEELSON_WERROR="$WERROR" -DKEELSON_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build build-asan -j"$JOBS"
built=$(date +%s)
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:exitcode=99:strict_string_checks=1:check_initialization_order=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
rc=0
ctest --test-dir build-asan --output-on-failure -j"$JOBS" --timeout 900 || rc=$?
echo "sanitize: build $(( built - start )) s, tests $(( $(date +%s) - built )) s"
exit "$rc"
