#pragma once
/// \file
/// \brief Hausdorff distances between triangle surfaces, one-sided and symmetric, each with
/// its error bound (CGAL::Polygon_mesh_processing::bounded_error_Hausdorff_distance).
///
/// The one-sided distance from A to B is the largest distance from a point of A (anywhere on
/// its faces, not only its vertices) to the nearest point of B; the symmetric distance is
/// the larger of the two one-sided ones. Meshes need not be closed or manifold.
/// \cite Krayer & Müller 2021 (bounded-error Hausdorff distance between meshes)

#include "mesh/surface_mesh.h"

#include <optional>

namespace artimate::compare {

struct HausdorffOptions {
  /// Error bound as a fraction of the larger bounding-box diagonal (used unless
  /// error_bound is set).
  double relative_error_bound = 1e-4;
  std::optional<double> error_bound; ///< absolute error bound, metres (> 0)
};

/// \brief A one-sided distance and its bound: the exact value lies within
/// [distance − error_bound, distance + error_bound].
struct OneSidedHausdorff {
  double distance = 0.0;    ///< metres
  double error_bound = 0.0; ///< metres
};

struct HausdorffDistances {
  double a_to_b = 0.0;      ///< one-sided, from the points of `a` to `b`, metres
  double b_to_a = 0.0;      ///< one-sided, from the points of `b` to `a`, metres
  double symmetric = 0.0;   ///< max(a_to_b, b_to_a), metres
  double error_bound = 0.0; ///< bound on the error of each value, metres
};

/// \brief One-sided Hausdorff distance from `from` to `to`, metres.
/// \param from, to well-formed meshes with at least one non-degenerate face, same frame
/// \throws InputError if a mesh is malformed or has no non-degenerate face, or the error
/// bound is not positive and finite
OneSidedHausdorff hausdorff_one_sided(const mesh::SurfaceMesh& from, const mesh::SurfaceMesh& to,
                                      const HausdorffOptions& options = {});

/// \brief Both one-sided distances and the symmetric one, metres.
/// \throws as hausdorff_one_sided()
HausdorffDistances hausdorff_distances(const mesh::SurfaceMesh& a, const mesh::SurfaceMesh& b,
                                       const HausdorffOptions& options = {});

} // namespace artimate::compare
