// Tests of mesh/landmarks: CSV parsing (units, separators, errors), known-answer rigid and
// similarity fits, and moving meshes and seeds.
#include "mesh/landmarks.h"

#include "core/error.h"
#include "helpers.h"
#include "mesh/measures.h"
#include "mesh_helpers.h"

#include <Eigen/Geometry>

#include <fstream>
#include <string>

namespace artimate::mesh {
namespace {

const char* kCsv =
    "# MRI → EMA landmarks\n"
    "name,source_x,source_y,source_z,target_x,target_y,target_z\n"
    "incisor, 10, 0, 0,  0, 10, 5\n"
    "\n"
    "molar_l, 0, 20, 0, -20, 0, 5\n"
    "molar_r, 0, 0, 30,  0, 0, 35\n"
    "palate, 10, 20, 30, -20, 10, 35\n";

TEST(LandmarksTest, parses_pairs_in_millimetres_by_default) {
  const auto pairs = parse_landmark_pairs_csv(kCsv, "pairs.csv");
  ASSERT_EQ(pairs.size(), 4u);
  EXPECT_EQ(pairs[0].name, "incisor");
  EXPECT_TRUE(pairs[0].source.isApprox(Eigen::Vector3d(0.010, 0, 0)));
  EXPECT_TRUE(pairs[3].target.isApprox(Eigen::Vector3d(-0.020, 0.010, 0.035)));
  EXPECT_DOUBLE_EQ(pairs[1].weight, 1.0);
}

TEST(LandmarksTest, unit_suffixes_separators_and_weights) {
  const auto pairs = parse_landmark_pairs_csv(
      "Name;Src_X_m;Src_Y_m;Src_Z_m;dst_x_cm;dst_y_cm;dst_z_cm;weight\n"
      "a;0.01;0;0;1;2;3;0.5\n",
      "p.csv");
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_TRUE(pairs[0].source.isApprox(Eigen::Vector3d(0.01, 0, 0)));
  EXPECT_TRUE(pairs[0].target.isApprox(Eigen::Vector3d(0.01, 0.02, 0.03)));
  EXPECT_DOUBLE_EQ(pairs[0].weight, 0.5);
  ReadLandmarkPairsOptions o;
  o.unit = LengthUnit::metre;
  EXPECT_DOUBLE_EQ(parse_landmark_pairs_csv(kCsv, "p.csv", o)[0].source.x(), 10.0);
}

TEST(LandmarksTest, malformed_csv_names_file_and_line) {
  auto expect_error = [](const std::string& text, const std::string& where) {
    try {
      parse_landmark_pairs_csv(text, "pairs.csv");
      ADD_FAILURE() << "no error for: " << text;
    } catch (const FormatError& e) {
      EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
    }
  };
  const std::string h = "name,source_x,source_y,source_z,target_x,target_y,target_z\n";
  expect_error("", "pairs.csv: no header row");
  expect_error("# only a comment\n", "no header row");
  expect_error("name,source_x,source_y,target_x,target_y,target_z\n", "pairs.csv:1: no 'source_z'");
  expect_error("source_x,source_y,source_z,target_x,target_y,target_z\n", "pairs.csv:1: no 'name'");
  expect_error(h, "no landmark pairs");
  expect_error(h + "a,1,2,3,4,5\n", "pairs.csv:2: 6 fields, expected 7");
  expect_error(h + "a,1,2,x,4,5,6\n", "pairs.csv:2: source_z of 'a': expected a number, found 'x'");
  expect_error(h + "a,1,2,3,4,5,inf\n", "pairs.csv:2: target_z of 'a' is not finite");
  expect_error(h + "a,1,2,3,4,5,6\n\na,1,2,3,4,5,6\n", "pairs.csv:4: landmark 'a' appears twice");
  expect_error(h + " ,1,2,3,4,5,6\n", "pairs.csv:2: empty landmark name");
  expect_error("name,source_x_ft,source_y,source_z,target_x,target_y,target_z\n", "unknown unit");
  expect_error("name,name,source_x,source_y,source_z,target_x,target_y,target_z\n", "appears twice");
  expect_error(h.substr(0, h.size() - 1) + ",weight\na,1,2,3,4,5,6,-1\n", "must be finite and non-negative");
  expect_error("name,source_x\xff\n", "invalid UTF-8");
  EXPECT_THROW(read_landmark_pairs_csv("/no/such/pairs.csv"), IoError);
}

TEST(LandmarksTest, rigid_fit_recovers_a_known_transform_with_zero_residuals) {
  // kCsv's target = R_z(90°)·source + (0, 0, 5 mm): x → y, y → −x.
  const auto pairs = parse_landmark_pairs_csv(kCsv, "pairs.csv");
  const LandmarkRegistration r = fit_landmark_pairs(pairs);
  Eigen::Matrix3d rz;
  rz << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  EXPECT_TRUE(r.transform.rotation.isApprox(rz, 1e-12));
  EXPECT_TRUE(r.transform.translation.isApprox(Eigen::Vector3d(0, 0, 0.005), 1e-12));
  EXPECT_DOUBLE_EQ(r.transform.scale, 1.0);
  ASSERT_EQ(r.residuals.size(), 4u);
  EXPECT_EQ(r.names[3], "palate");
  EXPECT_LT(r.max, 1e-12);
}

TEST(LandmarksTest, similarity_fit_recovers_scale_and_residuals_are_per_landmark) {
  std::vector<LandmarkPair> pairs;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(0.01, -0.02, 0.03);
  const std::vector<Eigen::Vector3d> src = {{0, 0, 0}, {0.03, 0, 0}, {0, 0.04, 0}, {0, 0, 0.05}, {0.02, 0.02, 0.02}};
  for (std::size_t i = 0; i < src.size(); ++i) {
    pairs.push_back({"p" + std::to_string(i), src[i], 1.25 * (R * src[i]) + t, 1.0});
  }
  RegisterOptions o;
  o.allow_scale = true;
  const LandmarkRegistration r = fit_landmark_pairs(pairs, o);
  EXPECT_NEAR(r.transform.scale, 1.25, 1e-12);
  EXPECT_TRUE(r.transform.rotation.isApprox(R, 1e-12));
  // Rigid fit of scaled data: non-zero residuals, rms = sqrt(mean(residual²)).
  const LandmarkRegistration rigid = fit_landmark_pairs(pairs);
  double ss = 0;
  for (double e : rigid.residuals) ss += e * e;
  EXPECT_NEAR(rigid.rms, std::sqrt(ss / 5), 1e-15);
  EXPECT_GT(rigid.max, 1e-3);
  // Moving the 3rd landmark's target by 1 mm off the fit shows up in its residual most.
  auto moved = pairs;
  moved[2].target += Eigen::Vector3d(0, 0, 0.001);
  const LandmarkRegistration m = fit_landmark_pairs(moved, o);
  const auto worst = std::max_element(m.residuals.begin(), m.residuals.end()) - m.residuals.begin();
  EXPECT_EQ(worst, 2);
}

TEST(LandmarksTest, preconditions_throw_and_leave_inputs_unchanged) {
  std::vector<LandmarkPair> two = {{"a", {0, 0, 0}, {0, 0, 0}, 1}, {"b", {1, 0, 0}, {1, 0, 0}, 1}};
  const auto copy = two;
  EXPECT_THROW(fit_landmark_pairs(two), InputError);
  std::vector<LandmarkPair> collinear = {{"a", {0, 0, 0}, {0, 0, 0}, 1}, {"b", {1, 0, 0}, {1, 0, 0}, 1},
                                         {"c", {2, 0, 0}, {2, 0, 0}, 1}};
  EXPECT_THROW(fit_landmark_pairs(collinear), InputError);
  EXPECT_EQ(two[1].source, copy[1].source);
  RigidTransform bad;
  bad.scale = -1;
  const SurfaceMesh cube = test::unit_cube();
  EXPECT_THROW(transform_mesh(cube, bad), InputError);
}

TEST(LandmarksTest, transform_moves_mesh_and_seeds_and_keeps_orientation) {
  SurfaceMesh cube = test::unit_cube();
  cube.landmarks = {{"tip", {1, 0.5, 0.5}}};
  RigidTransform t;
  t.rotation = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitY()).toRotationMatrix();
  t.translation = {1, 2, 3};
  t.scale = 2.0;
  const SurfaceMesh moved = transform_mesh(cube, t);
  EXPECT_NEAR(signed_volume(moved), 8.0, 1e-12);
  EXPECT_TRUE(moved.landmarks[0].position.isApprox(t.apply({1, 0.5, 0.5})));
  EXPECT_TRUE(moved.vertices.row(7).transpose().isApprox(t.apply({1, 1, 1})));
  EXPECT_EQ(cube.vertices(7, 0), 1.0);
  const auto seeds = transform_landmarks(cube.landmarks, t.inverse());
  EXPECT_EQ(seeds[0].name, "tip");
}

} // namespace
} // namespace artimate::mesh
