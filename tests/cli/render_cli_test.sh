#!/usr/bin/env bash
# CLI tests of `artimate render` and `artimate view` (run by CTest under `xvfb-run -a`:
# render_cli_test.sh ARTIMATE WORKDIR CASE). Each case compiles the embedded default into a
# bundle, prints what it checks and exits non-zero on failure.
set -u
exe="$1"; work="$2"; case="$3"
rm -rf "$work"; mkdir -p "$work"; cd "$work" || exit 1

fail() { echo "FAIL: $*"; exit 1; }
# expect_error EXIT EXPECTED_REGEX CMD...: that exit code, one error line matching, no stdout.
expect_error() {
  local want="$1"; local re="$2"; shift 2
  "$@" > out.txt 2> err.txt; local rc=$?
  [ "$rc" -eq "$want" ] || fail "exit $rc, expected $want: $*  (stderr: $(cat err.txt))"
  grep -Eq "^artimate: error: .*$re" err.txt || fail "stderr '$(cat err.txt)' !~ $re"
  [ ! -s out.txt ] || fail "stdout not empty: $(cat out.txt)"
}
# png_size FILE: prints "WIDTHxHEIGHT" from the IHDR chunk (and checks the signature).
png_size() {
  python3 - "$1" <<'PY'
import struct, sys
b = open(sys.argv[1], "rb").read()
assert b[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
w, h = struct.unpack(">II", b[16:24])
print(f"{w}x{h}")
PY
}
bundle() { "$exe" --quiet compile --out b > /dev/null 2> compile.err || fail "compile failed: $(cat compile.err)"; }
B=b/default

case "$case" in
render)
  bundle
  "$exe" render $B --frames 0,100-300:100 --view sagittal,coronal --measure asymmetry_mm \
      --coils --targets --contact-sheet --columns 3 --size 320x240 -o r > out.txt 2> err.txt \
      || fail "render failed: $(cat err.txt)"
  for f in 0 100 200 300; do
    for v in sagittal coronal; do
      p=$(printf 'r/frame_%06d_%s.png' $f $v)
      [ "$(png_size "$p")" = "320x240" ] || fail "$p: size $(png_size "$p")"
    done
  done
  # Three columns of 320 and two rows of 240, with 4-pixel gaps.
  [ "$(png_size r/contact_sheet_sagittal.png)" = "976x492" ] || fail "sheet $(png_size r/contact_sheet_sagittal.png)"
  [ "$(wc -l < r/shape.csv)" -eq 5 ] || fail "shape.csv rows: $(cat r/shape.csv)"
  head -1 r/shape.csv | grep -q "^frame,time_s,mean_abs_asymmetry_mm" || fail "shape.csv header"
  grep -q "tongue coloured by asymmetry_mm" out.txt || fail "no summary: $(cat out.txt)"
  # Refuses to overwrite and leaves the files as they were.
  before=$(sha256sum r/frame_000000_sagittal.png)
  expect_error 1 "frame_000000_sagittal.png: exists.*--force" \
      "$exe" render $B --frames 0 --view sagittal --size 320x240 -o r
  [ "$before" = "$(sha256sum r/frame_000000_sagittal.png)" ] || fail "file changed"
  "$exe" --quiet render $B --frames 0 --view sagittal --size 320x240 -o r --force || fail "--force"
  ;;
identical)
  bundle
  # The same frame rendered by two processes gives the same bytes (render and screenshot).
  "$exe" --quiet render $B --frames 150 --measure groove_depth_mm --coils -o r1 || fail "render 1"
  "$exe" --quiet render $B --frames 150 --measure groove_depth_mm --coils -o r2 || fail "render 2"
  cmp r1/frame_000150_oblique.png r2/frame_000150_oblique.png || fail "renders differ"
  "$exe" --quiet view $B --screenshot s1.png --frame 150 --measure displacement_mm || fail "shot 1"
  "$exe" --quiet view $B --screenshot s2.png --frame 150 --measure displacement_mm || fail "shot 2"
  cmp s1.png s2.png || fail "screenshots differ"
  [ "$(png_size s1.png)" = "1024x768" ] || fail "screenshot size $(png_size s1.png)"
  # A different frame is a different picture.
  "$exe" --quiet view $B --screenshot s3.png --frame 400 --measure displacement_mm || fail "shot 3"
  ! cmp -s s1.png s3.png || fail "frames 150 and 400 look the same"
  ;;
viewer)
  bundle
  # The interactive viewer opens, plays for a second and closes; it says whether it has sound.
  "$exe" view $B --play --quit-after 1 --size 320x240 > out.txt 2> err.txt || fail "view failed: $(cat err.txt)"
  grep -Eq "audio" err.txt || fail "no audio note: $(cat err.txt)"
  ;;
no_model)
  bundle
  rm $B/model.glb
  expect_error 1 "model.glb" "$exe" render $B --frames 0 -o r
  [ ! -e r ] || fail "output written"
  expect_error 1 "model.glb" "$exe" view $B --screenshot s.png --frame 0
  [ ! -e s.png ] || fail "screenshot written"
  expect_error 1 "(No such|not|missing)" "$exe" render no-such-bundle --frames 0 -o r
  ;;
frame_range)
  bundle
  expect_error 1 "--frames: frame 100000 is out of range \(the animation has [0-9]+ frames" \
      "$exe" render $B --frames 0,100000 -o r
  [ ! -e r ] || fail "output written"
  expect_error 1 "frame 100000 out of range" "$exe" view $B --screenshot s.png --frame 100000
  [ ! -e s.png ] || fail "screenshot written"
  expect_error 2 "runs backwards" "$exe" render $B --frames 30-20 -o r
  expect_error 2 "not a frame" "$exe" render $B --frames 1,x -o r
  [ ! -e r ] || fail "output written"
  ;;
unknown_measure)
  bundle
  expect_error 2 "unknown measure 'volume'.*asymmetry_mm.*groove_depth_mm.*displacement_mm.*mean_curvature" \
      "$exe" render $B --frames 0 --measure volume -o r
  expect_error 2 "unknown view 'axial'" "$exe" render $B --frames 0 --view axial -o r
  expect_error 2 "unknown measure" "$exe" view $B --measure volume
  expect_error 1 "no part named 'jaw'.*tongue" "$exe" render $B --frames 0 --hide jaw -o r
  [ ! -e r ] || fail "output written"
  ;;
no_display)
  bundle
  expect_error 1 "no X display.*xvfb-run" env DISPLAY= "$exe" render $B --frames 0 -o r
  [ ! -e r ] || fail "output written"
  expect_error 1 "no X display.*artimate render.*xvfb-run" env DISPLAY= "$exe" view $B
  expect_error 1 "no X display.*xvfb-run" env DISPLAY= "$exe" view $B --screenshot s.png
  [ ! -e s.png ] || fail "screenshot written"
  ;;
*)
  fail "unknown case $case"
  ;;
esac
echo "ok: $case"
