#pragma once
/// \file
/// \brief The signed volume of posed vertices over a fixed face list, on plain (V, F): the
/// per-frame volume of the skinned tongue (one call per frame and method), without building
/// a SurfaceMesh, the faces checked once for a whole series.

#include "mesh/surface_mesh.h"

#include <Eigen/Core>

namespace artimate::mesh {

/// \brief Signed enclosed volume of posed vertices over a fixed face list, reused across
/// frames: the faces are checked once, each call only checks the vertex count.
///
/// volume = Σ_f (a − o)·((b − o)×(c − o)) / 6 with o the first face's first corner: a point
/// on the surface, so the terms stay small and cancel little far from the origin (the same
/// idea as mesh::signed_volume's bounding-box centre, without a pass over the vertices; equal
/// up to rounding for a closed surface). Positive for a closed surface whose faces are
/// counter-clockwise seen from outside; 0 without faces.
class VolumeMeter {
public:
  /// \param faces #F×3 vertex indices (the rest mesh's), counter-clockwise from outside
  /// \throws InputError if an index is negative (naming face and corner)
  explicit VolumeMeter(const Eigen::MatrixX3i& faces);
  /// Uses rest.faces (and checks them against rest.vertices).
  /// \throws InputError if an index is negative or ≥ rest.num_vertices()
  explicit VolumeMeter(const mesh::SurfaceMesh& rest);

  /// \brief Signed volume, m³.
  /// \param vertices #V×3 posed positions, metres, model frame; rows indexed by the faces
  /// \throws InputError if vertices has fewer rows than the largest face index + 1, or a
  ///         referenced vertex is not finite (naming the vertex)
  double operator()(const Eigen::MatrixX3d& vertices) const;

  Eigen::Index num_faces() const { return faces_.rows(); }
  /// Smallest vertex count the faces need (largest index + 1; 0 without faces).
  Eigen::Index required_vertices() const { return required_vertices_; }

private:
  Eigen::MatrixX3i faces_;
  Eigen::Index required_vertices_ = 0;
};

/// \brief One-off signed volume of posed vertices with the given faces, m³ (see VolumeMeter).
/// \throws InputError as VolumeMeter's constructor and call operator
double signed_volume(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces);

} // namespace artimate::mesh
