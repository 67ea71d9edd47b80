#pragma once
/// \file
/// \brief IK over a whole animation: one ik::Solver warm-started frame by frame on the
/// targets of ik/targets.h, giving the rig's animation and every target's residual.

#include "core/progress.h"
#include "core/rigid.h"
#include "core/trajectories.h"
#include "ik/solver.h"
#include "rig/animation.h"
#include "rig/armature.h"

#include <cstdint>
#include <string>
#include <vector>

namespace artimate::ik {

struct AnimationOptions {
  SolveOptions solve;  ///< the solver's limits, damping and tolerances
  double weight = 1.0; ///< weight of every target (> 0)
  /// Orientation targets (ik::Target::direction) for points whose trajectories carry axes
  /// (coils with an orientation: AG500/AG501, NDI Wave): metres per unit direction
  /// difference, ≥ 0; 0 (default) = positions only, as recordings without orientation.
  /// The coil's axis is fixed on its bone at the first frame where the axis is valid: that
  /// frame is solved from positions alone and the axis, taken back to the bone's rest frame,
  /// is the direction the bone carries from the next frame on.
  double orientation_weight_m = 0.0;
};

/// \brief The solved animation and how close each target came.
struct AnimationSolution {
  /// One pose per frame (the jaw's motion included), at the targets' rate, start time
  /// and frame count.
  rig::Animation animation;
  std::vector<std::string> nodes; ///< the targets' nodes (the targets' point order)
  /// residual_m[f][k]: |target − posed node| of node k at frame f, metres; NaN without a
  /// target there. reached[f][k]: within SolveOptions::tolerance.
  std::vector<std::vector<double>> residual_m;
  std::vector<std::vector<bool>> reached;
  std::int64_t unreached_samples = 0;    ///< (frame, target) pairs not reached
  /// angle_error_rad[f][k]: angle between point k's axis and the direction its bone carries
  /// at frame f, radians; NaN where there is no orientation target (filled only with
  /// AnimationOptions::orientation_weight_m > 0).
  std::vector<std::vector<double>> angle_error_rad;
  std::vector<bool> oriented;            ///< per point: it got orientation targets
  std::int64_t frames_not_converged = 0; ///< frames stopped at max_iterations
  double mean_iterations = 0.0;          ///< linear solves per frame
  int max_iterations = 0;
};

/// \brief Solves every frame in order, each starting from the previous solution.
/// \param targets one point per IK node (names = armature nodes), metres, model frame; NaN
///        = no target that frame
/// \param jaw per frame, the jaw's rigid motion relative to rest (one per target frame)
/// \param progress stage "ik", fraction of the frames done
/// \throws InputError for a node the armature lacks, a jaw list of another length, an
///         option out of range (as ik::Solver), naming the frame for per-frame errors;
///         orientation targets asked for when the targets carry no axes, or when every
///         axis of every non-root point is missing (naming the points)
AnimationSolution solve_animation(const rig::Armature& armature, const PointTrajectories& targets,
                                  const std::vector<RigidTransform>& jaw,
                                  const AnimationOptions& options = {},
                                  const ProgressCallback& progress = {});

} // namespace artimate::ik
