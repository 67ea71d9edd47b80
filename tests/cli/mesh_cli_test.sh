#!/usr/bin/env bash
# CLI tests of `artimate mri-import` and `artimate mesh ...` (run by CTest:
# mesh_cli_test.sh ARTIMATE WORKDIR SHARED_DATA CASE). Inputs are made here (python3's
# struct module writes the volumes); each case exits non-zero on failure.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
exe="$1"; work="$2"; shared="$3"; case="$4"
rm -rf "$work"; mkdir -p "$work"; cd "$work" || exit 1

expect_error() { expect_error_exit "$@"; }
need_shared() { [ -d "$shared/models/artisynth" ] || { echo "shared data absent: skipped"; exit 0; }; }

# label_volume FILE.mha: 40×36×30 uint8 MetaImage, 1 mm (1.5 mm slices), label 1 a ball of
# radius 9 mm, label 2 one of radius 6.5 mm; label 5 absent.
label_volume() {
  python3 - "$1" <<'PY'
import struct, sys
nx, ny, nz, sz = 40, 36, 30, 1.5
with open(sys.argv[1], "wb") as f:
    f.write(("ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
             "Offset = -20 -18 -22\nElementSpacing = 1 1 %g\nDimSize = %d %d %d\n"
             "ElementType = MET_UCHAR\nElementDataFile = LOCAL\n" % (sz, nx, ny, nz)).encode())
    data = bytearray()
    for k in range(nz):
        for j in range(ny):
            for i in range(nx):
                x, y, z = i, j, k * sz
                v = 0
                if (x - 15) ** 2 + (y - 18) ** 2 + (z - 22) ** 2 <= 81: v = 1
                if (x - 32) ** 2 + (y - 18) ** 2 + (z - 22) ** 2 <= 42.25: v = 2
                data.append(v)
    f.write(bytes(data))
PY
}

# singular_nifti FILE.nii: a valid NIfTI-1 header (uint8 4×4×4) whose sform rows are zero.
singular_nifti() {
  python3 - "$1" <<'PY'
import struct, sys
h = bytearray(348)
struct.pack_into("<i", h, 0, 348)
struct.pack_into("<8h", h, 40, 3, 4, 4, 4, 1, 1, 1, 1)
struct.pack_into("<hh", h, 70, 2, 8)                    # datatype uint8, bitpix 8
struct.pack_into("<8f", h, 76, 1, 1, 1, 1, 1, 1, 1, 1)  # pixdim
struct.pack_into("<f", h, 108, 352.0)                   # vox_offset
struct.pack_into("<f", h, 112, 1.0)                     # scl_slope
h[123] = 2                                              # xyzt_units: mm
struct.pack_into("<hh", h, 252, 0, 1)                   # qform_code 0, sform_code 1
struct.pack_into("<12f", h, 280, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3)
h[344:348] = b"n+1\0"
with open(sys.argv[1], "wb") as f:
    f.write(bytes(h) + b"\0\0\0\0" + bytes([1] * 64))
PY
}

case "$case" in
mri_import_labels)
  label_volume seg.mha
  "$exe" mri-import seg.mha --label 1 --label 2 --edge-length 1.5 -o part.obj --json report.json \
    > out.txt 2> err.txt || fail "mri-import failed: $(cat err.txt)"
  [ -s part_label1.obj ] && [ -s part_label2.obj ] || fail "parts not written: $(ls)"
  grep -q "label 1 -> part_label1.obj" out.txt || fail "no summary: $(cat out.txt)"
  grep -q "ok: closed" out.txt || fail "no check in summary"
  python3 - <<'PY' || fail "report check"
import json, math
r = json.load(open("report.json"))
assert r["kind"] == "volume" and r["volume_file"]["format"] == "metaimage", r
assert r["volume"]["voxel_size_mm"] == [1.0, 1.0, 1.5], r["volume"]
p1, p2 = r["parts"]
for p, radius in ((p1, 9.0), (p2, 6.5)):
    assert p["check"]["ok"], p["check"]
    exact = 4 / 3 * math.pi * radius ** 3
    assert abs(p["volume_mm3"] / exact - 1) < 0.06, (p["name"], p["volume_mm3"], exact)
    assert p["hausdorff_mm"]["symmetric"] < 1.5, p["hausdorff_mm"]
    assert p["genus"] == 0
