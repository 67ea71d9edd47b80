#include "rig/corrective.h"

#include "core/error.h"
#include "rig_helpers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace artimate::rig {
namespace {

/// Frames whose corrections are exact combinations of two fixed fields, plus noise.
std::vector<Eigen::MatrixX3d> two_field_corrections(int frames, double noise_m, Eigen::MatrixXd& truth) {
  std::mt19937 rng(4);
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Index nv = 60;
  Eigen::MatrixX3d a(nv, 3), b(nv, 3);
  for (Eigen::Index v = 0; v < nv; ++v) {
    a.row(v) = Eigen::RowVector3d(std::sin(0.1 * v), 0.0, std::cos(0.2 * v)) * 1e-3;
    b.row(v) = Eigen::RowVector3d(0.0, 0.5 * std::sin(0.3 * v + 1.0), 0.2) * 1e-3;
  }
  truth.resize(frames, 2);
  std::vector<Eigen::MatrixX3d> out;
  for (int f = 0; f < frames; ++f) {
    truth(f, 0) = std::sin(0.2 * f);
    truth(f, 1) = 0.5 * std::cos(0.13 * f);
    Eigen::MatrixX3d c = truth(f, 0) * a + truth(f, 1) * b;
    for (Eigen::Index v = 0; v < nv; ++v) {
      c.row(v) += noise_m * Eigen::RowVector3d(n(rng), n(rng), n(rng));
    }
    out.push_back(c);
  }
  return out;
}

TEST(CorrectiveTest, rank_two_corrections_need_two_shapes_and_are_reproduced) {
  Eigen::MatrixXd truth;
  const std::vector<Eigen::MatrixX3d> c = two_field_corrections(40, 0.0, truth);
  CorrectiveOptions o;
  o.tolerance_m = 1e-9;
  const CorrectiveShapes s = fit_corrective_shapes(c, o);
  ASSERT_TRUE(s.met_tolerance);
  EXPECT_EQ(s.num_shapes(), 2);
  for (std::size_t f = 0; f < c.size(); ++f) {
    EXPECT_LT((s.reconstruct(s.weights.row(static_cast<Eigen::Index>(f)).transpose()) - c[f]).cwiseAbs().maxCoeff(),
              1e-12);
  }
  // Unit-RMS weights.
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(std::sqrt(s.weights.col(k).squaredNorm() / 40.0), 1.0, 1e-12);
  }
  EXPECT_LT(s.rms_error_m, 1e-9);
  EXPECT_GT(s.rms_correction_m, 1e-4);
}

TEST(CorrectiveTest, the_tolerance_chooses_k_and_an_unmet_one_is_reported) {
  Eigen::MatrixXd truth;
  const std::vector<Eigen::MatrixX3d> c = two_field_corrections(40, 2e-5, truth);
  CorrectiveOptions o;
  o.tolerance_m = 1e-4; // above the noise: the two fields suffice
  const CorrectiveShapes s = fit_corrective_shapes(c, o);
  EXPECT_TRUE(s.met_tolerance);
  EXPECT_EQ(s.num_shapes(), 2);
  EXPECT_LE(s.rms_error_m, 1e-4);
  // The errors decrease with k and the error of the kept k is the last.
  for (std::size_t k = 1; k < s.rms_by_k.size(); ++k) {
    EXPECT_LE(s.rms_by_k[k], s.rms_by_k[k - 1]);
  }
  o.tolerance_m = 1e-7; // below the noise: 3 shapes cannot reach it
  o.max_shapes = 3;
  const CorrectiveShapes t = fit_corrective_shapes(c, o);
  EXPECT_FALSE(t.met_tolerance);
  EXPECT_EQ(t.num_shapes(), 3);
  EXPECT_GT(t.rms_error_m, 1e-7);
  // No correction at all: no shape.
  const CorrectiveShapes zero = fit_corrective_shapes({Eigen::MatrixX3d::Zero(5, 3), Eigen::MatrixX3d::Zero(5, 3)});
  EXPECT_TRUE(zero.met_tolerance);
  EXPECT_EQ(zero.num_shapes(), 0);
}

