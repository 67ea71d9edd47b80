#!/usr/bin/env bash
# Whole-pipeline benchmark: `artimate compile` of a 60 s, 200 Hz SIMULATED session with the
# embedded default at a 20,000-vertex tongue, writing model.dae and model.glb (and the rest
# of the bundle). Wall time, CPU time and peak RSS from /usr/bin/time -v, median of RUNS
# runs. Baselines from the same run:
#   - `artimate ema convert` of the same recording to TSV (read + write of the EMA data only);
#   - the same compile with the default 5,000-vertex tongue (how the time scales with the mesh);
#   - `artimate compile` with no arguments (the 2 s embedded default).
# Goals (issue 4): wall < 5 s, peak RSS < 1 GiB.
#   bench/run_compile_bench.sh [BUILD_DIR] [RUNS]
# BUILD_DIR defaults to build-bench; it is configured (Release, benchmarks on) if needed.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build-bench}"
runs="${2:-3}"
source "$here/bench/lib.sh"
configure_bench_build "$here" "$build"
cmake --build "$build" --target artimate make_compile_session -j2 >/dev/null
artimate="$build/apps/artimate"
work="$(mktemp -d "${TMPDIR:-/tmp}/artimate-compile-bench.XXXXXX")"
trap 'rm -rf "$work"' EXIT

"$build/bench/make_compile_session" "$work/s20k" --tongue-vertices 20000 --duration 60 --rate 200
"$build/bench/make_compile_session" "$work/s5k" --tongue-vertices 5000 --duration 60 --rate 200 >/dev/null

# measure NAME COMMAND...: appends "name wall_s cpu_s rss_mib" to $work/results.
measure() {
  local name="$1"
  shift
  /usr/bin/time -v -o "$work/time.txt" "$@" >/dev/null 2>"$work/stderr.txt" || {
    cat "$work/stderr.txt" >&2
    echo "$name failed" >&2
    exit 1
  }
  awk -v name="$name" '
    /Elapsed \(wall clock\)/ { n = split($NF, t, ":"); wall = (n == 3) ? t[1]*3600 + t[2]*60 + t[3] : t[1]*60 + t[2] }
    /User time/ { user = $NF } /System time/ { sys = $NF }
    /Maximum resident set size/ { rss = $NF / 1024 }
    END { printf "%s %.3f %.3f %.1f\n", name, wall, user + sys, rss }' "$work/time.txt" >>"$work/results"
}

: >"$work/results"
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
for i in $(seq "$runs"); do
  rm -rf "$work/out"
  measure compile_60s_20k "$artimate" compile "$work/s20k/artimate.toml" --out "$work/out" --quiet
  [ -f "$work/out/default/model.dae" ] && [ -f "$work/out/default/model.glb" ] || {
    echo "compile wrote no model.dae/model.glb" >&2
    exit 1
  }
  rm -rf "$work/out"
  measure compile_60s_5k "$artimate" compile "$work/s5k/artimate.toml" --out "$work/out" --quiet
  rm -rf "$work/out"
  measure compile_default_2s "$artimate" compile --out "$work/out" --quiet
  rm -f "$work/session.tsv"
  measure ema_convert_60s "$artimate" ema convert "$work/s20k/session.pos" "$work/session.tsv"
done
echo "load average after:  $(cut -d' ' -f1-3 /proc/loadavg)"
rm -rf "$work/out"
"$artimate" compile "$work/s20k/artimate.toml" --out "$work/out" --quiet --json >"$work/report.json"
ls -l "$work/out/default/model.dae" "$work/out/default/model.glb" | awk '{printf "  %s: %.1f MB\n", $NF, $5/1e6}'

python3 - "$work/results" "$work/report.json" <<'EOF'
import json, statistics, sys
rows = {}
for line in open(sys.argv[1]):
    name, wall, cpu, rss = line.split()
    rows.setdefault(name, []).append((float(wall), float(cpu), float(rss)))
report = json.load(open(sys.argv[2]))
print(f"session: {report.get('frames')} frames at {report.get('frame_rate_hz')} Hz "
      f"({report.get('duration_s')} s, simulated)")
print(f"{'run':<22}{'wall s':>9}{'CPU s':>9}{'peak RSS MiB':>14}   (median of {len(next(iter(rows.values())))})")
med = {}
for name in ["compile_60s_20k", "compile_60s_5k", "compile_default_2s", "ema_convert_60s"]:
    w, c, r = (statistics.median(x[i] for x in rows[name]) for i in range(3))
    med[name] = (w, c, r)
    print(f"{name:<22}{w:>9.2f}{c:>9.2f}{r:>14.1f}")
w, c, r = med["compile_60s_20k"]
print(f"compile 60 s / 20k: wall {w:.2f} s (goal < 5 s: {'met' if w < 5 else 'NOT met'}), "
      f"CPU {c:.2f} s, peak RSS {r:.0f} MiB (goal < 1024 MiB: {'met' if r < 1024 else 'NOT met'})")
print(f"ratios: compile 20k / ema convert = {w / med['ema_convert_60s'][0]:.1f}x wall, "
      f"{c / max(med['ema_convert_60s'][1], 1e-3):.1f}x CPU; 20k / 5k = {c / med['compile_60s_5k'][1]:.2f}x CPU")
EOF