assert p1["output"] == "part_label1.obj"
# Centre of label 1: offset + (15, 18, 22) mm.
ext = p1["bounding_box_mm"]
c = [(a + b) / 2 for a, b in zip(ext["min"], ext["max"])]
assert all(abs(x - y) < 0.5 for x, y in zip(c, [-5, 0, 0])), c
PY
  # The written parts pass `mesh check`, and existing outputs are not overwritten.
  "$exe" mesh check part_label1.obj > check.txt || fail "check of the output failed"
  expect_error 1 "exists.*--force" "$exe" mri-import seg.mha --label 1 -o part_label1.obj
  ;;
mri_import_head)
  need_shared
  "$exe" -q mri-import "$shared/mri/vtk-headmr/HeadMRVolume.mhd" --threshold 50 -o head.ply \
    --json - > report.json || fail "mri-import failed"
  [ -s head.ply ] || fail "head.ply not written"
  python3 - <<'PY' || fail "report check"
import json
r = json.load(open("report.json"))
p = r["parts"][0]
assert p["check"]["ok"] and p["check"]["closed"] and p["check"]["outward_oriented"], p["check"]
e = p["bounding_box_mm"]["extent"]
assert all(120 < x < 260 for x in e), e
assert r["volume"]["dimensions"] == [48, 62, 42]
PY
  ;;
mri_import_surface)
  need_shared
  "$exe" mri-import "$shared/models/artisynth/badintongue.obj" --edge-length 1 -o tongue.stl \
    --json r.json > out.txt || fail "mri-import failed"
  grep -Eq "unit +m [(]bounding box[)]" out.txt || fail "unit not reported: $(cat out.txt)"
  python3 - <<'PY' || fail "report check"
import json
r = json.load(open("r.json"))
p = r["parts"][0]
assert r["surface"]["unit_source"] == "bounding box"
assert p["check"]["ok"], p
assert p["hausdorff_mm"]["symmetric"] < 0.5, p["hausdorff_mm"]
assert 0.8 < p["edge_mm"]["mean"] < 1.2, p["edge_mm"]
PY
  ;;
bad_inputs)
  label_volume seg.mha
  : > empty.nii
  printf 'not an image\n' > text.mha
  singular_nifti singular.nii
  printf 'v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nf 1 2 3\n' > tri.obj
  expect_error 1 "seg.mha: label 5 is absent [(]labels present: 0, 1, 2[)]" \
    "$exe" mri-import seg.mha --label 5 -o out.obj
  nothing_written out.obj
  expect_error 1 "seg.mha: threshold 7 yields nothing" "$exe" mri-import seg.mha --threshold 7 -o out.obj
  nothing_written out.obj
  expect_error 1 "empty.nii: .*empty" "$exe" mri-import empty.nii --label 1 -o out.obj
  nothing_written out.obj
  expect_error 1 "text.mha: .*not a MetaImage" "$exe" mri-import text.mha --label 1 -o out.obj
  nothing_written out.obj
  expect_error 1 "singular.nii: .*singular" "$exe" mri-import singular.nii --label 1 -o out.obj
  nothing_written out.obj
  expect_error 1 "tri.obj: .*cannot be repaired" "$exe" mri-import tri.obj -o out.obj
  nothing_written out.obj
  expect_error 1 "no-such.nii: no such file" "$exe" mri-import no-such.nii --label 1 -o out.obj
  nothing_written out.obj
  expect_error 1 "tri.obj: .*cannot be repaired" "$exe" mesh repair tri.obj -o out.obj
  nothing_written out.obj
  # Usage errors: exit 2.
  expect_error 2 "--label N" "$exe" mri-import seg.mha -o out.obj
  expect_error 2 "excludes" "$exe" mri-import seg.mha --label 1 --threshold 3 -o out.obj
  expect_error 2 "apply to volumes" "$exe" mri-import tri.obj --label 1 -o out.obj
  expect_error 2 "--edge-length" "$exe" mri-import seg.mha --label 1 --edge-length -1 -o out.obj
  nothing_written out.obj
  ;;
