#!/usr/bin/env bash
# Runs every libFuzzer target of a -DVO_BENCH_FUZZ=ON build for a bounded time
# each, starting from its corpus in tests/fuzz/corpus/<target> (the new inputs
# it finds go to a scratch copy, never into the repository), and prints the
# executions per target. Fails when a target finds a crash, a hang (-timeout),
# a leak or an allocation past -rss_limit_mb.
#   scripts/run-fuzzers.sh BUILD_DIR SECONDS_PER_TARGET [TARGET...]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$1"
seconds="$2"
shift 2
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(trajectory_fuzzer calib_fuzzer feather_fuzzer nuscenes_tables_fuzzer nuscenes_index_fuzzer plain_fuzzer gta_fuzzer
           gtavision_fuzzer manifest_fuzzer import_fuzzer)
fi
scratch="$(mktemp -d "${TMPDIR:-/tmp}/vo-bench-fuzz.XXXXXX")"
trap 'rm -rf "$scratch"' EXIT
failed=0
summary=""
for target in "${targets[@]}"; do
  corpus="$scratch/$target"
  mkdir -p "$corpus"
  log="$scratch/$target.log"
  # The targets' scratch files go under TMPDIR: keep them inside $scratch.
  if TMPDIR="$scratch" ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
     "$build/tests/fuzz/$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
       -artifact_prefix="$scratch/$target-" "$corpus" "$here/tests/fuzz/corpus/$target" > "$log" 2>&1; then
    status="ok"
  else
    status="FAILED"
    failed=$((failed + 1))
    tail -n 40 "$log"
    for artifact in "$scratch/$target-"*; do
      [ -e "$artifact" ] && echo "finding kept: $artifact ($(wc -c < "$artifact") bytes)" && cp "$artifact" "$build/" || true
    done
  fi
  runs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)"
  summary+="$(printf '%-24s %10s executions in %ss  %s' "$target" "${runs:-?}" "$seconds" "$status")"$'\n'
done
printf 'fuzzing:\n%s' "$summary"
[ "$failed" -eq 0 ]
