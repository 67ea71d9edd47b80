#!/usr/bin/env bash
# CLI tests of `artimate audit` (run by CTest: audit_cli_test.sh ARTIMATE WORKDIR SHARED CASE).
# Each case prints what it checks and exits non-zero on failure; cases needing
# ../shared/data print SKIPPED and exit 0 when it is absent.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
exe="$1"; work="$2"; shared="$3"; case="$4"
rm -rf "$work"; mkdir -p "$work"; cd "$work" || exit 1

# expect_error EXPECTED_REGEX CMD...: exit 1, one stderr line matching, nothing on stdout.
expect_error() { expect_error_exit 1 "$@"; }
bundle() { "$exe" --quiet compile --out out > /dev/null 2>&1 || fail "compile failed"; }
example() { "$exe" --quiet example ex --tongue-vertices 1500 > /dev/null || fail "example failed"; }
# A renderer for the plots when there is no display: xvfb-run if installed, else --no-plots.
if [ -n "${DISPLAY:-}" ]; then render=(); plots=(); elif command -v xvfb-run > /dev/null; then
  render=(xvfb-run -a); plots=(); else render=(); plots=(--no-plots); fi

case "$case" in
default)
  bundle
  "${render[@]}" "$exe" audit out/default --out a --frames 0-500:10 --mode lbs-vp,dqs-vp,corrected \
      --vtk-frames 0-500:100 "${plots[@]}" > out.txt 2> err.txt || fail "audit failed: $(cat err.txt)"
  for f in report.json frames.csv contact.csv vtk/lbs-vp.pvd vtk/lbs-vp/frame_000000.vtu \
           vtk/lbs-vp/frame_000500.vtu vtk/worst_lbs-vp.vtu; do
    [ -s "a/$f" ] || fail "missing a/$f"
  done
  [ "${#plots[@]}" -eq 0 ] && { [ -s a/volume_ratio.png ] && [ -s a/j_histogram.png ] && [ -s a/penetration.png ] \
    || fail "no plots"; }
  grep -q "penetration of the skinned tongue" out.txt || fail "no contact line: $(cat out.txt)"
  [ "$(wc -l < a/contact.csv)" -eq $((1 + 51 * 4)) ] || fail "contact.csv rows: $(wc -l < a/contact.csv)"
  grep -q "lbs-vp-corrected" out.txt || fail "no table in the summary: $(cat out.txt)"
  grep -q "tet and surface volumes agree" out.txt || fail "no agreement line"
  [ "$(wc -l < out.txt)" -le 24 ] || fail "summary longer than a screen"
  [ "$(wc -l < a/frames.csv)" -eq $((1 + 51 * 3)) ] || fail "frames.csv rows: $(wc -l < a/frames.csv)"
  python3 - <<'PY' || fail "report check"
import json
r = json.load(open("a/report.json"))
assert r["format"] == "artimate-audit"
modes = {m["name"]: m for m in r["volume_audit"]["modes"]}
assert list(modes) == ["lbs-vp", "dqs-vp", "lbs-vp-corrected"], list(modes)
for m in modes.values():
    assert m["max_surface_discrepancy"] < 1e-9, m["max_surface_discrepancy"]
assert modes["lbs-vp"]["min_ratio"] < 0.99
assert abs(modes["lbs-vp-corrected"]["max_abs_change"]) < 1e-9
assert r["tet_mesh"]["tets"] > 1000
assert r["vtk"]["frames"] == [0, 100, 200, 300, 400, 500]
c = r["contact"]
assert [p["part"] for p in c["parts"]] == ["mandible", "lower_teeth", "maxilla", "upper_teeth"], c["parts"]
assert c["max_depth_mm"] > 1.0, c["max_depth_mm"]  # the skinned default passes into the palate
assert c["frames_with_contact"] > 0
PY
  # --json prints the report; an existing output is kept without --force.
  "$exe" --quiet audit out/default --out b --frames 0-20 --mode lbs --vtk-frames none --no-plots --json > b.json \
    || fail "--json failed"
  python3 -c "import json; r=json.load(open('b.json')); assert len(r['volume_audit']['modes'])==2" || fail "--json"
  before=$(sha256sum a/report.json)
  expect_error "a: already exists.*--force" "$exe" audit out/default --out a --frames 0-20
  [ "$before" = "$(sha256sum a/report.json)" ] || fail "output changed"
  "$exe" --quiet audit out/default --out a --frames 0-20 --no-plots --force || fail "--force failed"
  ;;
