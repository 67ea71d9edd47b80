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
        frame.push_back({out.nodes[k], targets.position(f, static_cast<int>(k)), options.weight});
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
