#pragma once
/// \file
/// \brief Surface decimation: OpenMesh's quadric decimater with normal-flip and
/// aspect-ratio guards (the default), or VTK's quadric decimation with volume preservation.
///
/// OpenMesh (`OpenMesh::Decimater::DecimaterT` with `ModQuadricT`, `ModNormalFlippingT`,
/// `ModAspectRatioT`) collapses half-edges in order of Garland–Heckbert quadric error: the
/// vertices kept are a subset of the input's, never moved. A collapse is refused when it
/// would break the topology (a non-manifold result, a closed surface losing its volume),
/// turn a face normal by more than the normal guard, or leave a triangle worse than the
/// aspect-ratio guard (unless it improves the worst one it touches). VTK
/// (`vtkQuadricDecimation`) places each new vertex at its quadric optimum and has no guards;
/// see docs/design-notes.md, "OpenMesh decimation", for the two measured side by side.
/// \cite Garland1997 Surface simplification using quadric error metrics.

#include "mesh/surface_mesh.h"

#include <Eigen/Core>

#include <optional>
#include <string>

namespace artimate::mesh {

enum class DecimationMethod {
  openmesh, ///< half-edge collapses with guards (vertices are a subset of the input's)
  vtk,      ///< vtkQuadricDecimation, volume preservation on, optimal vertex placement
};

/// "openmesh", "vtk".
std::string to_string(DecimationMethod method);
/// \brief The method named `name` ("openmesh" or "vtk").
/// \throws InputError naming the value and the accepted ones
DecimationMethod decimation_method_from_string(const std::string& name);

struct DecimateOptions {
  DecimationMethod method = DecimationMethod::openmesh; ///< which decimater
  /// Stop at this many faces (≥ 1). Exactly one of target_faces and ratio is set.
  std::optional<Eigen::Index> target_faces;
  /// Or stop at round(ratio × input faces) (at least 1), ratio in (0, 1].
  std::optional<double> ratio;
  /// OpenMesh only: a collapse may turn no face normal by more than this, degrees, in
  /// (0, 180); unset: no guard (folded and flipped triangles are then possible).
  std::optional<double> max_normal_deviation_deg = 45.0;
  /// OpenMesh only: a collapse may leave no triangle with (longest edge / its height) above
  /// this, unless it improves the worst triangle it touches; > 2/√3 (the equilateral
  /// triangle's 1.1547); unset: no guard. (OpenMesh's ModAspectRatioT "min_aspect".)
  std::optional<double> max_aspect_ratio = 10.0;
};

/// \brief Why the decimation stopped.
enum class DecimateStop {
  target_reached,    ///< the face count reached the target (or was already at or below it)
  no_legal_collapse, ///< every remaining collapse is refused by the topology or a guard
};

/// "target reached", "no legal collapse".
std::string to_string(DecimateStop stop);

/// \brief Edge collapses left at the end, by what refuses them (OpenMesh only; each
/// remaining half-edge counted once per guard that refuses it, topology first: a half-edge
/// refused by the topology is not asked about the guards).
struct BlockedCollapses {
  Eigen::Index by_topology = 0;   ///< non-manifold result, tetrahedron-like one-ring, ...
  Eigen::Index by_normal = 0;     ///< the normal guard
  Eigen::Index by_aspect = 0;     ///< the aspect-ratio guard
  Eigen::Index legal = 0;         ///< allowed by everything (0 when no legal collapse is left)
};

struct DecimateResult {
  SurfaceMesh mesh;                   ///< the decimated surface, same unit and frame, no unused vertex
  Eigen::Index input_vertices = 0;    ///< referenced by a face
  Eigen::Index input_faces = 0;
  Eigen::Index target_faces = 0;      ///< as given or from the ratio
  Eigen::Index collapses = 0;         ///< edge collapses done (OpenMesh; VTK: vertices removed)
  DecimateStop stopped_by = DecimateStop::target_reached;
  BlockedCollapses blocked;           ///< OpenMesh only, at the end
  double seconds = 0.0;               ///< wall time of the decimation proper
};

/// \brief Decimates a triangle surface to a face count.
/// \param vertices #V×3, any unit (the decimation is scale-independent), any frame
/// \param faces #F×3 vertex indices; OpenMesh needs an oriented edge-manifold surface
/// \pre exactly one of options.target_faces and options.ratio is set
/// \throws InputError for bad options (no target, both, a non-positive target, a ratio
/// outside (0, 1], a guard out of range), an empty or ill-formed input (index out of range,
/// non-finite coordinate, a face repeating a vertex), and, for OpenMesh, a face that makes an
/// edge non-manifold or the orientation inconsistent (naming the face)
DecimateResult decimate(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces,
                        const DecimateOptions& options);

/// \brief Shape of a surface's triangles: angles and aspect ratio (longest edge over its
/// height; 2/√3 ≈ 1.1547 for an equilateral triangle, ∞ for a degenerate one).
struct TriangleQuality {
  Eigen::Index faces = 0;
  double min_angle_deg = 0.0;        ///< smallest angle of any triangle
  double min_angle_p05_deg = 0.0;    ///< 5th percentile of the per-triangle smallest angle
  double min_angle_median_deg = 0.0; ///< median of the per-triangle smallest angle
  double aspect_median = 0.0;        ///< median aspect ratio
  double aspect_p95 = 0.0;           ///< 95th percentile
  double aspect_max = 0.0;           ///< worst triangle
  Eigen::Index below_20_deg = 0;     ///< triangles with an angle under 20°
};

/// \brief Triangle quality of (V, F). \throws InputError for an empty or ill-formed input
TriangleQuality triangle_quality(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces);

} // namespace artimate::mesh
