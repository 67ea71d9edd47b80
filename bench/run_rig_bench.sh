#!/usr/bin/env bash
# Artimate against Blender 3.4 on the same rig, in the same run (issue 4's benchmarks):
#   - per output frame: Artimate's IK (warm start) + LBS of the 20,000-vertex default tongue,
#     one thread (bench/rig_bench.cpp BM_frame_ik_lbs), against Blender evaluating the same
#     rig (bone-heat weights, IK + Stretch To constraints to keyframed empties, armature
#     deform) per frame: scene.frame_set + the evaluated mesh's coordinates
#     (bench/blender_rig_bench.py), Blender started with -t 1 (one thread);
#   - bone-heat weights for the same mesh and armature (BM_bone_heat against
#     parent_set(type='ARMATURE_AUTO')).
# Both sides are timed in CPU time (the machine may be shared; wall times are printed too).
# Goals: IK + LBS ≥ 20× faster per frame than Blender; bone heat faster than Blender's.
#   bench/run_rig_bench.sh [BUILD_DIR] [BLENDER_FRAMES] [BLENDER_THREADS]
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build-bench}"
blender_frames="${2:-400}"
blender_threads="${3:-1}"
source "$here/bench/lib.sh"
configure_bench_build "$here" "$build"
cmake --build "$build" --target rig_bench -j2 >/dev/null
work="$(mktemp -d "${TMPDIR:-/tmp}/artimate-rig-bench.XXXXXX")"
trap 'rm -rf "$work"' EXIT

echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
"$build/bench/rig_bench" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
  --benchmark_counters_tabular=true --benchmark_out="$work/artimate.json" \
  --benchmark_out_format=json
"$build/bench/rig_bench" --export-blender "$work/rig.json" --frames 2000
blender -b --factory-startup -noaudio -t "$blender_threads" --python "$here/bench/blender_rig_bench.py" \
  -- "$work/rig.json" --frames "$blender_frames" >"$work/blender.log" 2>&1 || {
  cat "$work/blender.log" >&2
  exit 1
}
grep '^BLENDER_RESULT ' "$work/blender.log" | sed 's/^BLENDER_RESULT //' >"$work/blender.json"
echo "load average after:  $(cut -d' ' -f1-3 /proc/loadavg)"

python3 - "$work/artimate.json" "$work/blender.json" <<'EOF'
import json, sys
a = json.load(open(sys.argv[1]))
b = json.load(open(sys.argv[2]))
def median(name):
    for r in a["benchmarks"]:
        if r.get("run_name", r["name"]).split("/")[0] == name and r.get("aggregate_name") == "median":
            return r
    raise SystemExit("no median for " + name)
scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
def cpu_s(r): return r["cpu_time"] * scale[r["time_unit"]]
def real_s(r): return r["real_time"] * scale[r["time_unit"]]
frames = 2000  # per iteration of the BM_frame_* benchmarks
ik_lbs, ik, lbs, heat = (median(n) for n in ("BM_frame_ik_lbs", "BM_frame_ik", "BM_frame_lbs", "BM_bone_heat"))
art_frame = cpu_s(ik_lbs) / frames
bl_frame = b["frame_cpu_mean_s"]
print(f"\nrig: {b['vertices']} vertices, {b['bones']} bones; Blender {b['blender']}, threads {b['threads']}, "
      f"{b['frames_timed']} frames timed; Artimate one thread, 2000 frames, median of 5")
print(f"{'':34}{'Artimate':>14}{'Blender':>14}{'ratio':>9}")
print(f"{'per frame, CPU (IK + LBS | eval)':34}{art_frame*1e6:>11.1f} us{bl_frame*1e3:>11.2f} ms{bl_frame/art_frame:>8.0f}x")
print(f"{'per frame, wall':34}{real_s(ik_lbs)/frames*1e6:>11.1f} us{b['frame_wall_mean_s']*1e3:>11.2f} ms"
      f"{b['frame_wall_mean_s']/(real_s(ik_lbs)/frames):>8.0f}x")
print(f"{'  of which IK | frame_set (wall)':34}{cpu_s(ik)/frames*1e6:>11.1f} us{b['frame_set_wall_median_s']*1e3:>11.2f} ms")
print(f"{'  of which LBS':34}{cpu_s(lbs)/frames*1e6:>11.1f} us")
print(f"{'bone heat, CPU':34}{cpu_s(heat)*1e3:>11.1f} ms{b['bone_heat_cpu_s']*1e3:>11.1f} ms{b['bone_heat_cpu_s']/cpu_s(heat):>8.1f}x")
print(f"{'bone heat, wall':34}{real_s(heat)*1e3:>11.1f} ms{b['bone_heat_wall_s']*1e3:>11.1f} ms{b['bone_heat_wall_s']/real_s(heat):>8.1f}x")
print(f"Blender: {b['bone_heat_unweighted_vertices']} vertices without weights after bone heat; "
      f"max vertex motion {b['max_vertex_motion_m']*1e3:.1f} mm over the timed frames")
r = bl_frame / art_frame
print(f"goal per frame >= 20x: {'met' if r >= 20 else 'NOT met'} ({r:.0f}x); "
      f"bone heat faster than Blender: {'met' if b['bone_heat_cpu_s'] > cpu_s(heat) else 'NOT met'}")
EOF
