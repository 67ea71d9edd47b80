#include "physics/hyperelastic.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include <cmath>

using namespace artimate::physics;

namespace {

Eigen::Matrix3d test_f(int seed) {
  std::srand(unsigned(seed));
  Eigen::Matrix3d f = Eigen::Matrix3d::Identity() + 0.3 * Eigen::Matrix3d::Random();
  if (f.determinant() < 0.2) f = Eigen::Matrix3d::Identity() + 0.1 * Eigen::Matrix3d::Random();
  return f;
}

Material model(MaterialModel m) {
  Material mat;
  mat.model = m;
  return mat;
}

} // namespace

TEST(HyperelasticTest, stress_and_hessian_match_finite_differences) {
  for (MaterialModel mm : {MaterialModel::mooney_rivlin, MaterialModel::neo_hookean}) {
    const Material mat = model(mm);
    for (int seed = 1; seed <= 5; ++seed) {
      const Eigen::Matrix3d F = test_f(seed);
      double w;
      Eigen::Matrix3d P;
      Matrix9d H;
      ASSERT_TRUE(deviatoric_density(mat, F, &w, &P, &H));
      const double h = 1e-6;
      Eigen::Matrix3d Pfd;
      Matrix9d Hfd;
      for (int k = 0; k < 9; ++k) {
        Eigen::Matrix3d Fp = F, Fm = F;
        Fp.data()[k] += h;
        Fm.data()[k] -= h;
        double wp, wm;
        Eigen::Matrix3d Pp, Pm;
        deviatoric_density(mat, Fp, &wp, &Pp);
        deviatoric_density(mat, Fm, &wm, &Pm);
        Pfd.data()[k] = (wp - wm) / (2 * h);
        Hfd.col(k) = Eigen::Map<Eigen::Matrix<double, 9, 1>>(Eigen::Matrix3d((Pp - Pm) / (2 * h)).data());
      }
      EXPECT_LT((P - Pfd).norm(), 1e-6 * P.norm()) << to_string(mm) << " seed " << seed;
      EXPECT_LT((H - Hfd).norm(), 1e-6 * H.norm()) << to_string(mm) << " seed " << seed;
      EXPECT_LT((H - H.transpose()).norm(), 1e-9 * H.norm());
    }
  }
}

TEST(HyperelasticTest, determinant_derivatives_match_finite_differences) {
  for (int seed = 1; seed <= 3; ++seed) {
    const Eigen::Matrix3d F = test_f(seed);
    const Matrix9d H = determinant_hessian(F);
    const double h = 1e-6;
    for (int k = 0; k < 9; ++k) {
      Eigen::Matrix3d Fp = F, Fm = F;
      Fp.data()[k] += h;
      Fm.data()[k] -= h;
      EXPECT_NEAR(cofactor(F).data()[k], (Fp.determinant() - Fm.determinant()) / (2 * h), 1e-8);
      const Eigen::Matrix3d dc = (cofactor(Fp) - cofactor(Fm)) / (2 * h);
      for (int r = 0; r < 9; ++r) EXPECT_NEAR(H(r, k), dc.data()[r], 1e-8);
    }
  }
}

TEST(HyperelasticTest, rotations_and_dilatations_have_no_deviatoric_energy_or_stress) {
  const Material mat;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  for (double s : {1.0, 0.9, 1.2}) {
    const Eigen::Matrix3d F = s * R;
    double w;
    Eigen::Matrix3d P;
    ASSERT_TRUE(deviatoric_density(mat, F, &w, &P));
    EXPECT_NEAR(w, 0.0, 1e-9);
    EXPECT_NEAR(von_mises(F, P), 0.0, 1e-8);
  }
}

TEST(HyperelasticTest, inverted_gradient_has_infinite_energy) {
  double w = 7;
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  F(2, 2) = -1;
  EXPECT_FALSE(deviatoric_density(Material{}, F, &w));
  EXPECT_EQ(w, 7);
}

TEST(HyperelasticTest, projection_clamps_negative_eigenvalues_only) {
  Matrix9d A = Matrix9d::Random();
  A = (A + A.transpose()).eval();
  Matrix9d B = A;
  project_psd(B);
  Eigen::SelfAdjointEigenSolver<Matrix9d> es(B);
  EXPECT_GE(es.eigenvalues().minCoeff(), -1e-12);
  Matrix9d C = A * A.transpose();
  Matrix9d D = C;
  project_psd(D);
  EXPECT_LT((C - D).norm(), 1e-12 * C.norm());
}
