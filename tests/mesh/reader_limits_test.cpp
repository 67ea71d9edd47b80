// Declared sizes against the file and the memory limit (issue 17): MRI headers are sized
// before VTK allocates (mesh/volume_header.h); mesh readers refuse counts the file cannot
// hold; and the reproducers the fuzzers found stay fixed (each a few bytes built here).

#include "helpers.h"

#include "core/error.h"
#include "core/limits.h"
#include "mesh/io.h"
#include "mesh/mri_volume.h"
#include "mesh/volume_header.h"

#include <gtest/gtest.h>

#include <cstring>
#include <functional>
#include <fstream>
#include <string>

namespace artimate::mesh {
namespace {

namespace fs = std::filesystem;

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const FormatError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("not a FormatError: ") + e.what();
  }
  return "no error";
}

/// A NIfTI-1 single-file header (uint8 unless `datatype` says otherwise) and `data` bytes.
std::string nifti1(std::int16_t nx, std::int16_t ny, std::int16_t nz, std::size_t data,
                   std::int16_t datatype = 2, std::int16_t bitpix = 8) {
  std::string h(352, '\0');
  const std::int32_t size = 348;
  std::memcpy(h.data(), &size, 4);
  const std::int16_t dims[8] = {3, nx, ny, nz, 1, 1, 1, 1};
  std::memcpy(h.data() + 40, dims, sizeof dims);
  std::memcpy(h.data() + 70, &datatype, 2);
  std::memcpy(h.data() + 72, &bitpix, 2);
  const float pixdim[8] = {1, 1, 1, 1, 1, 1, 1, 1};
  std::memcpy(h.data() + 76, pixdim, sizeof pixdim);
  const float offset = 352.0f;
  std::memcpy(h.data() + 108, &offset, 4);
  h[123] = 2;
  std::memcpy(h.data() + 344, "n+1\0", 4);
  return h + std::string(data, '\1');
}

