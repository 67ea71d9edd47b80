#include "ik/animation.h"

#include "core/error.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace artimate::ik {

AnimationSolution solve_animation(const rig::Armature& armature, const PointTrajectories& targets,
                                  const std::vector<RigidTransform>& jaw,
                                  const AnimationOptions& options, const ProgressCallback& progress) {
  const std::int64_t nf = targets.num_frames();
  if (static_cast<std::int64_t>(jaw.size()) != nf) {
    throw InputError("ik::solve_animation: " + std::to_string(jaw.size()) + " jaw transforms for " +
                     std::to_string(nf) + " target frames");
  }
  if (!(options.weight > 0.0) || !std::isfinite(options.weight)) {
    throw InputError("ik::solve_animation: target weight " + std::to_string(options.weight) +
                     " (expected finite, > 0)");
  }
  if (!(options.orientation_weight_m >= 0.0) || !std::isfinite(options.orientation_weight_m)) {
    throw InputError("ik::solve_animation: orientation weight " + std::to_string(options.orientation_weight_m) +
                     " (expected finite, >= 0)");
  }
  const bool orient = options.orientation_weight_m > 0.0;
  // Per point: its bone (−1: the root node or no orientation) and, once fixed, the direction
  // its bone carries (as it points with the bone at rest).
  std::vector<int> bone_of(targets.names().size(), -1);
  std::vector<Eigen::Vector3d> carried(targets.names().size(),
                                       Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  if (orient) {
    std::string names;
    for (const std::string& n : targets.names()) {
      names += (names.empty() ? "" : ", ") + n;
    }
    if (!targets.has_axes()) {
      throw InputError("ik: orientation targets asked for, but the recording has no coil orientations (coils " +
                       names + ")");
    }
    bool any = false;
    for (std::size_t k = 0; k < bone_of.size(); ++k) {
      bone_of[k] = armature.find_bone(targets.names()[k]);
      for (std::int64_t f = 0; bone_of[k] >= 0 && f < nf && !any; ++f) {
        any = targets.axis(f, static_cast<int>(k)).allFinite();
      }
    }
    if (!any) {
      throw InputError("ik: orientation targets asked for, but every orientation of coils " + names +
                       " is missing");
    }
  }
  Solver solver(armature, options.solve);
  AnimationSolution out;
  out.nodes = targets.names();
  const std::size_t nk = out.nodes.size();
  out.animation.frame_rate_hz = targets.rate_hz();
  out.animation.start_time_s = targets.start_time_s();
  out.animation.frames.reserve(static_cast<std::size_t>(nf));
  out.residual_m.assign(static_cast<std::size_t>(nf),
                        std::vector<double>(nk, std::numeric_limits<double>::quiet_NaN()));
  out.reached.assign(static_cast<std::size_t>(nf), std::vector<bool>(nk, false));
  out.angle_error_rad.assign(static_cast<std::size_t>(nf),
                             std::vector<double>(nk, std::numeric_limits<double>::quiet_NaN()));
  out.oriented.assign(nk, false);
  // The frame's targets in point order; `slot` maps each back to its point.
  std::vector<Target> frame;
  std::vector<std::size_t> slot;
  frame.reserve(nk);
  slot.reserve(nk);
  double iterations = 0.0;
  for (std::int64_t f = 0; f < nf; ++f) {
    const auto fi = static_cast<std::size_t>(f);
    frame.clear();
    slot.clear();
    for (std::size_t k = 0; k < nk; ++k) {
      if (targets.is_valid(f, static_cast<int>(k))) {
        Target t{out.nodes[k], targets.position(f, static_cast<int>(k)), options.weight};
        if (orient && carried[k].allFinite()) {
          const Eigen::Vector3d a = targets.axis(f, static_cast<int>(k));
          if (a.allFinite() && a.norm() > 0.0) {
            t.direction = a.normalized();
            t.rest_direction = carried[k];
            t.direction_weight = options.orientation_weight_m;
          }
        }
        frame.push_back(t);
        slot.push_back(k);
      }
    }
    SolveResult solved;
    try {
      solved = solver.solve(frame, jaw[fi]);
    } catch (const InputError& e) {
      throw InputError("frame " + std::to_string(f) + ": " + e.what());
    }
    iterations += solved.iterations;
    out.max_iterations = std::max(out.max_iterations, solved.iterations);
    out.frames_not_converged += solved.converged ? 0 : 1;
    // The caller's targets come first in SolveResult::targets, in the order given.
    for (std::size_t t = 0; t < slot.size(); ++t) {
      const TargetResult& tr = solved.targets[t];
      out.residual_m[fi][slot[t]] = tr.residual;
      out.reached[fi][slot[t]] = tr.reached;
      out.unreached_samples += tr.reached ? 0 : 1;
      if (std::isfinite(tr.angle_error_rad)) {
        out.angle_error_rad[fi][slot[t]] = tr.angle_error_rad;
        out.oriented[slot[t]] = true;
      }
    }
    // A coil's axis is fixed on its bone at its first frame with a valid axis.
    for (std::size_t k = 0; orient && k < nk; ++k) {
      const Eigen::Vector3d a = targets.axis(f, static_cast<int>(k));
      if (bone_of[k] >= 0 && !carried[k].allFinite() && a.allFinite() && a.norm() > 0.0) {
        const rig::BoneState& s = solved.pose.bones[static_cast<std::size_t>(bone_of[k])];
        const rig::Bone& bone = armature.bones[static_cast<std::size_t>(bone_of[k])];
        // posed = delta · rest, delta = rotation · rest_rotationᵀ
        carried[k] = (bone.rest_rotation * (s.rotation.conjugate() * a.normalized())).normalized();
        out.angle_error_rad[fi][k] = 0.0;
      }
    }
    rig::Pose pose = std::move(solved.pose);
    pose.jaw = jaw[fi];
    out.animation.frames.push_back(std::move(pose));
    if ((f & 255) == 0) {
      report(progress, "ik", double(f) / double(nf));
    }
  }
  out.mean_iterations = iterations / double(std::max<std::int64_t>(nf, 1));
  report(progress, "ik", 1.0);
  return out;
}

} // namespace artimate::ik
