#include "physics/hyperelastic.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <cmath>

namespace artimate::physics {

Eigen::Matrix3d cofactor(const Eigen::Matrix3d& F) {
  Eigen::Matrix3d c;
  c.col(0) = F.col(1).cross(F.col(2));
  c.col(1) = F.col(2).cross(F.col(0));
  c.col(2) = F.col(0).cross(F.col(1));
  return c;
}

bool deviatoric_density(const Material& m, const Eigen::Matrix3d& F, double* energy,
                        Eigen::Matrix3d* stress, Matrix9d* hessian) {
  const double J = F.determinant();
  if (!(J > 0.0) || !std::isfinite(J)) {
    return false;
  }
  const bool mr = m.model == MaterialModel::mooney_rivlin;
  const double I1 = F.squaredNorm();
  const double a = std::pow(J, -2.0 / 3.0);
  const double e = a * I1 - 3.0; // Ī1 − 3
  const double c20 = mr ? m.c20_pa : 0.0;
  if (energy) {
    *energy = m.c10_pa * e + c20 * e * e;
  }
  if (!stress && !hessian) {
    return true;
  }
  const Eigen::Matrix3d G = cofactor(F) / J; // F^(−T)
  const Eigen::Matrix3d D = a * (2.0 * F - (2.0 / 3.0) * I1 * G); // ∂Ī1/∂F
  const double d1 = m.c10_pa + 2.0 * c20 * e; // ∂W/∂Ī1
  if (stress) {
    *stress = d1 * D;
  }
  if (hessian) {
    Matrix9d& H = *hessian;
    for (int j = 0; j < 3; ++j) {
      for (int i = 0; i < 3; ++i) {
        const int r = i + 3 * j;
        for (int l = 0; l < 3; ++l) {
          for (int k = 0; k < 3; ++k) {
            const int c = k + 3 * l;
            double v = -(4.0 / 3.0) * (G(k, l) * F(i, j) + F(k, l) * G(i, j)) +
                       (4.0 / 9.0) * I1 * G(i, j) * G(k, l) + (2.0 / 3.0) * I1 * G(i, l) * G(k, j);
            if (i == k && j == l) {
              v += 2.0;
            }
            H(r, c) = d1 * a * v;
          }
        }
      }
    }
    if (c20 != 0.0) {
      const Eigen::Map<const Eigen::Matrix<double, 9, 1>> dv(D.data());
      H.noalias() += (2.0 * c20) * dv * dv.transpose();
    }
  }
  return true;
}

Matrix9d determinant_hessian(const Eigen::Matrix3d& F) {
  // ∂²J/∂F_ij∂F_kl = ε_ikm ε_jln F_mn: no inverse needed (valid for singular F too).
  Matrix9d H = Matrix9d::Zero();
  static const int eps[3][3][3] = {{{0, 0, 0}, {0, 0, 1}, {0, -1, 0}},
                                   {{0, 0, -1}, {0, 0, 0}, {1, 0, 0}},
                                   {{0, 1, 0}, {-1, 0, 0}, {0, 0, 0}}};
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) {
      if (i == k) continue;
      const int m = 3 - i - k;
      const int sik = eps[i][k][m];
      for (int j = 0; j < 3; ++j) {
        for (int l = 0; l < 3; ++l) {
          if (j == l) continue;
          const int n = 3 - j - l;
          H(i + 3 * j, k + 3 * l) = sik * eps[j][l][n] * F(m, n);
        }
      }
    }
  }
  return H;
}

double von_mises(const Eigen::Matrix3d& F, const Eigen::Matrix3d& P) {
  const double J = F.determinant();
  const Eigen::Matrix3d sigma = P * F.transpose() / J;
  const Eigen::Matrix3d s = sigma - sigma.trace() / 3.0 * Eigen::Matrix3d::Identity();
  return std::sqrt(1.5 * s.squaredNorm());
}

void project_psd(Matrix9d& H) {
  Eigen::SelfAdjointEigenSolver<Matrix9d> es(0.5 * (H + H.transpose()));
  const auto& ev = es.eigenvalues();
  if (ev.minCoeff() >= 0.0) {
    return;
  }
  const Eigen::Matrix<double, 9, 1> clamped = ev.cwiseMax(0.0);
  H = es.eigenvectors() * clamped.asDiagonal() * es.eigenvectors().transpose();
}

} // namespace artimate::physics