TEST(CorrectiveTest, rejects_bad_input) {
  EXPECT_THROW(fit_corrective_shapes({}), InputError);
  EXPECT_THROW(fit_corrective_shapes({Eigen::MatrixX3d::Zero(5, 3), Eigen::MatrixX3d::Zero(4, 3)}), InputError);
  Eigen::MatrixX3d nan = Eigen::MatrixX3d::Zero(3, 3);
  nan(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(fit_corrective_shapes({nan}), InputError);
  CorrectiveOptions o;
  o.max_shapes = 0;
  EXPECT_THROW(fit_corrective_shapes({Eigen::MatrixX3d::Zero(3, 3)}, o), InputError);
}

TEST(CorrectiveTest, pose_space_model_interpolates_fitted_poses_and_generalises_smoothly) {
  // Weights that are a smooth function of a 2-D feature: fitted on a grid, checked between.
  Eigen::MatrixXd features(25, 2), weights(25, 1);
  int i = 0;
  for (int a = 0; a < 5; ++a) {
    for (int b = 0; b < 5; ++b, ++i) {
      features.row(i) << 0.1 * a, 0.1 * b;
      weights(i, 0) = std::sin(3 * 0.1 * a) + 0.5 * 0.1 * b;
    }
  }
  PoseSpaceOptions o;
  o.ridge = 0.0;
  const PoseSpaceModel m(features, weights, o);
  for (int k = 0; k < 25; ++k) {
    EXPECT_NEAR(m.predict(features.row(k).transpose())[0], weights(k, 0), 1e-6);
  }
  const Eigen::Vector2d between(0.15, 0.25);
  EXPECT_NEAR(m.predict(between)[0], std::sin(0.45) + 0.125, 0.02);
  // An affine function is reproduced exactly (the affine term), even far from the centres.
  Eigen::MatrixXd affine = features.col(0) * 2.0 - features.col(1) + Eigen::VectorXd::Constant(25, 0.3);
  const PoseSpaceModel lin(features, affine, o);
  EXPECT_NEAR(lin.predict(Eigen::Vector2d(0.8, -0.2))[0], 2.0 * 0.8 + 0.2 + 0.3, 1e-6);
  EXPECT_THROW(PoseSpaceModel(features.topRows(1), weights.topRows(1)), InputError);
}

TEST(CorrectiveTest, pose_features_are_zero_at_rest_and_follow_rotation_and_stretch) {
  const test::TubeRig t = test::two_bone_tube();
  const Pose rest = rest_pose(t.armature);
  const Eigen::VectorXd f0 = pose_features(t.armature, rest);
  EXPECT_LT(f0.cwiseAbs().maxCoeff(), 1e-12);
  Pose p = rest;
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).matrix();
  p.bones[1] = test::moved_state(t.armature.bones[1], r, t.joint - r * t.joint);
  p.bones[1].stretch = 1.2;
  const Eigen::VectorXd f = pose_features(t.armature, p);
  EXPECT_NEAR(f.segment<3>(4).norm(), 0.3, 1e-12); // bone 1's rotation vector
  EXPECT_NEAR(f[7], 0.2, 1e-12);                   // its stretch − 1
}

TEST(CorrectiveTest, morph_targets_keep_weights_in_unit_range_and_sum_to_the_correction) {
  Eigen::MatrixXd truth;
  const std::vector<Eigen::MatrixX3d> c = two_field_corrections(30, 0.0, truth);
  CorrectiveOptions o;
  o.tolerance_m = 1e-9;
  const CorrectiveShapes s = fit_corrective_shapes(c, o);
  const std::vector<SkinnedModel::MorphTarget> m = corrective_morph_targets(s, s.weights, 0);
  ASSERT_EQ(m.size(), 4u);
  for (std::size_t f = 0; f < c.size(); ++f) {
    Eigen::MatrixX3d sum = Eigen::MatrixX3d::Zero(c[f].rows(), 3);
    for (const auto& t : m) {
      EXPECT_GE(t.weights[f], 0.0);
      EXPECT_LE(t.weights[f], 1.0);
      sum += t.weights[f] * t.displacements;
    }
    EXPECT_LT((sum - c[f]).cwiseAbs().maxCoeff(), 1e-12);
  }
  EXPECT_EQ(m[0].name, "corrective_0+");
  EXPECT_EQ(m[1].name, "corrective_0-");
}

} // namespace
} // namespace artimate::rig
