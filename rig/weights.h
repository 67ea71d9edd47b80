#pragma once
/// \file
/// \brief Skin weights: the per-vertex influences that skinning (rig/skinning.h) and the
/// COLLADA/glTF writers consume, automatic weights by bone heat, and rigid bindings.
///
/// **Influence indices.** An influence index in [0, #bones) is a bone of the Armature
/// (Armature::bones order); the index #bones (jaw_influence()) is the jaw, which moves by
/// Pose::jaw. Exporters emit the jaw as one joint appended after the bones, so an influence
/// index is also a joint index there.

#include "mesh/laplacian.h"
#include "mesh/surface_mesh.h"
#include "rig/armature.h"

#include <Eigen/Core>

#include <array>
#include <vector>

namespace artimate::rig {

/// Most influences a vertex may have (glTF's JOINTS_0/WEIGHTS_0, one vec4 each).
constexpr int kMaxInfluences = 4;

/// \brief The influences of one vertex: up to 4 (influence index, weight) pairs.
///
/// Used slots come first, largest weight first; unused slots hold index 0 and weight 0
/// (glTF requires index 0 for zero weights). Weights are non-negative and sum to 1.
struct VertexInfluences {
  std::array<int, kMaxInfluences> index{};     ///< influence indices (bones, then the jaw)
  std::array<double, kMaxInfluences> weight{}; ///< weights, ≥ 0, summing to 1
  int count() const;                           ///< number of slots with a non-zero weight
};

/// \brief Per-vertex skin weights of one mesh, for an armature with `num_bones` bones.
struct SkinWeights {
  std::vector<VertexInfluences> vertices; ///< #V, in the mesh's vertex order
  int num_bones = 0;                      ///< bones of the armature; index num_bones = the jaw

