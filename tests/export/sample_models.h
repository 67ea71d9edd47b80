#pragma once
// Skinned, animated sample models for the COLLADA/glTF writer tests (tests/rig/export_test.cpp)
// and the external-program checks (tests/export/write_sample.cpp): a two-bone tube with a
// jaw-bound and a static part, and the embedded default model at low resolution.

#include "rig_helpers.h"

#include "data/default_model.h"
#include "rig/armature.h"
#include "rig/export.h"
#include "rig/skinning.h"
#include "rig/volume_correction.h"
#include "rig/weights.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <vector>

namespace artimate::test {

/// Forward kinematics for samples: bone b turns by `local[b]` relative to its parent's turn
/// (world-frame rotations composed parent first), stretches by `stretch[b]` with lateral
/// scale 1/sqrt(stretch), and starts at its parent's posed tail (root bones: at their rest
/// head moved by `root_motion`).
inline rig::Pose fk_pose(const rig::Armature& arm, const std::vector<Eigen::Matrix3d>& local,
                         const std::vector<double>& stretch, const RigidTransform& root_motion,
                         const RigidTransform& jaw) {
  rig::Pose pose = rig::rest_pose(arm);
  std::vector<Eigen::Matrix3d> turn(arm.bones.size());
  for (std::size_t b = 0; b < arm.bones.size(); ++b) {
    const rig::Bone& bone = arm.bones[b];
    const Eigen::Matrix3d parent_turn =
        bone.parent < 0 ? root_motion.rotation : turn[static_cast<std::size_t>(bone.parent)];
    turn[b] = parent_turn * local[b];
    rig::BoneState& s = pose.bones[b];
    s.rotation = Eigen::Quaterniond(turn[b] * bone.rest_rotation);
    s.stretch = stretch[b];
    s.lateral_scale = 1.0 / std::sqrt(stretch[b]);
    s.head = bone.parent < 0 ? root_motion.apply(bone.head)
                             : rig::posed_tail(arm.bones[static_cast<std::size_t>(bone.parent)],
                                               pose.bones[static_cast<std::size_t>(bone.parent)]);
  }
  pose.jaw = jaw;
  return pose;
}

inline Eigen::Matrix3d turn(double degrees, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(degrees * 3.14159265358979323846 / 180.0, axis.normalized())
      .toRotationMatrix();
}

/// The jaw's motion: a rotation by `degrees` about the y axis through `pivot`, then `shift`,
/// with uniform `scale` about the pivot.
inline RigidTransform jaw_motion(double degrees, const Eigen::Vector3d& pivot,
                                 const Eigen::Vector3d& shift, double scale = 1.0) {
  RigidTransform t;
  t.rotation = turn(degrees, Eigen::Vector3d::UnitY());
  t.scale = scale;
  t.translation = pivot - scale * (t.rotation * pivot) + shift;
  return t;
}

/// The two-bone tube of rig_helpers.h (402 vertices; bones A → B → C along x) with smooth
/// weights across the joint at x = 30 mm, a small tube bound to the jaw ("jaw", 8 rings × 8)
/// and a static one ("palate"); three frames at 25 Hz: rest, a bend with stretch and a jaw
/// opening, a twist with the jaw opened further and scaled by 1.03.
inline rig::SkinnedModel tube_sample() {
  const TubeRig tr = two_bone_tube();
  rig::SkinnedModel m;
  m.name = "tube";
  m.armature = tr.armature;
  m.parts.push_back(tr.mesh);
  const Eigen::Index nv = tr.mesh.num_vertices();
  Eigen::MatrixXd dense(nv, 2);
  for (Eigen::Index v = 0; v < nv; ++v) {
    const double t = std::clamp((tr.mesh.vertices(v, 0) - 0.020) / 0.020, 0.0, 1.0);
    const double w1 = t * t * (3 - 2 * t);
    dense(v, 0) = 1 - w1;
    dense(v, 1) = w1;
  }
  m.weights.emplace_back(rig::sparsify_weights(dense, 2));

  mesh::SurfaceMesh jaw =
      tube(Eigen::Vector3d(0.0, 0.0, -0.02), Eigen::Vector3d(0.03, 0.0, -0.02), 0.004, 8, 8, "jaw");
  m.weights.emplace_back(rig::jaw_weights(jaw.num_vertices(), m.armature));
  m.parts.push_back(jaw);
  m.parts.push_back(tube(Eigen::Vector3d(0.0, 0.0, 0.02), Eigen::Vector3d(0.03, 0.0, 0.02), 0.004,
                         4, 6, "palate"));
  m.weights.emplace_back(std::nullopt);
  m.jaw_joint_head = Eigen::Vector3d(0.03, 0.0, -0.02);

  m.animation.frame_rate_hz = 25.0;
  m.animation.start_time_s = 1.5;
  const Eigen::Vector3d pivot(-0.01, 0.0, -0.01);
  m.animation.frames.push_back(rig::rest_pose(m.armature));
  m.animation.frames.push_back(
      fk_pose(m.armature, {turn(10, Eigen::Vector3d::UnitZ()), turn(20, Eigen::Vector3d::UnitZ())},
              {0.9, 1.2}, RigidTransform::identity(),
              jaw_motion(8, pivot, Eigen::Vector3d(0.001, 0, -0.002))));
  RigidTransform root_motion;
  root_motion.translation = Eigen::Vector3d(0.002, -0.001, 0.003);
  m.animation.frames.push_back(fk_pose(
      m.armature,
      {turn(-15, Eigen::Vector3d::UnitY()),
       turn(30, Eigen::Vector3d::UnitX()) * turn(-25, Eigen::Vector3d(0, 1, 1))},
      {1.1, 0.8}, root_motion, jaw_motion(15, pivot, Eigen::Vector3d(0, 0.001, -0.003), 1.03)));
  return m;
}

/// The embedded default model (tongue ≈ 500 vertices, rigid parts ≈ 200) with its armature:
/// tongue weights by bone heat, mandible and lower teeth bound to the jaw, maxilla and upper
/// teeth static; the Jaw joint at the Jaw seed. Three frames at 25 Hz: rest; jaw opened 6°
/// about a condyle-like pivot with the tongue tip raised and stretched; jaw opened 12° with
/// the blade chains spread and the tip curled down.
inline rig::SkinnedModel default_sample() {
  model::ModelOptions mo;
  mo.tongue_vertices = 500;
  mo.rigid_vertices = 200;
  const model::DefaultModel dm = model::make_default_model(mo);
  const std::vector<mesh::Landmark> seeds = model::seed_landmarks(dm.seeds);
  rig::ArmatureGraph graph = rig::parse_armature_dot(dm.armature_dot, "default_armature.dot");
  rig::SkinnedModel m;
  m.name = "default";
  m.armature = rig::build_armature(graph, seeds);
  for (const mesh::SurfaceMesh& part : dm.parts) {
    m.parts.push_back(part);
    m.parts.back().landmarks.clear();
    if (part.name == "tongue") {
      m.weights.emplace_back(rig::bone_heat_weights(part, m.armature).weights);
    } else if (part.name == "mandible" || part.name == "lower_teeth") {
      m.weights.emplace_back(rig::jaw_weights(part.num_vertices(), m.armature));
    } else {
      m.weights.emplace_back(std::nullopt);
    }
  }
  m.jaw_joint_head = dm.seed("Jaw").position;

  const std::size_t nb = m.armature.bones.size();
  const Eigen::Vector3d pivot(-0.085, 0.0, 0.005);
  m.animation.frame_rate_hz = 25.0;
  m.animation.frames.push_back(rig::rest_pose(m.armature));
  for (int k = 1; k <= 2; ++k) {
    const RigidTransform jaw = jaw_motion(6.0 * k, pivot, Eigen::Vector3d(0.0005 * k, 0, 0));
    std::vector<Eigen::Matrix3d> local(nb, Eigen::Matrix3d::Identity());
    std::vector<double> stretch(nb, 1.0);
    for (std::size_t b = 0; b < nb; ++b) {
      const std::string& n = m.armature.bones[b].name;
      if (n == "TTipC") {
        local[b] = turn(k == 1 ? -20.0 : 25.0, Eigen::Vector3d::UnitY());
        stretch[b] = k == 1 ? 1.15 : 0.9;
      } else if (n == "TBladeL" || n == "TBladeR") {
        local[b] = turn((n == "TBladeL" ? 1.0 : -1.0) * 8.0 * k, Eigen::Vector3d::UnitZ());
        stretch[b] = 1.0 + 0.05 * k;
      } else if (n == "TBackC") {
        local[b] = turn(-4.0 * k, Eigen::Vector3d::UnitY());
        stretch[b] = 1.0 - 0.04 * k;
      }
    }
    // TRoot is attached to the jaw: the root bone starts where the jaw carries it.
    m.animation.frames.push_back(fk_pose(m.armature, local, stretch, jaw, jaw));
  }
  return m;
}

/// `m` with a volume correction of part `part` (rig/volume_correction.h) anchored at the
/// armature's bone tails, α solved per frame under LBS along the skinned rest morph target D
/// so that skin(rest + α·D) is the corrected frame; exported as pipeline/compile.cpp does:
/// two targets ±s·D ("volume_correction_inflate"/"_deflate") weighted max(±α, 0)/s. `corrected`, when given, receives those frames.
inline rig::SkinnedModel with_volume_correction(rig::SkinnedModel m, int part,
                                                std::vector<Eigen::MatrixX3d>* corrected = nullptr) {
  const mesh::SurfaceMesh& rest = m.parts.at(std::size_t(part));
  Eigen::MatrixX3d anchors(Eigen::Index(m.armature.bones.size()), 3);
  for (std::size_t b = 0; b < m.armature.bones.size(); ++b) {
    anchors.row(Eigen::Index(b)) = m.armature.bones[b].tail.transpose();
  }
  const rig::VolumeCorrector corrector(rest, anchors);
  const Eigen::MatrixX3d& d = corrector.rest_morph_target();
  const rig::SkinWeights& w = *m.weights.at(std::size_t(part));
  std::vector<double> alpha;
  for (const rig::Pose& pose : m.animation.frames) {
    Eigen::MatrixX3d posed = rig::skin_vertices(rest.vertices, w, m.armature, pose);
    const Eigen::MatrixX3d directions =
        rig::skin_vertices(rest.vertices + d, w, m.armature, pose) - posed;
    Eigen::MatrixX3d shift;
    const rig::VolumeCorrectionFrame f = corrector.correct_along(posed, directions, shift);
    alpha.push_back(f.converged ? f.alpha_m : 0.0);
    if (corrected) {
      corrected->push_back(posed);
    }
  }
  // As pipeline/compile.cpp exports it: ±s·D with weights max(±α, 0)/s in [0, 1].
  double s = 0.0;
  for (const double a : alpha) {
    s = std::max(s, std::abs(a));
  }
  s = s > 0.0 ? s : 1e-3;
  for (const double sign : {1.0, -1.0}) {
    rig::SkinnedModel::MorphTarget mt;
    mt.name = sign > 0 ? "volume_correction_inflate" : "volume_correction_deflate";
    mt.part = part;
    mt.displacements = (sign * s) * d;
    for (const double a : alpha) {
      mt.weights.push_back(std::max(0.0, sign * a) / s);
    }
    m.morph_targets.push_back(std::move(mt));
  }
  m.name += "_vc";
  return m;
}

} // namespace artimate::test
