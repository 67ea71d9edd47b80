#pragma once
/// \file
/// \brief Volume correction of a skinned closed surface: a kinematic, per-frame offset
/// along the vertex normals that restores the rest volume exactly, while the virtual coils
/// (anchors on the surface) do not move.
///
/// Skinning (rig/skinning.h) changes the tongue's volume where weights blend (LBS loses
/// volume under twist, stretchable bones gain or lose it). After skinning, each vertex i is
/// moved to
///     p_i' = p_i + α · m_i · n_i,
/// where n_i is the posed surface's unit area-weighted vertex normal (the normalised sum of
/// the unnormalised cross products of the incident faces) and m_i ∈ [0, 1] a mask fixed at
/// rest: 0 within `inner_radius_m` of every anchor, 1 beyond `outer_radius_m`, a C¹
/// smoothstep between (Euclidean distance at rest from the vertex to the anchor's closest
/// point on the rest surface); the three corners of each anchor's closest triangle are 0
/// too, so anchors stay fixed on coarse meshes. The enclosed volume of the moved surface is an exact cubic
/// V(α) = c0 + c1 α + c2 α² + c3 α³ (divergence theorem, each face's triple product
/// expanded in α); α is its root nearest 0 found by safeguarded Newton iteration with the
/// closed-form derivative, so V(α) = V0 to the tolerance. Each frame is solved on its own
/// (no state carried between frames): the result does not depend on frame order, and
/// frames may be corrected in parallel.
///
/// An anchor (virtual coil) is carried with the surface at its closest point: its
/// displacement is the barycentric blend of its triangle's three vertex displacements,
/// exactly zero with correct() (those vertices are masked) and, with correct_along(), zero
/// for directions that vanish where the mask does (a skinned rest_morph_target()). It is
/// measured and reported per frame either way.

#include "core/progress.h"
#include "mesh/surface_mesh.h"
#include "mesh/triangle_tree.h"
#include "rig/export.h"
#include "rig/skinning.h"

#include <Eigen/Core>

#include <array>
#include <vector>

namespace artimate::rig {

struct VolumeCorrectionOptions {
  double inner_radius_m = 0.004;  ///< vertices this close to an anchor never move, metres; ≥ 0
  double outer_radius_m = 0.012;  ///< the mask reaches 1 at this distance, metres; > inner
  double tolerance = 1e-12;       ///< stop when |V(α)/V0 − 1| ≤ this; in (0, 1e-3]
  int max_iterations = 50;        ///< Newton/bisection iterations per frame; ≥ 1
  /// Largest |α| searched, as a fraction of the rest bounding-box diagonal; (0, 1].
  double max_offset_fraction = 0.25;
};

/// \brief What the correction did to one frame.
struct VolumeCorrectionFrame {
  double alpha_m = 0.0;      ///< normal offset where the mask is 1, metres (> 0 inflates)
  double ratio_before = 1.0; ///< V/V0 of the vertices as given (skinned)
  double ratio_after = 1.0;  ///< V/V0 after the correction (= ratio_before if not converged)
  double max_vertex_displacement_mm = 0.0; ///< largest |p_i' − p_i|, millimetres
  double max_coil_displacement_mm = 0.0;   ///< largest anchor displacement, millimetres
  int iterations = 0;        ///< iterations used
  bool converged = false;    ///< false: no root within the search range; vertices unchanged
};

/// \brief Precomputed volume correction of one closed surface (the rest tongue): the mask,
/// the anchors' closest points and V0 are computed once; correct() then runs per frame
/// without state, O(#F), and is safe to call concurrently from several threads.
class VolumeCorrector {
public:
  /// \param rest the rest surface, closed and outward oriented, metres, model frame
  /// \param anchors #A×3 rest positions of the virtual coils (seeds), metres, model frame;
  ///        0 rows: the mask is 1 everywhere
  /// \throws InputError if `rest` is not well formed, has no face, its volume is not > 0,
  ///         an anchor is not finite, or an option is out of range; nothing is modified
  VolumeCorrector(const mesh::SurfaceMesh& rest, const Eigen::MatrixX3d& anchors,
                  const VolumeCorrectionOptions& options = {});

  /// \brief Corrects `vertices` in place (posed positions, #V×3, metres, model frame, the
  /// rest mesh's vertex order and faces).
  /// \throws InputError if the row count differs from the rest mesh's or a vertex is not
  ///         finite; `vertices` is then unchanged
  VolumeCorrectionFrame correct(Eigen::MatrixX3d& vertices) const;
  /// \brief As above; also writes each anchor's displacement (#A×3, metres, model frame) to
  /// `anchor_displacements`: add it to the skinned virtual coils so they ride the surface.
  VolumeCorrectionFrame correct(Eigen::MatrixX3d& vertices,
                                Eigen::MatrixX3d& anchor_displacements) const;