  Eigen::Index num_vertices() const { return static_cast<Eigen::Index>(vertices.size()); }
  int num_influences() const { return num_bones + 1; } ///< bones and the jaw
  /// \brief Dense #V × (num_bones + 1) matrix, column j = weights of influence j (last = jaw).
  Eigen::MatrixXd dense() const;
};

/// Influence index of the jaw for this armature (= number of bones).
int jaw_influence(const Armature& armature);

/// \brief Throws unless `weights` fit a mesh of `num_vertices` vertices and an armature of
/// `num_bones` bones: sizes match, indices in [0, num_bones], weights finite and ≥ 0, each
/// vertex's weights summing to 1 within 1e-6.
/// \param what names the mesh or part in messages (e.g. "tongue")
/// \throws InputError naming `what`, the vertex, the slot and the value found
void require_valid_weights(const SkinWeights& weights, Eigen::Index num_vertices, int num_bones,
                           const std::string& what = "skin weights");

struct SparsifyOptions {
  double prune_threshold = 0.01;       ///< weights below this (after clamping) are dropped; [0, 1)
  int max_influences = kMaxInfluences; ///< keep at most this many (the largest); 1..4
};

/// \brief Turns dense weights into SkinWeights: clamp each weight to [0, 1], drop those below
/// the threshold, keep the `max_influences` largest (ties: lower index first), renormalise
/// to sum 1. A vertex whose weights all fall below the threshold keeps its largest one;
/// a vertex with no positive weight at all is an error.
/// \param dense #V × n, n = num_bones (bones only) or num_bones + 1 (last column the jaw)
/// \throws InputError on a non-finite entry, a row without a positive weight, a column
///         count other than num_bones or num_bones + 1, or options out of range
SkinWeights sparsify_weights(const Eigen::MatrixXd& dense, int num_bones,
                             const SparsifyOptions& options = {});

/// \brief Every vertex bound to one influence with weight 1 (a bone, or the jaw with
/// `influence == jaw_influence(armature)`), e.g. mandible and teeth to the jaw.
/// \throws InputError if `influence` is outside [0, #bones] or num_vertices < 0
SkinWeights rigid_weights(Eigen::Index num_vertices, const Armature& armature, int influence);

/// \brief Every vertex bound to the jaw (mandible, lower teeth).
/// \throws InputError if num_vertices < 0
SkinWeights jaw_weights(Eigen::Index num_vertices, const Armature& armature);

/// \brief How the lumped vertex areas of the Laplacian's mass matrix are computed.
/// The mass matrix of bone heat's Laplacian (mesh/laplacian.h): mixed_voronoi (Meyer,
/// Desbrun, Schröder & Barr 2003) or barycentric.
using VertexArea = mesh::VertexArea;

struct BoneHeatOptions {
  double heat_constant = 1.0;       ///< c in H = c·k/d² (Baran & Popović use 1); > 0
  double tie_tolerance = 0.01;      ///< bones within (1 + this)·d_min of a vertex share its heat
  SparsifyOptions sparsify;         ///< clamping, pruning (0.01), at most 4 influences, renormalise
  bool use_visibility = true;       ///< heat only from bones visible from the vertex (the paper)
  double visibility_epsilon = 1e-7; ///< × bbox diagonal, cut off both ends of visibility segments
  double min_distance = 1e-5; ///< × bbox diagonal: floor of d (a vertex on a bone); (0, 0.01]
  VertexArea vertex_area = VertexArea::mixed_voronoi; ///< mass matrix of the Laplacian
};

/// \brief Automatic weights and what happened while computing them.
struct BoneHeatResult {
  SkinWeights weights; ///< the weights (bones only; the jaw is never used)
  std::vector<Eigen::Index> influenced_vertices; ///< per bone: vertices with a non-zero weight
  /// Referenced vertices from which no bone was visible (before the per-component fallback;
  /// 0 when visibility is off).
  Eigen::Index num_vertices_without_visible_bone = 0;
  /// Vertices in no triangle (or only in degenerate ones): bound to their nearest bone.
  Eigen::Index num_unreferenced_vertices = 0;
  int num_components = 0;          ///< connected components of the mesh (faces sharing vertices)
  int num_fallback_components = 0; ///< components none of whose vertices saw any bone
  bool used_fallback = false;      ///< num_fallback_components > 0
};

/// \brief Automatic skin weights by bone heat diffusion (Blender's "automatic weights").
///
/// Solves, for every bone b, (A·H + L_c) w_b = A·H·p_b with one sparse LDLᵀ factorisation:
/// L_c the positive semi-definite cotangent Laplacian, A the lumped vertex areas, H_jj =
/// c·k/d_j² where d_j is the distance from vertex j to the nearest bone (segment) visible
/// from it — the segment from the vertex to the bone's closest point crosses no triangle —
/// and k the number of visible bones within 1 % of d_j, each getting p_bj = 1/k. Lengths are
/// measured in units of the mesh's bounding-box diagonal, so the weights do not depend on
/// the mesh's unit or scale. A connected component none of whose vertices sees any bone
/// (a separate part, a mesh scaled away from its bones) takes its heat from the nearest
/// bones without the visibility test, where Blender reports "Bone Heat Weighting: failed
/// to find solution for one or more bones". The solution is then clamped, pruned, limited
/// to 4 influences and renormalised (sparsify_weights()). Fixed bones get weights too.
/// \cite Baran & Popović 2007, "Automatic rigging and animation of 3D characters", §4.
/// \param mesh #V×3 vertices, any unit, the armature's frame and unit
/// \param armature the rest-pose bones (head → tail segments), same unit as the mesh
/// \throws InputError if the armature has no bones or a non-finite bone, the mesh is not
///         well formed (mesh::require_well_formed), has no face, or all its vertices
///         coincide, or an option is out of range; nothing is modified
/// \throws SolverError if the sparse factorisation fails (not expected: the system is SPD)
BoneHeatResult bone_heat_weights(const mesh::SurfaceMesh& mesh, const Armature& armature,
                                 const BoneHeatOptions& options = {});

} // namespace artimate::rig
