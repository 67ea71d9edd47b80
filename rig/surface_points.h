#pragma once
/// \file
/// \brief Points bound to a skinned surface: each point takes the skin weights of its
/// closest surface point (the barycentric blend of that triangle's corner weights), so a
/// point on or just below the surface — a coil's seed — moves with the surface around it.
/// These are Artimate's virtual coils: the seeds carried by the skinning, compared with the
/// coils and the IK targets.

#include "mesh/surface_mesh.h"
#include "mesh/triangle_tree.h"
#include "rig/weights.h"

#include <Eigen/Core>

#include <vector>

namespace artimate::rig {

/// \brief The binding of points to a surface.
struct SurfacePointBinding {
  Eigen::MatrixX3d rest;                    ///< #P×3, the points at rest, metres, model frame
  std::vector<mesh::SurfacePoint> anchors;  ///< per point, its closest surface point at rest
  /// Per point: the corners' influences blended by the barycentric weights, the
  /// kMaxInfluences largest kept (ties: the larger influence index first) and renormalised.
  SkinWeights weights;
};

/// \brief Binds `points` (#P×3, metres) to `surface` skinned by `surface_weights`.
/// \throws InputError if the weights do not fit the surface, a point is not finite, or the
///         surface has no face of non-zero area (as mesh::TriangleTree)
SurfacePointBinding bind_surface_points(const mesh::SurfaceMesh& surface,
                                        const SkinWeights& surface_weights,
                                        const Eigen::MatrixX3d& points);
/// \brief The same with a tree of the surface built by the caller (reused across calls).
SurfacePointBinding bind_surface_points(const mesh::TriangleTree& tree,
                                        const SkinWeights& surface_weights,
                                        const Eigen::MatrixX3d& points);

} // namespace artimate::rig
