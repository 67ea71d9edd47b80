// Tests of pipeline/mri_import: a hand-written MetaImage label volume with two labels and an
// oblique TransformMatrix, the ArtiSynth tongue as a millimetre STL soup, reports, errors.
#include "pipeline/mri_import.h"

#include "core/error.h"
#include "helpers.h"
#include "mesh/check.h"
#include "mesh/io.h"
#include "mesh/measures.h"

#include <Eigen/Geometry>

#include <cmath>
#include <fstream>
#include <string>

namespace artimate::pipeline {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Blob {
  int label;
  Eigen::Vector3d centre_mm; ///< in scaled index space (ijk ⊙ spacing)
  Eigen::Vector3d axes_mm;
};

/// Writes a MetaImage (.mha, uint8, data inline) by hand: the format is a text header
/// ending in "ElementDataFile = LOCAL" and the raw voxels, i fastest.
void write_mha(const std::filesystem::path& file, const Eigen::Vector3i& dims,
               const Eigen::Vector3d& spacing_mm, const Eigen::Vector3d& offset_mm,
               const Eigen::Matrix3d& direction, const std::vector<Blob>& blobs) {
  std::ofstream out(file, std::ios::binary);
  out << "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n";
  out << "TransformMatrix =";
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) out << ' ' << direction(r, c); // one axis per triple
  out << "\nOffset = " << offset_mm[0] << ' ' << offset_mm[1] << ' ' << offset_mm[2] << '\n';
  out << "ElementSpacing = " << spacing_mm[0] << ' ' << spacing_mm[1] << ' ' << spacing_mm[2] << '\n';
  out << "DimSize = " << dims[0] << ' ' << dims[1] << ' ' << dims[2] << '\n';
  out << "ElementType = MET_UCHAR\nElementDataFile = LOCAL\n";
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i) {
        const Eigen::Vector3d p = Eigen::Vector3d(i, j, k).cwiseProduct(spacing_mm);
        char v = 0;
        for (const Blob& b : blobs)
          if (((p - b.centre_mm).array() / b.axes_mm.array()).square().sum() <= 1.0) v = char(b.label);
        out.put(v);
      }
}

TEST(MriImportTest, two_labels_of_an_oblique_metaimage_become_two_clean_parts_in_world_space) {
  test::ScratchDir dir;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.6, Eigen::Vector3d(0.2, -1, 0.5).normalized()).toRotationMatrix();
  const Eigen::Vector3d offset(-30.0, 12.5, 80.0);
  const Eigen::Vector3d spacing(0.9, 0.9, 1.4);
  const std::vector<Blob> blobs = {{2, {20, 18, 20}, {12, 9, 10}}, {4, {40, 20, 20}, {5, 6, 7}}};
  write_mha(dir / "seg.mha", {54, 40, 30}, spacing, offset, R, blobs);
  MriImportOptions o;
  o.labels = {2, 4};
  o.edge_length_m = 1e-3;
  const MriImportResult r = mri_import(dir / "seg.mha", o);
  ASSERT_EQ(r.parts.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const Blob& b = blobs[i];
    const MriImportPart& p = r.parts[i];
    EXPECT_EQ(p.label, b.label);
    EXPECT_TRUE(mesh::check_mesh(p.mesh).is_ok()) << mesh::check_mesh(p.mesh).summary;
    const double exact = 4.0 / 3.0 * kPi * b.axes_mm.prod() * 1e-9;
    EXPECT_NEAR(mesh::signed_volume(p.mesh) / exact, 1.0, 0.03) << p.name;
    const Eigen::Vector3d centre_world_m = (offset + R * b.centre_mm) * 1e-3;
    EXPECT_LT((mesh::volume_centroid(p.mesh) - centre_world_m).norm(), 0.2e-3) << p.name;
    EXPECT_NEAR(mesh::edge_length_stats(p.mesh).mean, 1e-3, 0.25e-3);
    const nlohmann::json& pr = r.report["parts"][i];
    EXPECT_EQ(pr["label"], b.label);
    EXPECT_EQ(pr["components"]["found"], 1);
    EXPECT_EQ(pr["genus"], 0);
    EXPECT_TRUE(pr["check"]["ok"].get<bool>());
    EXPECT_LT(pr["hausdorff_mm"]["symmetric"].get<double>(), 1.4);
    EXPECT_NEAR(pr["volume_mm3"].get<double>(), mesh::signed_volume(p.mesh) * 1e9, 1e-6);
  }
  EXPECT_EQ(r.report["kind"], "volume");
  EXPECT_EQ(r.report["volume_file"]["format"], "metaimage");
  EXPECT_NEAR(r.report["volume"]["voxel_size_mm"][2].get<double>(), 1.4, 1e-6); // float in VTK
  EXPECT_FALSE(r.report["volume"]["direction_is_identity"].get<bool>());
  EXPECT_GT(r.timings.size(), 8u);
  const auto paths = part_output_paths(dir / "tongue.obj", r);
  ASSERT_EQ(paths.size(), 2u);
  EXPECT_EQ(paths[0], dir / "tongue_label2.obj");
  EXPECT_EQ(paths[1], dir / "tongue_label4.obj");
  write_parts(r, dir / "tongue.obj");
  EXPECT_EQ(mesh::read_mesh(paths[1]).mesh.num_faces(), r.parts[1].mesh.num_faces());
}

