#!/bin/sh
# run_fuzzer.sh FUZZER WORK_DIR DICT SEED_DIR...: a brief libFuzzer run from the seed folders
# (read only), new inputs and any finding written under WORK_DIR. VITREO_FUZZ_SECONDS sets its
# length (default 60). A finding fails the run; keep it in tests/fuzz/corpus/ once fixed.
set -eu
fuzzer=$1 work=$2 dict=$3
shift 3
rm -rf "$work"
mkdir -p "$work/corpus" "$work/findings"
exec "$fuzzer" -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=10 -dict="$dict" \
  -max_total_time="${VITREO_FUZZ_SECONDS:-60}" -artifact_prefix="$work/findings/" \
  -print_final_stats=1 "$work/corpus" "$@"
