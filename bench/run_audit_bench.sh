#!/usr/bin/env bash
# Builds and runs the volume-audit benchmark (bench/audit_bench.cpp) and prints its figures:
# the table (TetGen, weights, the audit of 12,000 frames by mode and threads, the
# single-threaded surface-volume baseline and the volume correction), then the peak resident
# memory of the audit and of the baseline alone, each measured by /usr/bin/time -v in a
# process of its own (setup included: model, TetGen, weights, the 12,000-frame animation).
#   bench/run_audit_bench.sh [BUILD_DIR] [--benchmark_* options...]
# BUILD_DIR defaults to build-bench beside this script's repository; it is configured in
# Release with benchmarks on if it does not exist yet. Every benchmark runs once (each is
# seconds to minutes long); pass e.g. --benchmark_filter='tetgen|audit/0' to run fewer.
# ARTIMATE_BENCH_MAX_TET_VOLUME (m³, default 4e-9, ~51,000 tets) sets TetGen's volume bound.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build-bench}"
[ $# -gt 0 ] && shift
source "$here/bench/lib.sh"
configure_bench_build "$here" "$build"
cmake --build "$build" --target audit_bench -j2 >/dev/null
bench="$build/bench/audit_bench"

echo "# machine: $(lscpu 2>/dev/null | sed -n 's/^Model name: *//p' | head -1), $(nproc) cores," \
     "$(free -g 2>/dev/null | awk '/^Mem:/ {print $2 " GiB"}'); load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# date: $(date -u +%Y-%m-%dT%H:%MZ)"
"$bench" --benchmark_counters_tabular=true "$@"

peak() { # name, filter: peak RSS in MiB of a run of the matching benchmarks alone
  local log
  log="$(mktemp)"
  /usr/bin/time -v "$bench" --benchmark_filter="$2" >/dev/null 2>"$log"
  awk -v name="$1" '/Maximum resident set size/ {printf "# peak RSS %-34s %8.1f MiB\n", name, $6 / 1024}' "$log"
  rm -f "$log"
}
if [ -x /usr/bin/time ]; then
  peak "setup + baseline surface pass" 'BM_baseline_surface_volume'
  peak "setup + audit lbs-vp, 2 threads" 'BM_audit/0/2'
  peak "setup + audit 4 modes, 2 threads" 'BM_audit/1/2'
else
  echo "# /usr/bin/time not found (Debian package 'time'): no peak memory figures"
fi