mesh_tools)
  need_shared
  tongue="$shared/models/artisynth/badintongue.obj"
  "$exe" mesh check "$tongue" > out.txt || fail "check failed on the tongue"
  grep -Eq "closed +yes" out.txt || fail "check output: $(cat out.txt)"
  "$exe" mesh check "$tongue" --json > c.json || fail "check --json"
  python3 -c "import json; j=json.load(open('c.json')); assert j['check']['ok'] and j['faces']==736, j" \
    || fail "check json"
  # Convert to a millimetre PLY; the unit is inferred when read back.
  "$exe" -q mesh convert "$tongue" t_mm.ply --output-unit mm || fail "convert"
  "$exe" mesh check t_mm.ply > out.txt || fail "check of the converted mesh"
  grep -q "mm (inferred" out.txt || fail "unit of t_mm.ply: $(cat out.txt)"
  # An STL soup: the STL reader welds; repair leaves it closed; an open box fails the check.
  "$exe" -q mesh convert "$tongue" soup.stl --ascii || fail "convert to STL"
  "$exe" -q mesh repair soup.stl -o fixed.obj --json > r.json || fail "repair"
  python3 -c "import json; j=json.load(open('r.json')); assert j['check']['ok'], j" || fail "repair json"
  printf 'v 0 0 0\nv 0.05 0 0\nv 0.05 0.05 0\nv 0 0.05 0\nv 0 0 0.05\nv 0.05 0 0.05\nv 0.05 0.05 0.05\nv 0 0.05 0.05\nf 1 3 2\nf 1 4 3\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n' > open.obj
  "$exe" mesh check open.obj > out.txt 2> err.txt && fail "check passed an open box"
  grep -q "open.obj: failed: not closed" err.txt || fail "check error: $(cat err.txt)"
  "$exe" -q mesh repair open.obj -o closed.obj --no-fair || fail "repair of the open box"
  "$exe" mesh check closed.obj --json > c.json || fail "repaired box fails the check"
  python3 -c "import json; j=json.load(open('c.json')); assert abs(j['volume_mm3']-125000)<1e-3, j" \
    || fail "repaired box volume"
  # Remesh to 2 mm.
  "$exe" mesh remesh "$tongue" -o r2.vtp --edge-length 2 --json > rm.json || fail "remesh"
  python3 -c "import json; j=json.load(open('rm.json')); assert 1.6<j['edge_mm_after']['mean']<2.4 and j['check']['ok'], j" \
    || fail "remesh json"
  expect_error 2 "--edge-length" "$exe" mesh remesh "$tongue" -o r3.obj
  ;;
mesh_register)
  need_shared
  tongue="$shared/models/artisynth/badintongue.obj"
  # Landmarks moved by R_z(90°) and (1, 2, 3) mm.
  cat > pairs.csv <<'CSV'
# MRI -> EMA
name,source_x,source_y,source_z,target_x,target_y,target_z
a,0,0,0,1,2,3
b,10,0,0,1,12,3
c,0,20,0,-19,2,3
d,0,0,30,1,2,33
CSV
  printf 'name,x_mm,y_mm,z_mm,role\nTTip,10,0,0,tongue\n' > seeds.csv
  "$exe" mesh register "$tongue" --landmarks pairs.csv -o moved.obj --seeds seeds.csv \
    --seeds-out moved_seeds.csv --json > reg.json 2> err.txt || fail "register: $(cat err.txt)"
  python3 - <<'PY' || fail "register json"
import json
j = json.load(open("reg.json"))
assert j["max_mm"] < 1e-9, j
assert abs(j["translation_mm"][0] - 1) < 1e-9 and abs(j["translation_mm"][2] - 3) < 1e-9, j
assert abs(j["rotation"][1][0] - 1) < 1e-12, j["rotation"]
assert set(j["residuals_mm"]) == {"a", "b", "c", "d"}
PY
  grep -Eq "^TTip,1(\.0*)?,12(\.0*)?,3(\.0*)?,tongue$" moved_seeds.csv || fail "moved seeds: $(cat moved_seeds.csv)"
  "$exe" mesh check moved.obj > /dev/null || fail "moved mesh fails the check"
  printf 'name,source_x,source_y,source_z,target_x,target_y,target_z\na,0,0,0,1,2,x\n' > bad.csv
  expect_error 1 "bad.csv:2: target_z of 'a': expected a number, found 'x'" \
    "$exe" mesh register "$tongue" --landmarks bad.csv -o m2.obj
  nothing_written m2.obj
  head -4 pairs.csv > two.csv
  expect_error 1 "two.csv: registration needs at least 3 landmark pairs, got 2" \
    "$exe" mesh register "$tongue" --landmarks two.csv -o m2.obj
  nothing_written m2.obj
  ;;
