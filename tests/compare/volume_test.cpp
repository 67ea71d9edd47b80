#include "compare/volume.h"

#include "core/error.h"
#include "helpers.h"
#include "mesh/io.h"
#include "mesh/measures.h"
#include "mesh_helpers.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace artimate::compare {
namespace {

using mesh::signed_volume; // the meter lives in mesh/volume_meter.h; its tests stay beside the series
using mesh::VolumeMeter;
using test::unit_cube;

bool same(const Eigen::MatrixX3d& a, const Eigen::MatrixX3d& b) {
  return a.rows() == b.rows() && (a.array() == b.array()).all();
}
bool same(const Eigen::MatrixX3i& a, const Eigen::MatrixX3i& b) {
  return a.rows() == b.rows() && (a.array() == b.array()).all();
}

TEST(VolumeSeriesTest, unit_cube_has_unit_volume) {
  const mesh::SurfaceMesh cube = unit_cube();
  EXPECT_EQ(signed_volume(cube.vertices, cube.faces), 1.0);
  EXPECT_EQ(VolumeMeter(cube)(cube.vertices), 1.0);
  EXPECT_EQ(VolumeMeter(cube).num_faces(), 12);
  EXPECT_EQ(VolumeMeter(cube).required_vertices(), 8);
}

TEST(VolumeSeriesTest, uniform_scale_gives_cube_of_scale_exactly) {
  const mesh::SurfaceMesh cube = unit_cube();
  const VolumeMeter meter(cube);
  const double v0 = meter(cube.vertices);
  // Scales with few mantissa bits keep every product exact: V/V0 == s³ bit for bit.
  for (const double s : {0.5, 0.75, 1.5, 2.0, 1.25}) {
    const Eigen::MatrixX3d posed = cube.vertices * s;
    EXPECT_EQ(meter(posed) / v0, s * s * s) << "s = " << s;
  }
  // Any scale: exact up to rounding.
  for (const double s : {0.9, 1.1, 1.0 / 3.0}) {
    const Eigen::MatrixX3d posed = cube.vertices * s;
    EXPECT_NEAR(meter(posed) / v0, s * s * s, 1e-15) << "s = " << s;
  }
}

TEST(VolumeSeriesTest, rigid_motion_keeps_the_volume) {
  const mesh::SurfaceMesh cube = unit_cube();
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, -2.0, 0.5).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(-0.04, 0.01, 0.02);
  const double s = 0.02; // a tongue-sized cube, metres
  const Eigen::MatrixX3d posed = ((cube.vertices * s) * r.transpose()).rowwise() + t.transpose();
  EXPECT_NEAR(signed_volume(posed, cube.faces), s * s * s, 1e-18);
}

TEST(VolumeSeriesTest, inverted_faces_give_negative_volume) {
  const mesh::SurfaceMesh inverted = test::inverted_cube();
  EXPECT_EQ(signed_volume(inverted.vertices, inverted.faces), -1.0);
}

TEST(VolumeSeriesTest, no_faces_gives_zero) {
  const Eigen::MatrixX3i faces(0, 3);
  const Eigen::MatrixX3d vertices(0, 3);
  EXPECT_EQ(signed_volume(vertices, faces), 0.0);
}

TEST(VolumeSeriesTest, agrees_with_mesh_signed_volume_on_real_tongue) {
  ARTIMATE_REQUIRE_SHARED_DATA(data);
  const mesh::SurfaceMesh tongue =
      mesh::read_mesh(data / "models/artisynth/badintongue.obj").mesh;
  const double reference = mesh::signed_volume(tongue);
  ASSERT_GT(reference, 0.0);
  const VolumeMeter meter(tongue);
  EXPECT_NEAR(meter(tongue.vertices), reference, 1e-12 * reference);
  // The same mesh scaled by 1.1 about the origin: V/V0 = 1.331 up to rounding.
  const Eigen::MatrixX3d posed = tongue.vertices * 1.1;
  EXPECT_NEAR(meter(posed) / meter(tongue.vertices), 1.331, 1e-12);
}

