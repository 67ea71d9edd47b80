#pragma once
/// \file
/// \brief The constraint energies of physics/fem.h besides elasticity, public so that tests
/// check their derivatives: the contact penalty on linearised obstacle half-spaces and the
/// weak pull towards targets.
///
/// Contact: per Newton iteration each surface node near an obstacle gets the half-space
/// through its closest obstacle point p with outward normal n; the penalty
/// k/2 max(0, margin − n·(x − p))² keeps it outside. 3·#V gradients index node i's
/// coordinates at 3i, 3i+1, 3i+2.

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <vector>

namespace artimate::physics {

/// \brief A linearised obstacle constraint n·(x_node − point) ≥ margin_m.
struct HalfSpace {
  Eigen::Index node = 0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< closest obstacle point, metres
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ(); ///< unit, pointing out of the obstacle
  double margin_m = 0.0;                             ///< m, the plane is offset outward by this
};

/// \brief k/2 Σ max(0, margin − n·(x − p))², J; adds its gradient to `gradient` (3·#V) and its
/// Hessian (k n nᵀ on active nodes) to `hessian` as triplets (rows/columns 3i + axis) when given.
/// \param k penalty stiffness, N/m
double contact_penalty(const Eigen::MatrixX3d& positions, const std::vector<HalfSpace>& spaces,
                       double k, Eigen::VectorXd* gradient = nullptr,
                       std::vector<Eigen::Triplet<double>>* hessian = nullptr);

/// \brief k/2 Σ |x_i − target_i|², J; gradient and Hessian (k I per node) added as above.
double pull_energy(const Eigen::MatrixX3d& positions, const std::vector<Eigen::Index>& nodes,
                   const Eigen::MatrixX3d& targets, double k, Eigen::VectorXd* gradient = nullptr,
                   std::vector<Eigen::Triplet<double>>* hessian = nullptr);

} // namespace artimate::physics
