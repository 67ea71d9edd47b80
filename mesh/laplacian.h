#pragma once
/// \file
/// \brief The cotangent Laplacian of a triangle surface and its vertex areas, on plain
/// (V, F): the discrete Laplace–Beltrami operator used by bone-heat weights
/// (rig/weights.h) and mean curvature (compare/shape.h).
///
/// L is positive semi-definite: L_ij = −w_ij for an edge (i, j), L_ii = Σ_j w_ij, with
/// w_ij = (cot α_ij + cot β_ij)/2 over the angles opposite the edge in its faces (Pinkall &
/// Polthier 1993; Meyer, Desbrun, Schröder & Barr 2003). Then (L X)_i = Σ_j w_ij (x_i − x_j)
/// and the mean-curvature normal is 2 H n_i = 2 (L X)_i / A_i with the mixed area A_i.

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <vector>

namespace artimate::mesh {

/// \brief How a triangle's area is shared among its corners.
enum class VertexArea {
  mixed_voronoi, ///< Meyer et al. 2003: Voronoi where the triangle is not obtuse, else 1/2, 1/4, 1/4
  barycentric, ///< a third to each corner
};

struct LaplacianOptions {
  /// A face is left out (no weights, no area) when twice its area is at most this times
  /// its longest edge squared (0: only faces of exactly zero area, or with a repeated
  /// vertex, are left out). Scale-invariant.
  double degenerate_ratio = 0.0;
  VertexArea vertex_area = VertexArea::mixed_voronoi;
};

/// \brief The Laplacian as triplets (each face adds 12; duplicates are summed when a
/// sparse matrix is built from them) and the vertex areas.
struct CotangentLaplacian {
  std::vector<Eigen::Triplet<double>> triplets; ///< entries of L, #V×#V
  Eigen::VectorXd areas;                        ///< #V, unit of V squared
  std::vector<char> is_used_face;               ///< #F: 1 if the face contributed
  /// L as a compressed sparse matrix.
  Eigen::SparseMatrix<double> matrix(Eigen::Index num_vertices) const;
};

/// \brief Cotangent weights and vertex areas of (V, F).
/// \param vertices #V×3 (any unit); faces #F×3 with indices in range (not checked here:
///        callers check their meshes once with mesh::require_well_formed())
CotangentLaplacian cotangent_laplacian(const Eigen::MatrixX3d& vertices,
                                       const Eigen::MatrixX3i& faces,
                                       const LaplacianOptions& options = {});

} // namespace artimate::mesh
