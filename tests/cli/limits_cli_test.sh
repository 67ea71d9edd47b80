#!/usr/bin/env bash
# CLI tests of declared sizes (issue 17): every command fed its worst inputs — headers that
# declare more than the file holds or than the memory limit allows, and damaged manifests —
# ends with exit 1 and one line naming the file, never std::bad_alloc, std::length_error or
# a library's bare exception text; nothing is written. Run by CTest:
#   limits_cli_test.sh ARTIMATE WORKDIR CASE
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
exe="$1"; work="$2"; case="$3"
rm -rf "$work"; mkdir -p "$work"; cd "$work" || exit 1

# nifti FILE NX NY NZ DATA_BYTES: a NIfTI-1 single-file header (uint16) and that much data.
nifti() {
  python3 - "$@" <<'PY'
import struct, sys
f, nx, ny, nz, n = sys.argv[1], *map(int, sys.argv[2:])
h = bytearray(348)
struct.pack_into("<i", h, 0, 348)
struct.pack_into("<8h", h, 40, 3, nx, ny, nz, 1, 1, 1, 1)
struct.pack_into("<hh", h, 70, 512, 16)
struct.pack_into("<8f", h, 76, 1, 1, 1, 1, 1, 1, 1, 1)
struct.pack_into("<f", h, 108, 352.0)
h[123] = 2
h[344:348] = b"n+1\0"
open(f, "wb").write(bytes(h) + b"\0" * 4 + b"\1" * n)
PY
}

# no_bare_text: the one error line is not a library's or the runtime's own text.
no_bare_text() {
  ! grep -Eq "bad_alloc|length_error|std::|\[json\.exception|type_error|basic_string" err.txt ||
    fail "bare exception text: $(cat err.txt)"
}

check() { # check REGEX CMD...: exit 1, one line naming the file, no bare text, no output
  expect_error_exit 1 "$@"
  no_bare_text
  nothing_written out.obj
}

case "$case" in
mri_nifti)
  # 30000³ int16 voxels: 54 TB declared in a 400-byte file.
  python3 - <<'PY'
import struct
h = bytearray(348)
struct.pack_into("<i", h, 0, 348)
struct.pack_into("<8h", h, 40, 3, 30000, 30000, 30000, 1, 1, 1, 1)
struct.pack_into("<hh", h, 70, 512, 16)
struct.pack_into("<8f", h, 76, 1, 1, 1, 1, 1, 1, 1, 1)
struct.pack_into("<f", h, 108, 352.0)
h[344:348] = b"n+1\0"
open("huge.nii", "wb").write(bytes(h) + b"\0" * 52)
PY
  check "huge.nii: declares [0-9]+ voxel values \(30000 x 30000 x 30000.*over the limit.*--memory-limit" \
    "$exe" mri-import huge.nii --label 1 -o out.obj
  nifti cut.nii 100 100 100 5000
  check "cut.nii: declares 1000000 voxel values.*only 5000 bytes" "$exe" mri-import cut.nii --label 1 -o out.obj
  # A limit given on the command line is the one named.
  nifti mid.nii 1000 1000 1000 10
  check "mid.nii: .*over the limit of 1.0 GiB" "$exe" --memory-limit 1G mri-import mid.nii --label 1 -o out.obj
  ;;
mri_metaimage)
  printf 'ObjectType = Image\nNDims = 3\nDimSize = 100000 100000 100000\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n' > huge.mha
  head -c 100 /dev/zero >> huge.mha
  check "huge.mha: declares [0-9]+ voxel values \(100000 x 100000 x 100000.*limit" \
    "$exe" mri-import huge.mha --threshold 1 -o out.obj
  printf 'NDims = 3\nDimSize = 64 64 64\nElementType = MET_SHORT\nElementDataFile = gone.raw\n' > detached.mhd
  head -c 10 /dev/zero > gone.raw
  check "gone.raw: declares 262144 voxel values.*only 10 bytes" "$exe" mri-import detached.mhd --threshold 1 -o out.obj
  ;;
mri_nrrd)
  printf 'NRRD0004\ntype: float\ndimension: 3\nsizes: 40000 40000 40000\nencoding: raw\n\n' > huge.nrrd
  check "huge.nrrd: declares .*40000 x 40000 x 40000.*over the limit" "$exe" mri-import huge.nrrd --threshold 1 -o out.obj
  ;;
mesh_counts)
  python3 - <<'PY'
open("huge.ply", "wb").write(b"ply\nformat binary_little_endian 1.0\nelement vertex 1099511627776\n"
    b"property float x\nproperty float y\nproperty float z\nelement face 1\n"
    b"property list uchar int vertex_indices\nend_header\n" + b"\0" * 64)
open("junk.ply", "w").write("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
    "property float z\nelement junk 1099511627776\nend_header\n0 0 0\n1 0 0\n0 1 0\n")
open("big.vtk", "w").write("# vtk DataFile Version 4.2\nx\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n"
    "0 0 0 1 0 0 0 1 0\nPOLYGONS 1 4\n9223372036854775807 0 1 2\n")
open("big.off", "w").write("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n9223372036854775807 0 1 2\n")
open("big.stl", "wb").write(b"\0" * 80 + b"\xff\xff\xff\xff" + b"\0" * 50)
PY
  for m in huge.ply junk.ply big.vtk big.off big.stl; do # (lib.sh's nothing_written uses $f)
    check "$m" "$exe" mesh check "$m"
    check "$m" "$exe" mesh convert "$m" out.obj
    check "$m" "$exe" mri-import "$m" --edge-length 2 -o out.obj
  done
  ;;
manifest)
  # Damaged manifests: wrong member types must name the file and the member.
  mkdir -p b
  for tail in '"parts": [{"name": "t", "binding": "skinned", "tongue": "yes"}]' \
              '"skinning": {"virtual_coils": 3}' \
              '"tongue": {"midsagittal_plane": 5}' \
              '"coils": [{"coil": "a", "role": "tongue", "node": 7}]' \
              '"num_frames": 1e999'; do
    printf '{"format": "artimate-bundle", "format_version": 2, "units": {"length": "m", "time": "s"}, "frame_rate_hz": 100, %s}' "$tail" > b/manifest.json
    expect_error_exit 1 "b/manifest.json" "$exe" audit b --out a
    no_bare_text
    nothing_written a
  done
  printf '{"format": "artimate-bundle", ' > b/manifest.json
  expect_error_exit 1 "b/manifest.json: byte [0-9]+: not valid JSON" "$exe" audit b --out a
  no_bare_text
  ;;
*) fail "unknown case $case" ;;
esac
echo "ok: $case"