  /// \brief As correct(), along caller-given directions (#V×3, metres per unit α, model
  /// frame) instead of the posed normals times the mask. For an exportable correction, pass
  /// the skinned morph target: with LBS, skin(rest + rest_morph_target()) − skin(rest) for
  /// the frame's pose (exact, LBS being affine in the rest position; close for DQS), so the
  /// frame is reproduced by a glTF morph target with weight alpha_m.
  /// \throws InputError as correct(), or if `directions` has another row count or a
  /// non-finite entry; `vertices` is then unchanged
  VolumeCorrectionFrame correct_along(Eigen::MatrixX3d& vertices, const Eigen::MatrixX3d& directions,
                                      Eigen::MatrixX3d& anchor_displacements) const;

  /// \brief m_i times the rest surface's unit area-weighted vertex normal, #V×3 (a morph
  /// target in the rest frame, metres per unit α).
  const Eigen::MatrixX3d& rest_morph_target() const { return rest_morph_; }

  /// \brief The cubic's coefficients (c0..c3, m³) of V(α) for `vertices` (no change made).
  /// \throws InputError as correct()
  std::array<double, 4> volume_cubic(const Eigen::MatrixX3d& vertices) const;

  double rest_volume_m3() const { return rest_volume_m3_; } ///< V0, m³
  const Eigen::VectorXd& mask() const { return mask_; }     ///< #V, in [0, 1]
  /// Each anchor's closest point on the rest surface (mesh/triangle_tree.h).
  const std::vector<mesh::SurfacePoint>& anchors() const { return anchors_; }
  Eigen::Index num_vertices() const { return mask_.size(); }
  const VolumeCorrectionOptions& options() const { return options_; }

private:
  void require_vertices(const Eigen::MatrixX3d& vertices) const;
  Eigen::MatrixX3d directions(const Eigen::MatrixX3d& vertices) const;
  VolumeCorrectionFrame apply(Eigen::MatrixX3d& vertices, const Eigen::MatrixX3d& directions,
                              Eigen::MatrixX3d& anchor_displacements) const;

  Eigen::MatrixX3i faces_;
  Eigen::VectorXd mask_;
  Eigen::MatrixX3d rest_morph_;
  std::vector<mesh::SurfacePoint> anchors_;
  VolumeCorrectionOptions options_;
  double rest_volume_m3_ = 0.0;
  double max_offset_m_ = 0.0;
};

/// \brief A corrected copy of posed vertices and what the correction did.
struct VolumeCorrectionResult {
  Eigen::MatrixX3d vertices; ///< #V×3, metres, model frame
  VolumeCorrectionFrame frame;
};

/// \brief One-off: corrects a copy of `posed` (#V×3, metres) against `rest` and `anchors`.
/// \throws InputError as VolumeCorrector's constructor and correct()
VolumeCorrectionResult correct_volume(const mesh::SurfaceMesh& rest,
                                      const Eigen::MatrixX3d& anchors,
                                      const Eigen::MatrixX3d& posed,
                                      const VolumeCorrectionOptions& options = {});

/// \brief Figures of a correction over an animation.
struct VolumeCorrectionSummary {
  double max_abs_alpha_mm = 0.0;           ///< largest |α| of a converged frame, mm
  double max_vertex_displacement_mm = 0.0;
  double max_coil_displacement_mm = 0.0;
  std::int64_t frames = 0;
  std::int64_t frames_not_converged = 0;
  double ratio_before_min = 0.0, ratio_before_max = 0.0; ///< V/V0 skinned
  double ratio_after_min = 0.0, ratio_after_max = 0.0;   ///< V/V0 corrected
  void add(const VolumeCorrectionFrame& frame);
};

/// \brief The correction of one part over a whole animation: α per frame along the skinned
/// rest morph target (VolumeCorrector::correct_along with skin(rest + D) − skin(rest)).
struct AnimationVolumeCorrection {
  Eigen::MatrixX3d rest_morph;                ///< D, #V×3, metres per unit α
  std::vector<double> alpha_m;                ///< per frame, metres (0 where not converged)
  std::vector<VolumeCorrectionFrame> frames;  ///< per frame
  VolumeCorrectionSummary summary;
  /// \brief The correction as two morph targets on `part` that players clamping weights to
  /// [0, 1] (Blender, engines) replay exactly under LBS: "volume_correction_inflate" = s·D
  /// and "volume_correction_deflate" = −s·D (s = the largest |α|, 1 mm if all are 0),
  /// weighted max(±α, 0)/s ∈ [0, 1]; their sum is α·D, linear between keyframes as α.
  std::vector<SkinnedModel::MorphTarget> morph_targets(int part) const;
};

/// \brief Corrects the volume of `model.parts[part]` in every frame of `model.animation`,
/// skinned by `method`, anchored at `anchors` (#A×3 rest positions, metres).
/// \param progress stage "volume correction"
/// \throws InputError as VolumeCorrector and rig::Skinner, or for a part without weights
AnimationVolumeCorrection correct_animation_volume(const SkinnedModel& model, int part,
                                                   const Eigen::MatrixX3d& anchors,
                                                   SkinningMethod method = SkinningMethod::lbs,
                                                   const VolumeCorrectionOptions& options = {},
                                                   const ProgressCallback& progress = {});

} // namespace artimate::rig
