#!/usr/bin/env bash
# CLI tests of `artimate example` and `artimate compile` (run by CTest: compile_cli_test.sh
# ARTIMATE WORKDIR CASE). Each case prints what it checks and exits non-zero on failure.
set -u
exe="$1"; work="$2"; case="$3"
rm -rf "$work"; mkdir -p "$work"; cd "$work" || exit 1

fail() { echo "FAIL: $*"; exit 1; }
# expect_error EXPECTED_REGEX CMD...: exit 1, one stderr line matching, nothing on stdout.
expect_error() {
  local re="$1"; shift
  "$@" > out.txt 2> err.txt; local rc=$?
  [ "$rc" -eq 1 ] || fail "exit $rc, expected 1: $*  (stderr: $(cat err.txt))"
  [ "$(wc -l < err.txt)" -eq 1 ] || fail "expected one stderr line, got: $(cat err.txt)"
  grep -Eq "^artimate: error: .*$re" err.txt || fail "stderr '$(cat err.txt)' !~ $re"
}
example() { "$exe" --quiet example ex --sentence "Hello world." --tongue-vertices 1500 > /dev/null || fail "example failed"; }

case "$case" in
default)
  # No arguments: the embedded default into out/default/.
  "$exe" compile > out.txt 2> err.txt || fail "compile failed: $(cat err.txt)"
  for f in manifest.json model.dae model.glb segmentation.lab audio.wav validation/coils.pos \
           validation/targets.pos validation/virtual_coils.pos validation/report.json; do
    [ -s "out/default/$f" ] || fail "missing out/default/$f"
  done
  grep -q "virtual coil error" out.txt || fail "no summary"
  "$exe" ema info out/default/validation/virtual_coils.pos | grep -q "ag501" || fail "virtual_coils.pos unreadable"
  # Refuses to overwrite without --force and leaves the bundle intact.
  before=$(sha256sum out/default/model.glb)
  expect_error "exists.*--force" "$exe" compile
  [ "$before" = "$(sha256sum out/default/model.glb)" ] || fail "bundle changed"
  "$exe" --quiet compile --force || fail "--force failed"
  ;;
config)
  example
  "$exe" compile ex/artimate.toml --out o --json > report.json || fail "compile failed"
  python3 - <<'PY' || fail "report check"
import json
r = json.load(open("report.json"))
assert r["frames"] > 100, r["frames"]
vt = {row["name"]: row for row in r["virtual_vs_targets"]["coils"]}
# Movable tongue coils follow their targets within half a millimetre; the jaw exactly.
for c in ["TTipC", "TMidC", "TBackC", "TBladeL", "TBladeR", "TMidL", "TMidR"]:
    assert vt[c]["rmse_mm"] < 0.5, (c, vt[c])
assert vt["Jaw"]["max_mm"] < 1e-6
v = r["tongue_volume"]
assert 0.7 < v["min_ratio"] <= 1.0 <= v["max_ratio"] < 1.3, v
PY
  ;;
bad_dot)
  example
  printf 'digraph { TRoot -> TBackC; TBackC -> TRoot; }\n' > ex/armature.dot
  expect_error "armature.dot.*(cycle|root)" "$exe" compile ex/artimate.toml --out o
  [ ! -e o ] || fail "output written"
  ;;
two_roots)
  example
  printf 'digraph { TRoot -> TBackC; TMidC -> TTipC; }\n' > ex/armature.dot
  expect_error "armature.dot.*2 roots" "$exe" compile ex/artimate.toml --out o
  [ ! -e o ] || fail "output written"
  ;;
missing_seed)
  example
  grep -v '^TTipC,' ex/seeds.csv > s.csv && mv s.csv ex/seeds.csv
  expect_error "node TTipC has no seed" "$exe" compile ex/artimate.toml --out o
  [ ! -e o ] || fail "output written"
  ;;
unknown_coil)
  example
  printf '\n[ema.node_coils]\nTTipC = "TongueTip"\n' >> ex/artimate.toml
  expect_error "no coil 'TongueTip' for armature node TTipC" "$exe" compile ex/artimate.toml --out o
  [ ! -e o ] || fail "output written"
  ;;
open_tongue)
  example
  # Drop the last face: the tongue is no longer closed.
  tac ex/tongue.obj | awk 'BEGIN{d=0} /^f /&&!d{d=1;next} {print}' | tac > t.obj && mv t.obj ex/tongue.obj
  expect_error "tongue.obj.*(closed|boundary)" "$exe" compile ex/artimate.toml --out o
  [ ! -e o ] || fail "output written"
  ;;
empty_recording)
  example
  head -c "$(( 10#$(sed -n 2p ex/session.pos) ))" ex/session.pos > e.pos && mv e.pos ex/session.pos
  expect_error "session.pos.*(no frames|empty)" "$exe" compile ex/artimate.toml --out o
  [ ! -e o ] || fail "output written"
  ;;