TEST(VolumeSeriesTest, rejects_bad_meshes_unchanged) {
  const mesh::SurfaceMesh cube = unit_cube();
  Eigen::MatrixX3i bad_faces = cube.faces;
  bad_faces(3, 1) = -1;
  const Eigen::MatrixX3i bad_faces0 = bad_faces;
  EXPECT_THROW(VolumeMeter{bad_faces}, InputError);
  EXPECT_THROW(signed_volume(cube.vertices, bad_faces), InputError);
  EXPECT_TRUE(same(bad_faces, bad_faces0));

  mesh::SurfaceMesh out_of_range = cube;
  out_of_range.faces(0, 0) = 8;
  EXPECT_THROW(VolumeMeter{out_of_range}, InputError);

  const VolumeMeter meter(cube);
  const Eigen::MatrixX3d too_few = cube.vertices.topRows(7);
  const Eigen::MatrixX3d too_few0 = too_few;
  EXPECT_THROW(meter(too_few), InputError);
  EXPECT_TRUE(same(too_few, too_few0));

  Eigen::MatrixX3d non_finite = cube.vertices;
  non_finite(5, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(meter(non_finite), InputError);
  try {
    meter(non_finite);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("posed vertex 5"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(std::isnan(non_finite(5, 2)));
  EXPECT_TRUE(same(cube.vertices, unit_cube().vertices));
  EXPECT_TRUE(same(cube.faces, unit_cube().faces));
}

TEST(VolumeSeriesTest, extra_unreferenced_vertices_are_ignored) {
  const mesh::SurfaceMesh cube = unit_cube();
  Eigen::MatrixX3d more(10, 3);
  more.topRows(8) = cube.vertices;
  more.row(8) << 100.0, 100.0, 100.0;
  more.row(9) << std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0;
  EXPECT_EQ(signed_volume(more, cube.faces), 1.0);
}

TEST(VolumeSeriesTest, ratio_range_and_frames) {
  const std::vector<double> volumes = {2.0, 1.0, 3.0, 1.0, 3.0};
  const VolumeSeriesStats s = volume_series_stats(2.0, volumes);
  EXPECT_EQ(s.rest_volume_m3, 2.0);
  EXPECT_EQ(s.num_frames, 5u);
  EXPECT_EQ(s.min_ratio, 0.5);
  EXPECT_EQ(s.max_ratio, 1.5);
  EXPECT_EQ(s.min_frame, 1u); // first of the tied frames
  EXPECT_EQ(s.max_frame, 2u);
  EXPECT_DOUBLE_EQ(s.mean_ratio, 1.0);
}

TEST(VolumeSeriesTest, series_of_scaled_cubes) {
  const mesh::SurfaceMesh cube = unit_cube();
  const VolumeMeter meter(cube);
  std::vector<double> volumes;
  for (const double s : {1.0, 0.5, 2.0, 1.0}) {
    volumes.push_back(meter(cube.vertices * s));
  }
  const VolumeSeriesStats st = volume_series_stats(meter(cube.vertices), volumes);
  EXPECT_EQ(st.min_ratio, 0.125);
  EXPECT_EQ(st.min_frame, 1u);
  EXPECT_EQ(st.max_ratio, 8.0);
  EXPECT_EQ(st.max_frame, 2u);
  EXPECT_DOUBLE_EQ(st.mean_ratio, (1.0 + 0.125 + 8.0 + 1.0) / 4.0);
}

TEST(VolumeSeriesTest, series_rejects_bad_input_unchanged) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<double> ok = {1.0, 1.1};
  for (const double v0 : {0.0, -1.0, nan, inf}) {
    EXPECT_THROW(volume_series_stats(v0, ok), InputError) << "V0 = " << v0;
  }
  EXPECT_THROW(volume_series_stats(1.0, {}), InputError);
  std::vector<double> with_nan = {1.0, nan, 1.2};
  EXPECT_THROW(volume_series_stats(1.0, with_nan), InputError);
  EXPECT_EQ(with_nan.size(), 3u);
  EXPECT_EQ(with_nan[0], 1.0);
  EXPECT_TRUE(std::isnan(with_nan[1]));
  EXPECT_EQ(with_nan[2], 1.2);
  try {
    volume_series_stats(1.0, with_nan);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(volume_series_stats(1.0, {1.0, inf}), InputError);
  EXPECT_EQ(ok, (std::vector<double>{1.0, 1.1}));
}

} // namespace
} // namespace artimate::compare
