#pragma once
/// \file
/// \brief What the COLLADA (rig/collada.h) and glTF (rig/gltf.h) writers export — a skinned,
/// animated model — and the joint layout both use.
///
/// **Joint layout.** A bone stretches by a non-uniform scale in its own axes (stretch along
/// y, lateral scale on x and z). In COLLADA and glTF a node's scale propagates to its
/// children, so a chain of joints mirroring the bone tree would shear the children; glTF's
/// TRS nodes and Blender's pose bones cannot express the compensating shear. The writers
/// therefore use a flat hierarchy in which no scale is ever inherited:
///   - one static skeleton root joint, named after the armature's root node, at its rest
///     position with the forward axes of forward_joint_axes() and unit scale;
///   - every bone a direct child of the root, its global transform the bone's full pose,
///     G = T(head) · R · diag(lateral, stretch, lateral), so its y axis runs head → tail;
///   - one more child of the root, "Jaw", the jaw's rigid motion (Pose::jaw) applied to its
///     rest frame (at SkinnedModel::jaw_joint_head, forward axes).
/// The inverse bind matrix of a joint is the inverse of its rest transform (bones:
/// T(rest head) · rest_rotation, unit scale). Hence joint_global · IBM equals
/// deformation(bone, state) of rig/animation.h (and Pose::jaw for the Jaw joint) exactly,
/// and a skinned vertex Σ w · joint_global · IBM · v is rig/skinning.h's LBS.
///
/// **Joint order** (the skin's joint list in both formats): the bones in Armature::bones
/// order, then the Jaw, then the root — so an influence index of rig/weights.h (bones, then
/// the jaw) is also the joint index; the root carries no weight.

#include "mesh/surface_mesh.h"
#include "rig/animation.h"
#include "rig/armature.h"
#include "rig/weights.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <optional>
#include <string>
#include <vector>

namespace artimate::rig {

/// \brief A skinned, animated model: the input of write_collada() and write_gltf().
struct SkinnedModel {
  std::string name = "model"; ///< model name (scene, animation); empty → "model"
  /// The parts (e.g. tongue, mandible, lower_teeth, maxilla, upper_teeth): #V×3 metres,
  /// model frame, rest pose; each needs at least one face. Part names name the exported
  /// meshes (empty → "part<i>"; repeated names get a suffix "_2", "_3", ...).
  std::vector<mesh::SurfaceMesh> parts;
  /// Per part (same order and count as `parts`): its skin weights (rig/weights.h: bone
  /// heat for the tongue, jaw_weights() for the mandible and lower teeth, rigid_weights()
  /// for a part bound to one bone), or nullopt for a static part that never moves (maxilla,
  /// upper teeth), exported as a plain mesh.
  std::vector<std::optional<SkinWeights>> weights;
  Armature armature;   ///< at least one bone
  Animation animation; ///< at least one frame; frame_rate_hz > 0; exported times start at 0
  /// Where the Jaw joint sits at rest (metres, model frame), e.g. the Jaw coil's seed. It
  /// only places the joint for display; the exported deformation does not depend on it.
  Eigen::Vector3d jaw_joint_head = Eigen::Vector3d::Zero();
  /// Morph targets, applied to their part's rest vertices before skinning (glTF's order):
  /// skinned(rest + Σ weight · displacements). Written by write_gltf() (one target per
  /// part at most, a `weights` channel); write_collada() ignores them.
  struct MorphTarget {
    std::string name;               ///< e.g. "volume_correction"
    int part = -1;                  ///< index into `parts`
    Eigen::MatrixX3d displacements; ///< #V×3 of the part, metres per unit weight, model frame
    std::vector<double> weights;    ///< one per animation frame, finite
  };
  std::vector<MorphTarget> morph_targets;
};

enum class JointKind { bone, jaw, root };

/// \brief One exported joint.
struct ExportJoint {
  std::string name; ///< bone name, "Jaw", or the root node's name (unique, see export_joints())
  JointKind kind = JointKind::bone;
  int bone = -1; ///< index into Armature::bones for a bone, else −1
};

/// \brief A joint's transform as translation · rotation · scale (glTF's TRS), mapping the
/// joint's own axes into the model frame (metres).
struct JointTransform {
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity(); ///< unit within 1e-6
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();              ///< in the joint's own axes
  /// T(translation) · R(rotation) · diag(scale), R as rotation.toRotationMatrix().
  Eigen::Affine3d matrix() const;
};

/// \brief The axes of the root and Jaw joints in the model frame (columns x, y, z):
/// y forward (model +x), z up (model +z), x to the right (model −y) — the bone convention
/// of rig/armature.h for a bone pointing forward.
Eigen::Matrix3d forward_joint_axes();

/// \brief The exported joints in skin order: the bones, then the Jaw, then the root.
///
/// Bones keep their names and the root keeps the armature's root node name; the jaw joint
/// is "Jaw", or "Jaw_2", "Jaw_3", ... if a bone or the root already has that name.
std::vector<ExportJoint> export_joints(const Armature& armature);

/// \brief Rest (bind) transform of every joint (export_joints() order), model frame: bones
/// T(rest head) · rest_rotation; the Jaw T(jaw_joint_head) · forward axes; the root
/// T(root_position) · forward axes. All with unit scale.
std::vector<JointTransform> joint_rest_transforms(const Armature& armature,
                                                  const Eigen::Vector3d& jaw_joint_head);

/// \brief Global transform of every joint in `pose` (export_joints() order), model frame:
/// bones (head, rotation, (lateral, stretch, lateral)); the Jaw Pose::jaw ∘ its rest
/// transform; the root at rest. For joint j < #bones + 1,
/// pose[j].matrix() · rest[j].matrix()⁻¹ equals influence_transforms(armature, pose)[j].
/// \throws InputError as require_valid_pose()
std::vector<JointTransform> joint_pose_transforms(const Armature& armature,
                                                  const Eigen::Vector3d& jaw_joint_head,
                                                  const Pose& pose);

/// \brief Throws unless `model` can be exported: at least one part, one weights entry per
/// part, every part well formed (finite vertices, face indices in range) with at least one
/// face, weights fitting their part and the armature (require_valid_weights()), at least one
/// bone, finite bones with orthonormal rest rotations, a finite root position and jaw joint
/// head, at least one frame, a finite frame rate > 0, frame times distinct in float32, and
/// every frame a valid pose (require_valid_pose()).
/// \throws InputError naming the part, the bone or the frame and the value found
void require_valid_model(const SkinnedModel& model);

} // namespace artimate::rig