TEST(MriImportTest, artisynth_tongue_as_a_millimetre_stl_soup_is_welded_remeshed_and_kept) {
  ARTIMATE_REQUIRE_SHARED_DATA(data);
  test::ScratchDir dir;
  const mesh::SurfaceMesh tongue = mesh::read_mesh(data / "models/artisynth/badintongue.obj").mesh;
  mesh::WriteMeshOptions w;
  w.unit = LengthUnit::millimetre;
  mesh::write_mesh(tongue, dir / "tongue_mm.stl", w);
  MriImportOptions o;
  o.edge_length_m = 1e-3;
  const MriImportResult r = mri_import(dir / "tongue_mm.stl", o);
  ASSERT_EQ(r.parts.size(), 1u);
  EXPECT_EQ(r.report["surface"]["unit"], "mm");
  EXPECT_EQ(r.report["surface"]["unit_source"], "bounding box");
  EXPECT_EQ(r.report["surface"]["welded_vertices"], 3 * tongue.num_faces() - tongue.num_vertices());
  const nlohmann::json& p = r.report["parts"][0];
  EXPECT_TRUE(p["check"]["ok"].get<bool>());
  EXPECT_LT(p["hausdorff_mm"]["symmetric"].get<double>(), 0.5);
  // float32 STL coordinates: volume within 1 % of the original's.
  EXPECT_NEAR(mesh::signed_volume(r.parts[0].mesh) / mesh::signed_volume(tongue), 1.0, 0.01);
  MriImportOptions given = o;
  given.surface_unit = LengthUnit::millimetre;
  EXPECT_EQ(mri_import(dir / "tongue_mm.stl", given).report["surface"]["unit_source"], "given");
}

TEST(MriImportTest, bad_options_and_inputs_are_errors_naming_the_file) {
  test::ScratchDir dir;
  write_mha(dir / "seg.mha", {12, 12, 12}, {1, 1, 1}, {0, 0, 0}, Eigen::Matrix3d::Identity(),
            {{3, {6, 6, 6}, {3, 3, 3}}});
  auto expect_error = [&](const MriImportOptions& o, const std::filesystem::path& f,
                          const std::string& text) {
    try {
      mri_import(f, o);
      ADD_FAILURE() << "no error: " << text;
    } catch (const std::exception& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(f.filename().string()), std::string::npos) << what;
      EXPECT_NE(what.find(text), std::string::npos) << what;
    }
  };
  MriImportOptions none;
  expect_error(none, dir / "seg.mha", "--label N");
  MriImportOptions absent;
  absent.labels = {9};
  expect_error(absent, dir / "seg.mha", "label 9 is absent (labels present: 0, 3)");
  MriImportOptions high;
  high.threshold = 100.0;
  expect_error(high, dir / "seg.mha", "threshold 100 yields nothing");
  {
    std::ofstream(dir / "tri.obj") << "v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nf 1 2 3\n";
  }
  MriImportOptions surface;
  expect_error(surface, dir / "tri.obj", "cannot be repaired");
  MriImportOptions labelled;
  labelled.labels = {1};
  expect_error(labelled, dir / "tri.obj", "apply to volumes");
  MriImportOptions bad_edge;
  bad_edge.edge_length_m = -1.0;
  EXPECT_THROW(mri_import(dir / "tri.obj", bad_edge), InputError);
  EXPECT_THROW(mri_import(dir / "missing.nii", absent), IoError);
}

} // namespace
} // namespace artimate::pipeline
