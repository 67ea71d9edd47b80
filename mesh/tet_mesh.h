#pragma once
/// \file
/// \brief `TetMesh`: a tetrahedral volume mesh whose first vertices are a surface's vertices.
///
/// Plain data in the libigl convention: #V×3 vertex positions (metres, model frame) and
/// #T×4 vertex indices per tetrahedron, positively oriented: (b − a)·((c − a)×(d − a)) > 0.
/// The first `num_surface_vertices` rows of `vertices` are the input surface's vertices in
/// their order (bit for bit), so per-vertex surface data (skin weights, posed positions)
/// applies to them unchanged; the rows after them are interior (Steiner) vertices.
/// Built by mesh::tetrahedralize() (mesh/tetrahedralize.h); measured by mesh/tet_measures.h.

#include <Eigen/Core>

#include <string>

namespace artimate::mesh {

struct TetMesh {
  std::string name;                        ///< part name, copied from the surface ("tongue")
  Eigen::MatrixX3d vertices;               ///< #V×3, metres, model frame
  Eigen::MatrixX4i tets;                    ///< #T×4 vertex indices, positively oriented
  /// #F×3 boundary triangles (the input surface's faces, CCW from outside), indices into
  /// `vertices` (all < num_surface_vertices)
  Eigen::MatrixX3i boundary_faces;
  Eigen::Index num_surface_vertices = 0; ///< rows [0, this) are the surface's vertices

  Eigen::Index num_vertices() const { return vertices.rows(); }
  Eigen::Index num_tets() const { return tets.rows(); }
  /// Interior (Steiner) vertices: rows [num_surface_vertices, #V).
  Eigen::Index num_interior_vertices() const { return vertices.rows() - num_surface_vertices; }
};

} // namespace artimate::mesh