bad_config)
  example
  sed -i 's/^skinning = .*/skinning = "xyz"/' ex/artimate.toml
  expect_error "artimate.toml:[0-9]+: .*\"lbs\" or \"dqs\"" "$exe" compile ex/artimate.toml --out o
  [ ! -e o ] || fail "output written"
  ;;
vtk)
  # --vtk-every N: a .vtp per written frame of every part (mm) and model.pvd.
  example
  "$exe" compile ex/artimate.toml --out o --vtk-every 50 > out.txt 2> err.txt || fail "compile failed: $(cat err.txt)"
  grep -q "vtk/model.pvd and [0-9]* vtk/\*.vtp files" out.txt || fail "summary: $(cat out.txt)"
  python3 - <<'PY' || fail "vtk tree check"
import json, os, re
b = "o/default"
m = json.load(open(b + "/manifest.json"))
F = m["num_frames"]
parts = [p["name"] for p in m["parts"]]
want = sorted("%s_%06d.vtp" % (p, f) for p in parts for f in range(0, F, 50))
have = sorted(f for f in os.listdir(b + "/vtk") if f.endswith(".vtp"))
assert have == want, (have, want)
pvd = open(b + "/vtk/model.pvd").read()
sets = re.findall(r'<DataSet timestep="([^"]+)" group="[^"]*" part="(\d+)" name="([^"]+)" file="([^"]+)"', pvd)
assert len(sets) == len(want), len(sets)
for t, part, name, f in sets:
    frame = int(f[-10:-4])
    assert abs(float(t) - (m["start_time_s"] + frame / m["frame_rate_hz"])) < 1e-9, (t, f)
    assert parts[int(part)] == name and f.startswith(name + "_"), (part, name, f)
tongue = open(b + "/vtk/tongue_000050.vtp", "rb").read()
for a in [b"displacement_mm", b"asymmetry_mm", b"groove_depth_mm", b"mean_curvature"]:
    assert b'Name="' + a + b'"' in tongue, a
assert b'"mm"' in tongue or b">mm<" in tongue or b"unit" in tongue
assert m["skinning"]["vtk"] == "lbs" and m["options"]["vtk_every"] == 50
assert sum(1 for f in m["files"] if f.startswith("vtk/")) == len(want) + 1
PY
  ;;
vtk_frames)
  example
  "$exe" --quiet compile ex/artimate.toml --out o --vtk-frames 7,0,7 || fail "compile failed"
  n=$(ls o/default/vtk/*.vtp | wc -l)
  [ "$n" -eq 10 ] || fail "expected 10 .vtp files (2 frames x 5 parts), got $n"
  [ -s o/default/vtk/tongue_000007.vtp ] && [ -s o/default/vtk/maxilla_000000.vtp ] || fail "frames missing"
  ;;
vtk_default)
  # Without a CONFIG the flags apply to the embedded default.
  "$exe" --quiet compile --vtk-frames 0 || fail "compile failed"
  [ -s out/default/vtk/model.pvd ] && [ -s out/default/vtk/tongue_000000.vtp ] || fail "no vtk/"
  ;;
bad_vtk_frames)
  example
  "$exe" compile ex/artimate.toml --out o --vtk-frames 0,x > out.txt 2> err.txt; rc=$?
  [ "$rc" -eq 2 ] || fail "exit $rc, expected 2 (usage)"
  grep -q "^artimate: error: --vtk-frames: 'x' is not a frame number" err.txt || fail "stderr: $(cat err.txt)"
  [ ! -e o ] || fail "output written"
  expect_error "artimate.toml: output.vtk_frames lists frame 999999 but the output has frames 0 to [0-9]+" \
    "$exe" compile ex/artimate.toml --out o --vtk-frames 0,999999
  [ ! -e o ] || fail "output written"
  ;;
bad_vtk_every)
  example
  expect_error "output.vtk_every = 0 must be at least 1" "$exe" compile ex/artimate.toml --out o --vtk-every 0
  [ ! -e o ] || fail "output written"
  sed -i 's/^vtk_every = .*/vtk_every = 0/' ex/artimate.toml
  expect_error "artimate.toml:[0-9]+: 'vtk_every' = 0 is out of range" "$exe" compile ex/artimate.toml --out o
  [ ! -e o ] || fail "output written"
  ;;
skinning)
  example
  "$exe" -q compile ex/artimate.toml --out o --skinning dqs --json > report.json || fail "compile failed"
  python3 - <<'PY' || fail "skinning check"
