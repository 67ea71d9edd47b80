#!/usr/bin/env bash
# CLI tests of `artimate physics` (run by CTest: physics_cli_test.sh ARTIMATE WORKDIR SHARED CASE).
# Each case prints what it checks and exits non-zero on failure.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
exe="$1"; work="$2"; shared="$3"; case="$4"
rm -rf "$work"; mkdir -p "$work"; cd "$work" || exit 1

expect_error() { expect_error_exit 1 "$@"; }
bundle() { "$exe" --quiet compile --out out > /dev/null 2>&1 || fail "compile failed"; }
if [ -n "${DISPLAY:-}" ]; then render=(); plots=(); elif command -v xvfb-run > /dev/null; then
  render=(xvfb-run -a); plots=(); else render=(); plots=(--no-plots); fi

case "$case" in
default)
  bundle
  "${render[@]}" "$exe" physics out/default --out p --frames 0-1 --vtk-frames 0,1 "${plots[@]}" \
      > out.txt 2> err.txt || fail "physics failed: $(cat err.txt)"
  for f in report.json frames.csv vtk/skinned.pvd vtk/passive.pvd vtk/projection.pvd \
           vtk/passive/frame_000001.vtu vtk/projection/frame_000000.vtu; do
    [ -s "p/$f" ] || fail "missing p/$f"
  done
  [ "${#plots[@]}" -eq 0 ] && { [ -s p/distance_to_skinning.png ] && [ -s p/penetration.png ] || fail "no plots"; }
  grep -q "^  passive: V/V0" out.txt || fail "no passive line: $(cat out.txt)"
  grep -q "^  projection: V/V0" out.txt || fail "no projection line: $(cat out.txt)"
  grep -q "NOT converged" out.txt && fail "frames did not converge: $(cat out.txt)"
  [ "$(wc -l < out.txt)" -le 24 ] || fail "summary longer than a screen"
  python3 - <<'PY' || fail "report check"
import json
r = json.load(open("p/report.json"))
assert r["format"] == "artimate-physics"
assert r["frames"]["solved"] == 2, r["frames"]
assert r["frames_not_converged"] == 0
for ref in ("passive", "projection"):
    s = r["summary"]["references"][ref]
    assert s["max_penetration_mm"]["max"] <= 0.05 + 1e-3, s["max_penetration_mm"]
    assert abs(s["volume_ratio"]["min"] - 1) < 0.01 and abs(s["volume_ratio"]["max"] - 1) < 0.01, s["volume_ratio"]
PY
  # --json prints the report; one reference; an existing output is kept without --force.
  "$exe" --quiet physics out/default --out q --frames 0 --reference projection --vtk-frames none \
      --no-plots --json > q.json || fail "--json failed"
  python3 -c "import json; r=json.load(open('q.json')); assert r['references']==['projection']" || fail "--json"
  before=$(sha256sum p/report.json)
  expect_error "p: already exists.*--force" "$exe" physics out/default --out p --frames 0
  [ "$before" = "$(sha256sum p/report.json)" ] || fail "output changed"
  ;;
bad_input)
  bundle
  expect_error_exit 2 "--frames and --every" "$exe" physics out/default --out p --frames 0 --every 10
  expect_error "unknown reference 'fem'" "$exe" physics out/default --out p --reference fem
  expect_error "frame 99999 is out of range" "$exe" physics out/default --out p --frames 99999
  expect_error "coil .*no tongue surface node within 0.00 mm" "$exe" physics out/default --out p --frames 0 \
      --patch-radius 0.000001
  expect_error "attachment part 'hyoid' is not a rigid part" "$exe" physics out/default --out p --frames 0 \
      --attachment-part hyoid
  expect_error "no-such: no such bundle folder or configuration file" "$exe" physics no-such --out p
  nothing_written p
  ;;
*) fail "unknown case $case" ;;
esac
echo "PASS: $case"
