#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, clang with ASan and UBSan) in ./build-san (the tree of
# scripts/sanitize.sh, scripts/configure_sanitized.sh) and runs each
# for a bounded time: scripts/fuzz.sh [SECONDS_PER_TARGET (default 60)] [TARGET ...]
# Without TARGETs: all but design_spec, whose valid inputs run the whole design pipeline (up to
# minutes per input with nonlinear MPC, beyond the time-out); run it by name with
# KEELSON_FUZZ_TIMEOUT=600.
#
# Each target starts from its committed seed corpus fuzz/corpus/<target>/ (read only: new inputs
# go to a scratch corpus under build-san/fuzz-runs/) with its dictionary fuzz/<target>.dict.
# A crash, sanitizer report, uncaught exception, time-out (KEELSON_FUZZ_TIMEOUT, default 10 s per
# input) or memory blow-up (-rss_limit_mb=2048) leaves the input in build-san/fuzz-runs/<target>/
# (crash-*, timeout-*, oom-*) and fails the script. Targets run NPROC at a time. Reproduce a finding with
#   build-san/fuzz/<target>_fuzzer build-san/fuzz-runs/<target>/crash-...
# and turn it into a regression test in tests/<module>/ (docs/reliability.md, "Fuzzing").
# KEELSON_FUZZ_SEED fixes libFuzzer's random seed (default 0: a new one each run, to explore).
# CI sets it, so that its short run replays a sequence a session has already run for longer:
# exploring is the sessions' work, CI checks the corpus and that known sequence.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET="${1:-60}"
shift || true
TIMEOUT="${KEELSON_FUZZ_TIMEOUT:-10}"
SEED="${KEELSON_FUZZ_SEED:-0}"
ALL_TARGETS=(vehicle term scenario sensors rao lti_json mat_file controller_json trial_csv identify_spec
             nmea mpc_spec hinf_spec tune_pid_spec)
if [ $# -gt 0 ]; then TARGETS=("$@"); else TARGETS=("${ALL_TARGETS[@]}"); fi

bash scripts/setup.sh
start=$(date +%s)
bash scripts/configure_sanitized.sh
fuzzers=()
for t in "${TARGETS[@]}"; do fuzzers+=("${t}_fuzzer"); done
cmake --build build-san -j"$(nproc)" --target "${fuzzers[@]}"
echo "fuzz: build took $(($(date +%s) - start)) s" >&2

runs=build-san/fuzz-runs
run_target() {
  local t=$1 dir="$runs/$1" t0
  rm -rf "$dir"
  mkdir -p "$dir/corpus"
  t0=$(date +%s)
  local rc=0
  "build-san/fuzz/${t}_fuzzer" -max_total_time="$SECONDS_PER_TARGET" -timeout="$TIMEOUT" \
    -seed="$SEED" -rss_limit_mb=2048 -dict="fuzz/$t.dict" -artifact_prefix="$dir/" \
    -print_final_stats=1 "$dir/corpus" "fuzz/corpus/$t" >"$dir/log.txt" 2>&1 || rc=$?
  local execs
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$dir/log.txt" | tail -1)
  echo "$t $rc ${execs:-?} $(($(date +%s) - t0))" >"$dir/result"
}

pids=()
for t in "${TARGETS[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$(nproc)" ]; do wait -n || true; done
  run_target "$t" &
  pids+=($!)
done
wait "${pids[@]}" || true

failed=0
printf '%-16s %-8s %12s %8s\n' target result executions seconds
for t in "${TARGETS[@]}"; do
  read -r name rc execs secs <"$runs/$t/result"
  result=ok
  if [ "$rc" -ne 0 ]; then
    result=FINDING
    failed=1
  fi
  printf '%-16s %-8s %12s %8s\n' "$name" "$result" "$execs" "$secs"
  if [ "$rc" -ne 0 ]; then
    grep -m1 -E "ERROR: (AddressSanitizer|libFuzzer)|runtime error|terminate called|==ERROR" \
      "$runs/$t/log.txt" >&2 || true
    ls "$runs/$t" | grep -E '^(crash|timeout|oom|leak)-' | sed "s|^|  $runs/$t/|" >&2 || true
  fi
done
echo "fuzz: total $(($(date +%s) - start)) s" >&2
exit "$failed"
