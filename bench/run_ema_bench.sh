#!/usr/bin/env bash
# Builds and runs the EMA layer benchmark and prints its figures (time per run, MB/s, and
# read_recording against fread and fread + convert in the summary after the table).
#   bench/run_ema_bench.sh [BUILD_DIR] [--benchmark_* options...]
# BUILD_DIR defaults to build-bench beside this script's repository; it is configured in
# Release with benchmarks on if it does not exist yet. By default every benchmark runs 5
# times and the table and summary show the median (the machine may be busy); later options
# override these, e.g. --benchmark_repetitions=1 --benchmark_filter='fread|read_recording'.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build-bench}"
[ $# -gt 0 ] && shift
source "$here/bench/lib.sh"
configure_bench_build "$here" "$build"
cmake --build "$build" --target ema_bench -j"$(nproc 2>/dev/null || echo 2)" >/dev/null
exec "$build/bench/ema_bench" --benchmark_counters_tabular=true --benchmark_min_time=0.5 \
     --benchmark_repetitions=5 --benchmark_report_aggregates_only=true "$@"
