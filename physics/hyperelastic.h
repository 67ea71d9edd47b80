#pragma once
/// \file
/// \brief Strain-energy densities of one linear tetrahedron (constant deformation gradient F)
/// with their first and second derivatives: the kernels physics::TongueFem assembles, public
/// so that tests check them by finite differences.
///
/// 9-vectors and 9×9 matrices use Eigen's column-major vec(F): index i + 3 j for F(i, j).

#include "physics/material.h"

#include <Eigen/Core>

namespace artimate::physics {

using Matrix9d = Eigen::Matrix<double, 9, 9>;

/// \brief Isochoric (deviatoric) energy density W(F), Pa (J per undeformed m³), of `material`
/// (physics/material.h; the volumetric term is not included), its first Piola–Kirchhoff
/// stress P = ∂W/∂F (Pa) and ∂²W/∂F² (Pa), each when asked.
/// \return false (outputs untouched) when det F ≤ 0 or F is not finite: W is +∞ there
bool deviatoric_density(const Material& material, const Eigen::Matrix3d& F, double* energy,
                        Eigen::Matrix3d* stress = nullptr, Matrix9d* hessian = nullptr);

/// \brief ∂²(det F)/∂F², 9×9 (∂(det F)/∂F is the cofactor matrix det F · F^(−T)).
Matrix9d determinant_hessian(const Eigen::Matrix3d& F);

/// \brief Cofactor matrix of F, ∂(det F)/∂F.
Eigen::Matrix3d cofactor(const Eigen::Matrix3d& F);

/// \brief Von Mises equivalent of the Cauchy stress σ = J⁻¹ P Fᵀ, Pa (pressure does not enter).
double von_mises(const Eigen::Matrix3d& F, const Eigen::Matrix3d& first_piola);

/// \brief The symmetric matrix's projection onto the positive semidefinite cone (negative
/// eigenvalues set to 0), in place.
void project_psd(Matrix9d& matrix);

} // namespace artimate::physics