void write(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

TEST(VolumeHeaderTest, nifti_declaring_30000_cubed_voxels_is_refused_before_vtk) {
  test::ScratchDir dir;
  const fs::path f = dir / "huge.nii";
  write(f, nifti1(30000, 30000, 30000, 64));
  const std::string m = message_of([&] { read_volume(f); });
  EXPECT_NE(m.find("huge.nii"), std::string::npos) << m;
  EXPECT_NE(m.find("30000 x 30000 x 30000"), std::string::npos) << m;
  EXPECT_NE(m.find("ARTIMATE_MEMORY_LIMIT"), std::string::npos) << m;
  EXPECT_NE(m.find("--memory-limit"), std::string::npos) << m;
}

TEST(VolumeHeaderTest, nifti_larger_than_its_file_is_refused_naming_the_sizes) {
  test::ScratchDir dir;
  const fs::path f = dir / "cut.nii";
  write(f, nifti1(64, 64, 64, 1000)); // 262144 voxels declared, 1000 bytes present
  const std::string m = message_of([&] { read_volume(f); });
  EXPECT_NE(m.find("cut.nii"), std::string::npos) << m;
  EXPECT_NE(m.find("262144"), std::string::npos) << m;
  EXPECT_NE(m.find("1000 bytes"), std::string::npos) << m;
}

TEST(VolumeHeaderTest, small_nifti_passes_the_checks_and_reads) {
  test::ScratchDir dir;
  const fs::path f = dir / "ok.nii";
  write(f, nifti1(4, 4, 4, 64));
  const VolumeHeader h = parse_volume_header(nifti1(4, 4, 4, 64), f, VolumeFormat::nifti);
  EXPECT_EQ(h.num_values, 64u);
  EXPECT_EQ(h.data_offset, 352u);
  EXPECT_NO_THROW(check_volume_file(f, VolumeFormat::nifti));
  EXPECT_EQ(read_volume(f).volume.num_voxels(), 64);
}

TEST(VolumeHeaderTest, metaimage_dimsize_100000_cubed_is_refused) {
  test::ScratchDir dir;
  const fs::path f = dir / "huge.mha";
  write(f, "ObjectType = Image\nNDims = 3\nDimSize = 100000 100000 100000\n"
           "ElementType = MET_USHORT\nElementDataFile = LOCAL\n" + std::string(100, '\0'));
  const std::string m = message_of([&] { read_volume(f); });
  EXPECT_NE(m.find("huge.mha"), std::string::npos) << m;
  EXPECT_NE(m.find("100000 x 100000 x 100000"), std::string::npos) << m;
  EXPECT_NE(m.find("limit"), std::string::npos) << m;
}

TEST(VolumeHeaderTest, metaimage_with_a_short_detached_file_names_the_data_file) {
  test::ScratchDir dir;
  write(dir / "head.mhd", "NDims = 3\nDimSize = 48 62 42\nElementType = MET_UCHAR\n"
                          "ElementDataFile = head.raw\n");
  write(dir / "head.raw", std::string(1000, '\0'));
  const std::string m = message_of([&] { read_volume(dir / "head.mhd"); });
  EXPECT_NE(m.find("head.raw"), std::string::npos) << m;
  EXPECT_NE(m.find("124992"), std::string::npos) << m;
}

TEST(VolumeHeaderTest, the_shared_head_volume_passes) {
  ARTIMATE_REQUIRE_SHARED_DATA(shared);
  EXPECT_NO_THROW(check_volume_file(shared / "mri/vtk-headmr/HeadMRVolume.mhd", VolumeFormat::metaimage));
}

TEST(VolumeHeaderTest, nrrd_sizes_are_checked_against_the_limit_and_the_file) {
  test::ScratchDir dir;
  write(dir / "huge.nrrd", "NRRD0004\ntype: short\ndimension: 3\nsizes: 50000 50000 50000\n"
                           "encoding: raw\n\n" + std::string(10, '\0'));
  EXPECT_NE(message_of([&] { read_volume(dir / "huge.nrrd"); }).find("over the limit"), std::string::npos);
  write(dir / "cut.nrrd", "NRRD0004\ntype: float\ndimension: 3\nsizes: 10 10 10\nencoding: raw\n\n" +
                              std::string(10, '\0'));
  const std::string m = message_of([&] { read_volume(dir / "cut.nrrd"); });
  EXPECT_NE(m.find("cut.nrrd"), std::string::npos) << m;
  EXPECT_NE(m.find("only 10 bytes"), std::string::npos) << m;
}

TEST(VolumeHeaderTest, dimensions_that_overflow_64_bits_are_a_format_error) {
  const std::string t = "NDims = 3\nDimSize = 4294967296 4294967296 4294967296\nElementDataFile = LOCAL\n";
  EXPECT_THROW(parse_volume_header(t, "x.mha", VolumeFormat::metaimage), FormatError);
  EXPECT_THROW(parse_volume_header("NDims = 3\nDimSize = 4 -4 4\n", "x.mha", VolumeFormat::metaimage),
               FormatError);
}

TEST(VolumeHeaderTest, a_raised_limit_lets_a_large_header_through) {
  const VolumeHeader h = parse_volume_header(nifti1(2000, 2000, 2000, 0), "big.nii", VolumeFormat::nifti);
  const std::uint64_t before = memory_limit_bytes();
  set_memory_limit_bytes(1ull << 40);
  EXPECT_NO_THROW(require_volume_fits(h, "big.nii", std::nullopt));
  set_memory_limit_bytes(1ull << 30);
  EXPECT_THROW(require_volume_fits(h, "big.nii", std::nullopt), FormatError);
  set_memory_limit_bytes(before);
}

// ---- mesh readers ----------------------------------------------------------------------

TEST(MeshReaderLimitsTest, ply_declaring_2_to_the_40_vertices_is_refused) {
  const std::string ply = "ply\nformat binary_little_endian 1.0\nelement vertex 1099511627776\n"
                          "property float x\nproperty float y\nproperty float z\nend_header\n" +
                          std::string(36, '\0');
  const std::string m = message_of([&] { read_mesh_bytes(ply, "huge.ply"); });
  EXPECT_NE(m.find("huge.ply"), std::string::npos) << m;
}

TEST(MeshReaderLimitsTest, ply_element_without_properties_cannot_declare_more_than_the_file) {
  // Found by fuzz_mesh_ply's reasoning: no properties, so nothing consumed per item; the
  // reader looped 2^40 times.
  const std::string ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                          "property float z\nelement junk 1099511627776\nend_header\n0 0 0\n1 0 0\n0 1 0\n";
  const std::string m = message_of([&] { read_mesh_bytes(ply, "junk.ply"); });
  EXPECT_NE(m.find("junk.ply"), std::string::npos) << m;
  EXPECT_NE(m.find("'junk' elements"), std::string::npos) << m;
}

TEST(MeshReaderLimitsTest, legacy_vtk_cell_size_near_int64_max_does_not_overflow) {
  const std::string vtk = "# vtk DataFile Version 4.2\nx\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n"
                          "0 0 0 1 0 0 0 1 0\nPOLYGONS 1 4\n9223372036854775807 0 1 2\n";
  EXPECT_THROW(read_mesh_bytes(vtk, "big.vtk"), FormatError);
  const std::string vtk2 = "# vtk DataFile Version 4.2\nx\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n"
                           "0 0 0 1 0 0 0 1 0\nPOLYGONS 1 4\n3 0 1 1e300\n";
  EXPECT_THROW(read_mesh_bytes(vtk2, "huge-index.vtk"), FormatError);
}

TEST(MeshReaderLimitsTest, off_face_count_near_int64_max_does_not_overflow) {
  const std::string off = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n9223372036854775807 0 1 2\n";
  EXPECT_THROW(read_mesh_bytes(off, "big.off"), FormatError);
}

} // namespace
} // namespace artimate::mesh