mesh_tetrahedralize)
  need_shared
  "$exe" mesh tetrahedralize "$shared/models/artisynth/badintongue.obj" -o tongue.vtu \
    > out.txt 2> err.txt || fail "tetrahedralize: $(cat err.txt)"
  [ -s tongue.vtu ] || fail "tongue.vtu not written"
  head -c 200 tongue.vtu | grep -q "UnstructuredGrid" || fail "not a .vtu"
  grep -q "tetrahedra" err.txt || fail "no note: $(cat err.txt)"
  printf 'v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nf 1 2 3\n' > tri.obj
  expect_error 1 "tri.obj" "$exe" mesh tetrahedralize tri.obj -o t.vtu
  nothing_written t.vtu
  expect_error 2 "[.]vtu" "$exe" mesh tetrahedralize tri.obj -o t.obj
  ;;
mesh_decimate)
  # Bad input needs no shared data: a non-manifold edge, usage errors.
  printf 'v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nv 0 -0.05 0\nv 0 0 0.05\nf 1 2 3\nf 2 1 4\nf 1 2 5\n' > nm.obj
  expect_error 1 "nm.obj: decimation [(]OpenMesh[)] needs an oriented manifold surface: 1 edges used by three" \
    "$exe" mesh decimate nm.obj -o d.obj --faces 2
  nothing_written d.obj
  expect_error 2 "--faces N or --ratio R" "$exe" mesh decimate nm.obj -o d.obj
  expect_error 2 "excludes" "$exe" mesh decimate nm.obj -o d.obj --faces 2 --ratio 0.5
  expect_error 2 "--ratio" "$exe" mesh decimate nm.obj -o d.obj --ratio 1.5
  expect_error 2 "--method" "$exe" mesh decimate nm.obj -o d.obj --ratio 0.5 --method pmp
  nothing_written d.obj
  need_shared
  tongue="$shared/models/artisynth/badintongue.obj"
  "$exe" mesh decimate "$tongue" -o half.ply --ratio 0.5 --json --hausdorff > d.json 2> err.txt \
    || fail "decimate: $(cat err.txt)"
  grep -q "decimated .*736 -> 36[78] faces (target 368, target reached)" err.txt || fail "note: $(cat err.txt)"
  python3 - <<'PY' || fail "decimate json"
import json
j = json.load(open("d.json"))
assert j["method"] == "openmesh" and j["input_faces"] == 736 and j["target_faces"] == 368, j
assert j["faces"] in (367, 368) and j["stopped_by"] == "target reached", j
assert j["check"]["ok"], j["check"]
assert 0 < j["hausdorff_mm"]["symmetric"] < 4.0, j["hausdorff_mm"]  # measured 3.06
assert j["quality_after"]["aspect_max"] <= 10.0 * (1 + 1e-6) or j["quality_after"]["aspect_max"] <= j["quality_before"]["aspect_max"], j
assert j["blocked_collapses"]["legal"] > 0, j
PY
  "$exe" mesh check half.ply > out.txt || fail "decimated tongue fails the check: $(cat out.txt)"
  "$exe" -q mesh decimate "$tongue" -o v.obj --faces 200 --method vtk --json > v.json || fail "vtk decimate"
  python3 -c "import json; j=json.load(open('v.json')); assert j['method']=='vtk' and 190<=j['faces']<=210, j" \
    || fail "vtk json"
  # mri-import with either decimater reports which one ran.
  label_volume seg.mha
  for m in openmesh vtk; do
    "$exe" -q mri-import seg.mha --label 1 --target-faces 300 --decimation $m -o $m.obj --json $m.json \
      || fail "mri-import --decimation $m"
    python3 -c "import json,sys; p=json.load(open('$m.json'))['parts'][0]; assert p['decimation']['method']=='$m' and p['check']['ok'], p" \
      || fail "mri-import report ($m)"
  done
  ;;
*)
  fail "unknown case $case"
  ;;
esac
echo "ok: $case"
