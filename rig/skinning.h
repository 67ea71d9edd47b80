#pragma once
/// \file
/// \brief Skinning: rest-pose vertices (and normals) carried to a Pose by their skin weights,
/// by linear blend skinning (LBS) or dual-quaternion skinning (DQS).
///
/// The influences are the armature's bones, each moving rest-pose points by
/// deformation(bone, state) of rig/animation.h, and the jaw (influence index #bones, see
/// rig/weights.h), moving them by Pose::jaw.
///
/// **LBS**: v' = (Σ_j w_j D_j) v, normals by the inverse transpose of the blended linear
/// part (its cofactor matrix, then normalised). Exact for rigidly bound vertices; blending
/// rotations shrinks the mesh where weights mix (the "candy-wrapper" under twist).
///
/// **DQS with scale, two-phase** (Kavan, Collins, Žára & O'Sullivan 2008, "Geometric
/// skinning with approximate dual quaternion blending", ACM ToG 27(4), the two-phase method
/// for non-rigid joint transformations): each influence's map is split exactly as
/// D_j = C_j ∘ S_j, where S_j is the bone's scale in its own rest axes about its rest head
/// h₀, S_j(p) = h₀ + R_rest · diag(lateral, stretch, lateral) · R_restᵀ · (p − h₀), and
/// C_j(p) = head + R · R_restᵀ · (p − h₀) is rigid (for the jaw, S = scale·I and C the
/// rotation and translation). Phase 1 blends the S_j linearly: p_s = (Σ_j w_j S_j) p.
/// Phase 2 blends the rigid parts as unit dual quaternions (Kavan et al. 2007, "Skinning
/// with dual quaternions", I3D; quaternions flipped to the hemisphere of the vertex's first
/// slot, its largest influence, so the blend's real part has norm ≥ that slot's weight) and
/// applies the normalised blend to p_s. Normals: the rotation of the blended dual
/// quaternion times the cofactor of Σ_j w_j S_j, normalised.
/// A vertex bound to one influence moves exactly by D_j under both methods.

#include "mesh/surface_mesh.h"
#include "rig/animation.h"
#include "rig/armature.h"
#include "rig/weights.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>
#include <string_view>
#include <vector>

namespace artimate::rig {

enum class SkinningMethod {
  lbs, ///< linear blend skinning
  dqs, ///< two-phase dual-quaternion skinning (scale blended linearly, then DQS)
};

/// "lbs", "dqs".
std::string to_string(SkinningMethod method);
/// \brief "lbs" or "dqs" → the method. \throws InputError naming the value and the choices
SkinningMethod parse_skinning_method(std::string_view name);

struct SkinningOptions {
  SkinningMethod method = SkinningMethod::lbs; ///< how the influences' transforms are blended
};

/// \brief Throws unless `pose` fits `armature`: one state per bone, finite heads, unit
/// rotations (within 1e-6), stretch and lateral scale finite and > 0, a finite jaw with a
/// proper rotation (det ≈ +1) and scale > 0.
/// \throws InputError naming the bone (or the jaw) and the value found
void require_valid_pose(const Armature& armature, const Pose& pose);

/// \brief The affine map (rest → posed, model frame) of every influence for `pose`:
/// deformation(bone, state) for each bone in order, then the jaw's transform (last).
/// \throws InputError as require_valid_pose()
std::vector<Eigen::Affine3d> influence_transforms(const Armature& armature, const Pose& pose);

/// \brief Precomputed skinning of one mesh: the weights and rest geometry are checked and
/// packed once; skin() then poses them per frame without allocating (when the output
/// matrices already have #V rows) — the object to reuse across an animation's frames.
class Skinner {
public:
  /// \param rest_vertices #V×3, metres, model frame (rest pose)
  /// \throws InputError if the armature has no bones, the weights do not fit (see
  ///         require_valid_weights()) or a vertex is not finite
  Skinner(const Armature& armature, const SkinWeights& weights,
          const Eigen::MatrixX3d& rest_vertices, const SkinningOptions& options = {});
  /// \param rest_normals #V×3 unit normals at rest (zero rows allowed), model frame
  /// \throws InputError as above, or if the normals' row count differs or one is not finite
  Skinner(const Armature& armature, const SkinWeights& weights,
          const Eigen::MatrixX3d& rest_vertices, const Eigen::MatrixX3d& rest_normals,
          const SkinningOptions& options = {});

  /// \brief Posed vertices written into `vertices` (resized to #V×3 only if its size differs).
  /// \throws InputError as require_valid_pose(); `vertices` is then unchanged
  void skin(const Pose& pose, Eigen::MatrixX3d& vertices);
  /// \brief Posed vertices and unit normals (zero where the rest normal is zero).
  /// \throws InputError as require_valid_pose(), or if the Skinner was built without normals
  void skin(const Pose& pose, Eigen::MatrixX3d& vertices, Eigen::MatrixX3d& normals);

  /// \brief Replaces the rest positions (#V×3, metres), e.g. by rest + Σ w · morph target.
  /// \throws InputError if the row count differs or a vertex is not finite; unchanged then
  void set_rest_vertices(const Eigen::MatrixX3d& rest_vertices);

  Eigen::Index num_vertices() const { return static_cast<Eigen::Index>(influences_.size()); }
  bool has_normals() const { return !rest_normals_.empty(); }
  SkinningMethod method() const { return options_.method; }

private:
  void prepare(const Pose& pose);
  template <bool WithNormals>
  void run_lbs(double* vx, double* nx) const;
  template <bool WithNormals>
  void run_dqs(double* vx, double* nx) const;

  std::vector<Bone> bones_;
  SkinningOptions options_;
  std::vector<VertexInfluences> influences_;
  std::vector<double> rest_;         // 3 per vertex
  std::vector<double> rest_normals_; // 3 per vertex, or empty
  std::vector<double> matrices_;     // LBS: 12 per influence, row-major 3×4
  std::vector<double> scales_;       // DQS: 12 per influence, S_j row-major 3×4
  std::vector<double> dual_quats_;   // DQS: 8 per influence, (w, x, y, z) real then dual
  bool has_scale_ = false;           // DQS: some S_j is not the identity this frame
};

/// \brief One-off: the vertices of `rest_vertices` (#V×3, metres) posed by `pose`.
/// \throws InputError as Skinner's constructor and require_valid_pose()
Eigen::MatrixX3d skin_vertices(const Eigen::MatrixX3d& rest_vertices, const SkinWeights& weights,
                               const Armature& armature, const Pose& pose,
                               const SkinningOptions& options = {});

/// \brief One-off: a copy of `rest` with its vertices posed. Landmarks are dropped (they have
/// no weights); name and faces are kept.
/// \throws InputError as skin_vertices()
mesh::SurfaceMesh skin(const mesh::SurfaceMesh& rest, const SkinWeights& weights,
                       const Armature& armature, const Pose& pose,
                       const SkinningOptions& options = {});

} // namespace artimate::rig
