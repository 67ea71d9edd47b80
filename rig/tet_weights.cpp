#include "rig/tet_weights.h"

#include "core/error.h"
#include "mesh/tet_measures.h"

#include <Eigen/LU>
#include <Eigen/SparseCholesky>

#include <string>
#include <vector>

namespace artimate::rig {

namespace {

std::string label(const mesh::TetMesh& m) { return m.name.empty() ? std::string("tet mesh") : m.name; }

} // namespace

Eigen::SparseMatrix<double> tet_laplacian(const mesh::TetMesh& tets) {
  mesh::require_valid_tet_mesh(tets);
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(static_cast<std::size_t>(16 * tets.num_tets()));
  for (Eigen::Index t = 0; t < tets.num_tets(); ++t) {
    const Eigen::Vector3d p0 = tets.vertices.row(tets.tets(t, 0)).transpose();
    Eigen::Matrix3d d;
    for (int k = 0; k < 3; ++k) {
      d.col(k) = tets.vertices.row(tets.tets(t, k + 1)).transpose() - p0;
    }
    const double volume = d.determinant() / 6.0;
    // Rows of D⁻¹ are the gradients of the barycentric coordinates of corners 1..3; corner
    // 0's gradient is minus their sum.
    const Eigen::Matrix3d inv = d.inverse();
    Eigen::Matrix<double, 4, 3> g;
    g.row(1) = inv.row(0);
    g.row(2) = inv.row(1);
    g.row(3) = inv.row(2);
    g.row(0) = -(g.row(1) + g.row(2) + g.row(3));
    const Eigen::Matrix4d k = volume * g * g.transpose();
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) {
        entries.emplace_back(tets.tets(t, i), tets.tets(t, j), k(i, j));
      }
    }
  }
  Eigen::SparseMatrix<double> l(tets.num_vertices(), tets.num_vertices());
  l.setFromTriplets(entries.begin(), entries.end());
  return l;
}

Eigen::MatrixXd harmonic_extension(const mesh::TetMesh& tets, const Eigen::MatrixXd& surface_values) {
  const std::string what = label(tets);
  const Eigen::Index ns = tets.num_surface_vertices;
  if (surface_values.rows() != ns) {
    throw InputError(what + ": " + std::to_string(surface_values.rows()) +
                     " rows of surface values for " + std::to_string(ns) + " surface vertices");
  }
  if (!surface_values.allFinite()) {
    throw InputError(what + ": the surface values are not all finite");
  }
  const Eigen::SparseMatrix<double> l = tet_laplacian(tets);
  const Eigen::Index nv = tets.num_vertices();
  const Eigen::Index ni = nv - ns;
  Eigen::MatrixXd out(nv, surface_values.cols());
  out.topRows(ns) = surface_values;
  if (ni == 0) {
    return out;
  }
  std::vector<char> used(static_cast<std::size_t>(nv), 0);
  for (Eigen::Index t = 0; t < tets.num_tets(); ++t) {
    for (int k = 0; k < 4; ++k) {
      used[static_cast<std::size_t>(tets.tets(t, k))] = 1;
    }
  }
  for (Eigen::Index v = ns; v < nv; ++v) {
    if (!used[static_cast<std::size_t>(v)]) {
      throw InputError(what + ": interior vertex " + std::to_string(v) + " belongs to no tet");
    }
  }
  // Interior vertices are the trailing rows, so the blocks are contiguous.
  const Eigen::SparseMatrix<double> l_ii = l.bottomRightCorner(ni, ni);
  const Eigen::SparseMatrix<double> l_is = l.bottomLeftCorner(ni, ns);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(l_ii);
  if (solver.info() != Eigen::Success) {
    throw SolverError(what + ": the interior Laplacian could not be factorised (interior "
                             "vertices not connected to the surface?)");
  }
  const Eigen::MatrixXd rhs = -(l_is * surface_values);
  out.bottomRows(ni) = solver.solve(rhs);
  if (solver.info() != Eigen::Success || !out.allFinite()) {
    throw SolverError(what + ": the harmonic solve failed");
  }
  return out;
}

SkinWeights tet_weights(const mesh::TetMesh& tets, const SkinWeights& surface_weights,
                        const TetWeightsOptions& options) {
  const std::string what = label(tets);
  require_valid_weights(surface_weights, tets.num_surface_vertices, surface_weights.num_bones, what);
  const Eigen::MatrixXd dense = surface_weights.dense();
  const Eigen::MatrixXd all = harmonic_extension(tets, dense);
  const Eigen::Index ns = tets.num_surface_vertices;
  SkinWeights out;
  out.num_bones = surface_weights.num_bones;
  out.vertices = surface_weights.vertices;
  if (all.rows() > ns) {
    const SkinWeights interior =
        sparsify_weights(all.bottomRows(all.rows() - ns), surface_weights.num_bones, options.sparsify);
    out.vertices.insert(out.vertices.end(), interior.vertices.begin(), interior.vertices.end());
  }
  return out;
}

} // namespace artimate::rig
