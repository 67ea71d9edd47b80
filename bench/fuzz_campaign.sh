#!/usr/bin/env bash
# Long fuzzing campaign over every libFuzzer target (issue 17):
#   bench/fuzz_campaign.sh [SECONDS] [BUILD_FUZZ_DIR]    (default 1800 s per target, build-fuzz)
# Runs the targets one after another (one libFuzzer job each), starting from the CI corpora
# (build-fuzz/fuzz/work/<target>/, which it grows) and the seed folders, and writes per target
# the executions, edges covered (cov:), corpus size and findings to
# docs/reliability-campaign.md, which docs/reliability.md quotes. Crashes are kept in
# build-fuzz/fuzz/artifacts/campaign-<target>-*. Build first:
#   cmake --build build-fuzz --target artimate_fuzzers && ctest --test-dir build-fuzz -R 'fuzz_.*seed'
set -uo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-1800}"
build="${2:-build-fuzz}"
fz="$build/fuzz"
shared="${ARTIMATE_SHARED_DATA:-$(pwd)/../shared/data}"
out="docs/reliability-campaign.md"
[ -d "$fz" ] || { echo "fuzz_campaign.sh: no $fz (build the fuzzers first)" >&2; exit 2; }

seeds_of() { # extra read-only seed folders of a target
  case "$1" in
  mesh_obj) echo "$shared/models/artisynth" ;;
  metaimage) echo "$shared/mri/vtk-headmr" ;;
  sensor_map) echo "$shared/ema/rticulate" ;;
  esac
}

{
  echo "# Fuzz campaign, $(date -u +%Y-%m-%d), ${seconds} s per target"
  echo
  echo "Written by \`bench/fuzz_campaign.sh $seconds\` on $(nproc) cores; one libFuzzer job per target."
  echo
  echo "| target | executions | exec/s | edges (cov) | corpus | findings |"
  echo "|---|---|---|---|---|---|"
} > "$out.tmp"

for exe in "$fz"/fuzz_*; do
  [ -x "$exe" ] && [ -f "$exe" ] || continue
  t="${exe##*/fuzz_}"
  work="$fz/work/$t"; mkdir -p "$work" "$fz/artifacts"
  dict=(); [ -f "fuzz/dict/$t.dict" ] && dict=("-dict=fuzz/dict/$t.dict")
  seeds=("$fz/corpus/$t"); for d in $(seeds_of "$t"); do [ -d "$d" ] && seeds+=("$d"); done
  [ -d "$fz/corpus/$t" ] || seeds=("${seeds[@]:1}")
  log="$fz/artifacts/campaign-$t.log"
  "$exe" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
    -print_final_stats=1 -artifact_prefix="$fz/artifacts/campaign-$t-" "${dict[@]}" \
    "$work" "${seeds[@]}" > "$log" 2>&1
  rc=$?
  execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | tail -1 | awk '{print $2}')
  rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | tail -1 | awk '{print $2}')
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | awk '{print $2}')
  corp=$(ls "$work" | wc -l)
  finding="none"
  [ "$rc" -ne 0 ] && finding="exit $rc: $(grep -m1 -E 'ERROR|SUMMARY|runtime error' "$log" | cut -c1-100)"
  echo "| \`fuzz_$t\` | ${execs:-?} | ${rate:-?} | ${cov:-?} | $corp | $finding |" >> "$out.tmp"
  echo "fuzz_campaign.sh: $t: ${execs:-?} executions, cov ${cov:-?}, $finding" >&2
done
mv "$out.tmp" "$out"
echo "fuzz_campaign.sh: wrote $out" >&2