import json
r = json.load(open("report.json"))
m = json.load(open("o/default/manifest.json"))
for d in (r["skinning"], m["skinning"]):
    assert d["exports"] == "lbs" and d["model.dae"] == "lbs" and d["model.glb"] == "lbs", d
    assert d["virtual_coils"] == "dqs" and d["tongue_volume"] == "dqs", d
assert r["tongue_volume"]["method"].endswith("dqs")
assert m["options"]["skinning"] == "dqs"
PY
  ;;
bad_skinning)
  example
  expect_error "--skinning: skinning method 'xyz' is not one of lbs" "$exe" compile ex/artimate.toml --out o --skinning xyz
  [ ! -e o ] || fail "output written"
  expect_error "skinning method 'xyz' is not one of lbs" "$exe" compile --skinning xyz
  [ ! -e out ] || fail "output written"
  ;;
smooth_targets)
  example
  "$exe" -q compile ex/artimate.toml --out o --smooth-targets 15 --json > report.json || fail "compile failed"
  python3 - <<'PY' || fail "report check"
import json
r = json.load(open("report.json"))
assert r["ik"]["target_smoothing"]["cutoff_hz"] == 15, r["ik"]
m = json.load(open("o/default/manifest.json"))
assert m["options"]["target_smooth_hz"] == 15
PY
  ;;
bad_smooth_targets)
  example
  expect_error "ik.target_smooth_hz = 200.000 Hz must be below half the output rate" \
    "$exe" compile ex/artimate.toml --out o --smooth-targets 200
  [ ! -e o ] || fail "output written"
  expect_error "ik.target_smooth_hz = -1.000 must be 0" "$exe" compile ex/artimate.toml --out o --smooth-targets -1
  [ ! -e o ] || fail "output written"
  ;;
fit_layout)
  example
  "$exe" -q compile ex/artimate.toml --out o --fit-layout --json > report.json || fail "compile failed"
  python3 - <<'PY' || fail "report check"
import json
r = json.load(open("report.json"))
assert r["ik"]["layout_fit_rms_mm"] >= 0, r["ik"]
m = json.load(open("o/default/manifest.json"))
assert m["options"]["fit_layout"] is True
PY
  ;;
volume_correction)
  # The embedded default with --volume-correction: V/V0 within 1 % on every frame, the
  # summary says so, the glb carries a morph target and the dae is declared uncorrected.
  "$exe" compile --volume-correction > out.txt 2> err.txt || fail "compile failed: $(cat err.txt)"
  grep -q "volume correction: V/V0 .* -> 1.0000..1.0000" out.txt || fail "no correction line: $(cat out.txt)"
  grep -q "fixed (not driven): TRoot" out.txt || fail "no fixed line: $(cat out.txt)"
  python3 - <<'PY' || fail "bundle check"
import json
r = json.load(open("out/default/validation/report.json"))
m = json.load(open("out/default/manifest.json"))
v = r["volume_correction"]
assert v["enabled"] and v["solved"]["frames_not_converged"] == 0, v
a = v["analysis"]
assert a["ratio_before"]["min"] < 0.99, a  # LBS alone loses more than 1 %
assert 0.99 <= a["ratio_after"]["min"] <= a["ratio_after"]["max"] <= 1.01, a
assert v["virtual_vs_targets_rmse_mm"]["growth"] <= 0.1, v
assert 0.99 <= r["tongue_volume"]["min_ratio"] <= r["tongue_volume"]["max_ratio"] <= 1.01, r["tongue_volume"]
assert m["skinning"]["model.dae"] == "lbs, uncorrected", m["skinning"]
assert m["skinning"]["virtual_coils"] == "lbs, volume-corrected", m["skinning"]
assert m["options"]["volume_correction"] is True
# TRoot (fixed) is no IK target: reported under "fixed", not among the driven coils.
assert r["fixed"]["nodes"] == ["TRoot"], r.get("fixed")
assert all(c["name"] != "TRoot" for c in r["virtual_vs_targets"]["coils"])
assert r["ik"]["unreached_targets"] == 0, r["ik"]
b = open("out/default/model.glb", "rb").read()
g = json.loads(b[20:20 + int.from_bytes(b[12:16], "little")])
tongue = [n for n in g["nodes"] if n.get("name") == "tongue"][0]
assert len(g["meshes"][tongue["mesh"]]["primitives"][0]["targets"]) == 2  # inflate, deflate
assert sum(c["target"]["path"] == "weights" for c in g["animations"][0]["channels"]) == 1
PY
  # Without the flag the same bundle is uncorrected and says so.
  "$exe" -q compile --force || fail "compile without the flag failed"
  python3 -c "
import json
r = json.load(open('out/default/validation/report.json'))
assert r['volume_correction'] == {'enabled': False}, r['volume_correction']
" || fail "uncorrected report"
  ;;
*) fail "unknown case $case" ;;
esac
echo "ok: $case"