artisynth)
  tongue="$shared/models/artisynth/badintongue.obj"
  [ -f "$tongue" ] || { echo "SKIPPED: $tongue not found"; exit 0; }
  example
  # ArtiSynth's frame has x backward: turn it 180° about z and centre it on the default tongue.
  awk '/^v /{printf "v %.9f %.9f %.9f\n", -$2+0.05035, -$3, $4-0.10455; next} {print}' "$tongue" > ex/tongue.obj
  "${render[@]}" "$exe" audit ex/artimate.toml --out a "${plots[@]}" > out.txt 2> err.txt \
    || fail "audit failed: $(cat err.txt)"
  grep -q "tongue 370 vertices" out.txt || fail "not the ArtiSynth tongue: $(cat out.txt)"
  python3 - <<'PY' || fail "report check"
import json
r = json.load(open("a/report.json"))
assert r["tongue"]["vertices"] == 370
assert abs(r["tet_mesh"]["volume_mm3"] / r["tongue"]["surface_volume_mm3"] - 1) < 1e-9
assert len(r["volume_audit"]["modes"]) == 5
PY
  ;;
open_tongue)
  example
  head -n -5 ex/tongue.obj > t.obj && mv t.obj ex/tongue.obj
  expect_error "tongue.*not closed" "$exe" audit ex/artimate.toml --out a
  nothing_written a
  ;;
self_intersecting)
  example
  # Vertex 1 moved through the tongue to the far side of its centre: its faces cut the surface.
  python3 - <<'PY' || fail "edit"
lines = open("ex/tongue.obj").read().splitlines()
vs = [i for i, l in enumerate(lines) if l.startswith("v ")]
pts = [list(map(float, lines[i].split()[1:4])) for i in vs]
c = [sum(p[k] for p in pts) / len(pts) for k in range(3)]
p = pts[0]
q = [c[k] - 1.5 * (p[k] - c[k]) for k in range(3)]
lines[vs[0]] = "v %.9f %.9f %.9f" % tuple(q)
open("ex/tongue.obj", "w").write("\n".join(lines) + "\n")
PY
  expect_error "tongue.*self-intersect.*faces [0-9]+ (&|and) [0-9]+" "$exe" audit ex/artimate.toml --out a
  nothing_written a
  ;;
tetgen_failure)
  example
  # A closed box thinner than TetGen's tolerance: TetGen cannot keep its faces.
  python3 - <<'PY' || fail "edit"
t = 5e-11
v = [(-0.06 + 0.05 * x, -0.025 + 0.05 * y, t * z) for z in (0, 1) for y in (0, 1) for x in (0, 1)]
f = [(0,2,1),(1,2,3),(4,5,6),(5,7,6),(0,1,5),(0,5,4),(2,6,7),(2,7,3),(0,4,6),(0,6,2),(1,3,7),(1,7,5)]
with open("ex/tongue.obj", "w") as o:
    for p in v: o.write("v %.17g %.17g %.17g\n" % p)
    for a, b, c in f: o.write("f %d %d %d\n" % (a + 1, b + 1, c + 1))
PY
  expect_error "TetGen failed" "$exe" audit ex/artimate.toml --out a
  nothing_written a
  ;;
bad_bundle)
  bundle
  # The manifest promises another tongue than model.glb holds.
  python3 - <<'PY' || fail "edit"
import json
m = json.load(open("out/default/manifest.json"))
for p in m["parts"]:
    if p["binding"] == "skinned":
        p["vertices"] += 1
json.dump(m, open("out/default/manifest.json", "w"), indent=2)
PY
  expect_error "out/default.*does not match" "$exe" audit out/default --out a
  nothing_written a
  expect_error "no-such-bundle: no such bundle folder or configuration file" "$exe" audit no-such-bundle --out a
  nothing_written a
  ;;
frames_out_of_range)
  bundle
  expect_error "--frames: frame 99999 is out of range \\(the animation has [0-9]+ frames" \
    "$exe" audit out/default --out a --frames 0-99999
  nothing_written a
  expect_error "unknown audit mode 'wobbly'" "$exe" audit out/default --out a --mode lbs,wobbly
  nothing_written a
  ;;
usage)
  "$exe" audit --help > out.txt || fail "--help failed"
  for o in --out --frames --mode --vtk-frames --vtk-modes --max-tet-volume --radius-edge --threads \
           --no-plots --force --json; do
    grep -q -- "$o" out.txt || fail "--help lacks $o"
  done
  "$exe" audit out/default > out.txt 2> err.txt; rc=$?
  [ "$rc" -eq 2 ] || fail "missing --out: exit $rc, expected 2"
  grep -q "^artimate: error: .*--out" err.txt || fail "missing --out: $(cat err.txt)"
  "$exe" audit x --out a --max-tet-volume -1 > out.txt 2> err.txt; rc=$?
  [ "$rc" -eq 2 ] || fail "negative volume: exit $rc, expected 2"
  nothing_written a
  ;;
*)
  fail "unknown case $case"
  ;;
esac
echo "ok: $case"
