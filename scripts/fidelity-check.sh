#!/usr/bin/env bash
# Where the embedded default stands on Artimate's fidelity goals: the tongue keeps its volume
# within 1 % of rest on every frame, and passes no more than 0.1 mm into the palate, the teeth
# or the mandible (beyond what it does at rest). Measured for what model.glb plays (LBS with the
# volume-correction morph targets: compile's report and the audit's contact, both posed as a
# player poses), for the audit's tets (V/V0 of LBS and of LBS + correction) and for the FEM
# reference (`artimate physics` on the frames FIDELITY_FRAMES, default 0-2: a warm-started FEM
# frame costs seconds, a whole session hours — docs/physics.md).
# Usage: scripts/fidelity-check.sh [WORKDIR]   (needs a built build/apps/artimate, or ARTIMATE=...)
# Prints a table and writes WORKDIR/fidelity.json; exits 0 whether or not the goals are met.
set -euo pipefail
cd "$(dirname "$0")/.."
exe="${ARTIMATE:-build/apps/artimate}"
work="${1:-out/fidelity}"
frames="${FIDELITY_FRAMES:-0-2}"
[ -x "$exe" ] || { echo "fidelity-check: $exe not found; build first (cmake --build build --target artimate)" >&2; exit 1; }
mkdir -p "$work"
echo "fidelity-check: compile, audit and physics (frames $frames) of the embedded default into $work/" >&2
"$exe" --quiet compile --out "$work" --force > /dev/null
"$exe" --quiet audit "$work/default" --out "$work/audit" --mode lbs-vp,lbs-vp-corrected --vtk-frames none \
    --no-plots --force > /dev/null
"$exe" --quiet physics "$work/default" --out "$work/physics" --frames "$frames" --vtk-frames none --no-plots \
    --force > /dev/null
python3 - "$work" <<'PY'
import json, sys
work = sys.argv[1]
compile_r = json.load(open(f"{work}/default/validation/report.json"))
audit = json.load(open(f"{work}/audit/report.json"))
phys = json.load(open(f"{work}/physics/report.json"))
VOL, PEN = 0.01, 0.1
rows = []
def row(what, vmin, vmax, pen, frames):
    dv = max(abs(vmin - 1), abs(vmax - 1))
    rows.append({"output": what, "frames": frames, "volume_ratio_min": vmin, "volume_ratio_max": vmax,
                 "max_abs_volume_change": dv, "volume_goal_met": dv <= VOL,
                 "max_penetration_mm": pen, "penetration_goal_met": None if pen is None else pen <= PEN})
tv = compile_r["tongue_volume"]
row("model.glb as played (surface V/V0; contact from the audit)", tv["min_ratio"], tv["max_ratio"],
    audit["contact"]["max_depth_mm"], compile_r["frames"])
modes = {m["name"]: m for m in audit["volume_audit"]["modes"]}
for name in ("lbs-vp", "lbs-vp-corrected"):
    m = modes[name]
    row(f"audit tets, {name}", m["min_ratio"], m["max_ratio"], None, audit["animation"]["audited_frames"])
sk = phys["summary"]["skinned"]
row("physics: skinned tets (as exported)", sk["volume_ratio"]["min"], sk["volume_ratio"]["max"],
    sk["max_penetration_mm"]["max"], phys["frames"]["solved"])
for ref, s in phys["summary"]["references"].items():
    row(f"physics: FEM {ref} reference", s["volume_ratio"]["min"], s["volume_ratio"]["max"],
        s["max_penetration_mm"]["max"], phys["frames"]["solved"])
print(f"Fidelity goals: |V/V0 - 1| <= {VOL:.0%} on every frame; penetration <= {PEN} mm")
print(f"{'output':60s} {'frames':>6s} {'V/V0 min':>9s} {'V/V0 max':>9s} {'vol':>5s} {'pen mm':>7s} {'pen':>5s}")
for r in rows:
    ok = lambda b: "-" if b is None else ("ok" if b else "MISS")
    pen = "-" if r["max_penetration_mm"] is None else f"{r['max_penetration_mm']:.3f}"
    print(f"{r['output']:60s} {r['frames']:6d} {r['volume_ratio_min']:9.4f} {r['volume_ratio_max']:9.4f} "
          f"{ok(r['volume_goal_met']):>5s} {pen:>7s} {ok(r['penetration_goal_met']):>5s}")
json.dump({"goals": {"max_abs_volume_change": VOL, "max_penetration_mm": PEN}, "rows": rows,
           "physics_frames_not_converged": phys["frames_not_converged"]},
          open(f"{work}/fidelity.json", "w"), indent=2)
print(f"(physics frames not converged: {phys['frames_not_converged']}; written {work}/fidelity.json)")
PY
