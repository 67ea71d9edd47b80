#include "ik/solver.h"

#include "core/error.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace artimate::ik {

namespace {

// λ bounds, metres. Below kMinDamping the damping no longer changes a Gauss–Newton step on a
// tongue-sized chain (JJᵀ ~ 1e-4 m²) but still keeps a rank-deficient JJᵀ factorisable; above
// kMaxDamping the step is a vanishing gradient step, so failing to descend there means the
// pose is stationary.
constexpr double kMinDamping = 1e-7;
constexpr double kMaxDamping = 1e6;
// A step whose largest component is below this (radians / stretch units) changes nothing
// representable on a tongue-sized model.
constexpr double kTinyStep = 1e-15;

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string vec(const Eigen::Vector3d& v) {
  return "(" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + ")";
}

bool is_rotation(const Eigen::Matrix3d& r, double tol) {
  return r.allFinite() && (r.transpose() * r - Eigen::Matrix3d::Identity()).norm() <= tol &&
         r.determinant() > 0.0;
}

Eigen::Quaterniond exp_map(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (!(angle > 0.0)) {
    return Eigen::Quaterniond::Identity();
  }
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, w / angle));
}

std::string node_list(const rig::Armature& a) {
  std::string s = a.root_node;
  for (const rig::Bone& b : a.bones) {
    s += ", " + b.name;
  }
  return s;
}

} // namespace

Solver::Solver(const rig::Armature& armature, const SolveOptions& options)
    : armature_(armature), options_(options) {
  const std::string who = "ik::Solver: ";
  if (armature.bones.empty()) {
    throw InputError(who + "the armature has no bones (root node \"" + armature.root_node +
                     "\"); at least one bone is needed");
  }
  if (!armature.root_position.allFinite()) {
    throw InputError(who + "root node " + armature.root_node + ": position " +
                     vec(armature.root_position) + " is not finite");
  }
  auto check_option = [&](bool ok, const char* name, double value, const char* expected) {
    if (!ok) {
      throw InputError(who + "option " + name + " = " + num(value) + " (expected " + expected +
                       ")");
    }
  };
  const SolveOptions& o = options;
  check_option(std::isfinite(o.min_stretch) && o.min_stretch > 0.0, "min_stretch",
               o.min_stretch, "a finite value > 0");
  check_option(std::isfinite(o.max_stretch) && o.max_stretch >= o.min_stretch, "max_stretch",
               o.max_stretch, "a finite value >= min_stretch");
  check_option(std::isfinite(o.tolerance) && o.tolerance >= 0.0, "tolerance", o.tolerance,
               "metres, finite, >= 0");
  check_option(o.max_iterations >= 0, "max_iterations", o.max_iterations, ">= 0");
  check_option(std::isfinite(o.goal_residual) && o.goal_residual >= 0.0, "goal_residual",
               o.goal_residual, "metres, finite, >= 0");
  check_option(std::isfinite(o.min_relative_improvement) && o.min_relative_improvement >= 0.0,
               "min_relative_improvement", o.min_relative_improvement, "finite, >= 0");
  check_option(std::isfinite(o.initial_damping) && o.initial_damping > 0.0, "initial_damping",
               o.initial_damping, "metres, finite, > 0");
  check_option(std::isfinite(o.max_step_angle) && o.max_step_angle > 0.0, "max_step_angle",
               o.max_step_angle, "radians, finite, > 0");
  check_option(std::isfinite(o.jaw_attach_weight) && o.jaw_attach_weight >= 0.0,
               "jaw_attach_weight", o.jaw_attach_weight, "finite, >= 0");

  const std::size_t n = armature.bones.size();
  parent_.resize(n);
  length_.resize(n);
  rest_axis_.resize(n);
  rest_rotation_.resize(n);
  dof_.assign(n, -1);
  free_chain_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const rig::Bone& b = armature.bones[i];
    const std::string bone = who + "bone " + std::to_string(i) + " (" + b.name + "): ";
    if (b.parent < -1 || b.parent >= static_cast<int>(i)) {
      throw InputError(bone + "parent index " + std::to_string(b.parent) +
                       " is not -1 or the index of an earlier bone");
    }
    if (!b.head.allFinite() || !b.tail.allFinite()) {
      throw InputError(bone + "head " + vec(b.head) + " or tail " + vec(b.tail) +
                       " is not finite");
    }
    if (!(std::isfinite(b.length) && b.length > 0.0)) {
      throw InputError(bone + "length " + num(b.length) + " m is not positive");
    }
    if (!is_rotation(b.rest_rotation, 1e-9)) {
      throw InputError(bone + "rest_rotation is not a finite proper rotation");
    }
    const Eigen::Vector3d attach =
        b.parent < 0 ? armature.root_position : armature.bones[b.parent].tail;
    // The solver places a child's head at its parent's tail; a gap would make the rest
    // pose unreachable by construction.
    if ((attach - b.head).norm() > 1e-9 * std::max(1.0, attach.norm())) {
      throw InputError(bone + "head " + vec(b.head) + " is not at its parent's tail " +
                       vec(attach) + "; bones must be connected");
    }
    parent_[i] = b.parent;
    length_[i] = b.length;
    rest_axis_[i] = b.rest_rotation.col(1);
    rest_rotation_[i] = Eigen::Quaterniond(b.rest_rotation).normalized();
    if (!b.is_fixed) {
      dof_[i] = num_dof_;
      num_dof_ += 4;
    }
    if (b.is_jaw_attached) {
      jaw_nodes_.push_back(static_cast<int>(i));
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (int j = static_cast<int>(i); j >= 0; j = parent_[j]) {
      if (dof_[j] >= 0) {
        free_chain_[i].push_back(j);
      }
    }
  }
  for (Kinematics* k : {&current_, &trial_}) {
    k->delta.resize(n);
    k->head.resize(n);
    k->tail.resize(n);
    k->axis.resize(n);
  }
  reset();
}

void Solver::reset_state() {
  const std::size_t n = armature_.bones.size();
  local_.assign(n, Eigen::Quaterniond::Identity());
  stretch_.assign(n, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    if (dof_[i] >= 0) {
      stretch_[i] = std::clamp(1.0, options_.min_stretch, options_.max_stretch);
    }
  }
}

void Solver::reset() {
  reset_state();
  root_position_ = armature_.root_position;
  root_delta_ = Eigen::Quaterniond::Identity();
  forward(local_, stretch_, current_);
  last_pose_.bones.resize(armature_.bones.size());
  for (std::size_t i = 0; i < armature_.bones.size(); ++i) {
    rig::BoneState& s = last_pose_.bones[i];
    s.head = current_.head[i];
    s.rotation = (current_.delta[i] * rest_rotation_[i]).normalized();
    s.stretch = stretch_[i];
    s.lateral_scale = options_.preserve_volume ? 1.0 / std::sqrt(stretch_[i]) : 1.0;
  }
  last_pose_.jaw = RigidTransform::identity();
}

void Solver::forward(const std::vector<Eigen::Quaterniond>& local,
                     const std::vector<double>& stretch, Kinematics& k) const {
  for (std::size_t i = 0; i < parent_.size(); ++i) {
    const int p = parent_[i];
    const Eigen::Quaterniond& parent_delta = p < 0 ? root_delta_ : k.delta[p];
    k.head[i] = p < 0 ? root_position_ : k.tail[p];
    k.delta[i] = parent_delta * local[i];
    k.axis[i] = k.delta[i] * rest_axis_[i];
    k.tail[i] = k.head[i] + (stretch[i] * length_[i]) * k.axis[i];
  }
}

double Solver::cost(const Kinematics& k) const {
  double c = 0.0;
  for (const Effector& e : effectors_) {
    c += e.sqrt_weight * e.sqrt_weight * (e.target - effector_value(e, k)).squaredNorm();
  }
  return c;
}

void Solver::build_jacobian(const Kinematics& k) {
  const Eigen::Index m = 3 * static_cast<Eigen::Index>(effectors_.size());
  error_.resize(m);
  blocks_.clear();
  block_start_.clear();
  for (std::size_t r = 0; r < effectors_.size(); ++r) {
    const Effector& e = effectors_[r];
    const Eigen::Vector3d p = effector_value(e, k);
    const double w = e.sqrt_weight;
    error_.segment<3>(3 * static_cast<Eigen::Index>(r)) = w * (e.target - p);
    block_start_.push_back(static_cast<int>(blocks_.size()));
    for (int b : free_chain_[e.bone]) {
      // ∂p/∂ω = −[p − head]×, ω about the model axes at the bone's head (carries children);
      // a carried direction turns like a point at unit distance from the head.
      const Eigen::Vector3d d = w * (e.is_direction ? p : Eigen::Vector3d(p - k.head[b]));
      Block blk;
      blk << 0.0, d.z(), -d.y(), 0.0,
             -d.z(), 0.0, d.x(), 0.0,
             d.y(), -d.x(), 0.0, 0.0;
      // Stretching bone b translates its tail and everything beyond it along its axis; it
      // does not turn a direction.
      blk.col(3) = e.is_direction ? Eigen::Vector3d::Zero() : Eigen::Vector3d((w * length_[b]) * k.axis[b]);
      blocks_.push_back(blk);
    }
  }
  // A stretch at a limit that the gradient pushes outward would be clamped back anyway;
  // freezing it lets the other DOF take up the motion within this step.
  stretch_gradient_.assign(parent_.size(), 0.0);
  for (std::size_t r = 0; r < effectors_.size(); ++r) {
    const std::vector<int>& chain = free_chain_[effectors_[r].bone];
    for (std::size_t c = 0; c < chain.size(); ++c) {
      stretch_gradient_[chain[c]] += blocks_[block_start_[r] + c].col(3).dot(
          error_.segment<3>(3 * static_cast<Eigen::Index>(r)));
    }
  }
  for (std::size_t r = 0; r < effectors_.size(); ++r) {
    const std::vector<int>& chain = free_chain_[effectors_[r].bone];
    for (std::size_t c = 0; c < chain.size(); ++c) {
      const int b = chain[c];
      const double g = stretch_gradient_[b];
      if ((stretch_[b] >= options_.max_stretch && g > 0.0) ||
          (stretch_[b] <= options_.min_stretch && g < 0.0)) {
        blocks_[block_start_[r] + c].col(3).setZero();
      }
    }
  }
  // JJᵀ, lower triangle: effectors r and s interact through the bones their chains share,
  // which (chains run from a bone up to the root) are the common tail of the two lists.
  normal_.resize(m, m);
  for (std::size_t r = 0; r < effectors_.size(); ++r) {
    const std::vector<int>& cr = free_chain_[effectors_[r].bone];
    for (std::size_t s = 0; s <= r; ++s) {
      const std::vector<int>& cs = free_chain_[effectors_[s].bone];
      Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
      for (std::size_t i = cr.size(), j = cs.size(); i > 0 && j > 0 && cr[i - 1] == cs[j - 1];
           --i, --j) {
        sum.noalias() += blocks_[block_start_[r] + i - 1] *
                         blocks_[block_start_[s] + j - 1].transpose();
      }
      normal_.block<3, 3>(3 * static_cast<Eigen::Index>(r), 3 * static_cast<Eigen::Index>(s)) =
          sum;
    }
  }
}

bool Solver::damped_step(double lambda) {
  // Cholesky of JJᵀ + λ²I in place (right-looking, so the inner loop runs down a column).
  const Eigen::Index m = normal_.rows();
  factor_ = normal_;
  factor_.diagonal().array() += lambda * lambda;
  for (Eigen::Index k = 0; k < m; ++k) {
    const double d = factor_(k, k);
    if (!(d > 0.0)) {
      return false;
    }
    const double l = std::sqrt(d);
    factor_(k, k) = l;
    for (Eigen::Index i = k + 1; i < m; ++i) {
      factor_(i, k) /= l;
    }
    for (Eigen::Index j = k + 1; j < m; ++j) {
      const double f = factor_(j, k);
      for (Eigen::Index i = j; i < m; ++i) {
        factor_(i, j) -= factor_(i, k) * f;
      }
    }
  }
  rhs_ = error_;
  for (Eigen::Index i = 0; i < m; ++i) { // L y = e
    double v = rhs_[i];
    for (Eigen::Index k = 0; k < i; ++k) {
      v -= factor_(i, k) * rhs_[k];
    }
    rhs_[i] = v / factor_(i, i);
  }
  for (Eigen::Index i = m - 1; i >= 0; --i) { // Lᵀ x = y
    double v = rhs_[i];
    for (Eigen::Index k = i + 1; k < m; ++k) {
      v -= factor_(k, i) * rhs_[k];
    }
    rhs_[i] = v / factor_(i, i);
  }
  // Δθ = Jᵀ (JJᵀ + λ²I)⁻¹ e
  step_.setZero(num_dof_);
  for (std::size_t r = 0; r < effectors_.size(); ++r) {
    const std::vector<int>& chain = free_chain_[effectors_[r].bone];
    const Eigen::Vector3d y = rhs_.segment<3>(3 * static_cast<Eigen::Index>(r));
    for (std::size_t c = 0; c < chain.size(); ++c) {
      step_.segment<4>(dof_[chain[c]]).noalias() += blocks_[block_start_[r] + c].transpose() * y;
    }
  }
  return step_.allFinite();
}

SolveResult Solver::solve(const std::vector<Target>& targets, const RigidTransform& jaw) {
  // --- Validate everything before the warm-start state changes.
  const std::size_t n = armature_.bones.size();
  std::vector<int> bone_of(targets.size());
  std::vector<char> seen(n + 1, 0); // index n: the root node
  for (std::size_t t = 0; t < targets.size(); ++t) {
    const Target& target = targets[t];
    auto where = [&] {
      return "ik::solve: target " + std::to_string(t) + " (node \"" + target.node + "\"): ";
    };
    int bone = -1;
    if (target.node != armature_.root_node) {
      bone = armature_.find_bone(target.node);
      if (bone < 0) {
        throw InputError(where() + "no such node in the armature (nodes: " +
                         node_list(armature_) + ")");
      }
    }
    char& mark = seen[bone < 0 ? n : static_cast<std::size_t>(bone)];
    if (mark) {
      throw InputError(where() + "the node already has a target; at most one per node");
    }
    mark = 1;
    if (!target.position.allFinite()) {
      throw InputError(where() + "position " + vec(target.position) + " is not finite");
    }
    if (!(std::isfinite(target.weight) && target.weight >= 0.0)) {
      throw InputError(where() + "weight " + num(target.weight) + " (expected finite, >= 0)");
    }
    if (!(std::isfinite(target.direction_weight) && target.direction_weight >= 0.0)) {
      throw InputError(where() + "direction weight " + num(target.direction_weight) + " (expected finite, >= 0)");
    }
    if (target.direction_weight > 0.0) {
      for (const Eigen::Vector3d* d : {&target.direction, &target.rest_direction}) {
        if (!d->allFinite() || std::abs(d->norm() - 1.0) > 1e-6) {
          throw InputError(where() + "direction " + vec(*d) + " is not a finite unit vector");
        }
      }
      if (bone < 0) {
        throw InputError(where() + "the root node cannot take an orientation target");
      }
    }
    bone_of[t] = bone;
  }
  if (!is_rotation(jaw.rotation, 1e-6) || !jaw.translation.allFinite() ||
      !(std::abs(jaw.scale - 1.0) <= 1e-9)) {
    throw InputError("ik::solve: the jaw transform is not rigid and finite (scale " +
                     num(jaw.scale) + ", translation " + vec(jaw.translation) +
                     "; expected a proper rotation, scale 1)");
  }

  // --- Frame set-up.
  if (armature_.is_root_jaw_attached) {
    root_position_ = jaw.apply(armature_.root_position);
    root_delta_ = Eigen::Quaterniond(jaw.rotation).normalized();
  } else {
    root_position_ = armature_.root_position;
    root_delta_ = Eigen::Quaterniond::Identity();
  }
  effectors_.clear();
  for (std::size_t t = 0; t < targets.size(); ++t) {
    if (bone_of[t] >= 0 && targets[t].weight > 0.0) {
      effectors_.push_back({bone_of[t], targets[t].position, std::sqrt(targets[t].weight)});
    }
  }
  for (std::size_t t = 0; t < targets.size(); ++t) {
    if (bone_of[t] >= 0 && targets[t].direction_weight > 0.0) {
      effectors_.push_back({bone_of[t], targets[t].direction, targets[t].direction_weight, true,
                            targets[t].rest_direction});
    }
  }
  std::vector<int> implied;
  for (int b : jaw_nodes_) {
    if (!seen[static_cast<std::size_t>(b)]) {
      implied.push_back(b);
      if (options_.jaw_attach_weight > 0.0) {
        effectors_.push_back({b, jaw.apply(armature_.bones[b].tail),
                              std::sqrt(options_.jaw_attach_weight)});
      }
    }
  }

  // --- Levenberg–Marquardt on the damped least-squares step.
  SolveResult result;
  forward(local_, stretch_, current_);
  double c = cost(current_);
  double lambda = options_.initial_damping;
  const double goal2 = options_.goal_residual * options_.goal_residual;
  auto worst = [&](const Kinematics& k) {
    double r2 = 0.0;
    for (const Effector& e : effectors_) {
      r2 = std::max(r2, (e.is_direction ? e.sqrt_weight * e.sqrt_weight : 1.0) *
                            (e.target - effector_value(e, k)).squaredNorm());
    }
    return r2;
  };
  trial_local_ = local_;
  trial_stretch_ = stretch_;
  while (true) {
    if (effectors_.empty() || num_dof_ == 0 || worst(current_) <= goal2) {
      result.converged = true;
      break;
    }
    if (result.iterations >= options_.max_iterations) {
      break;
    }
    build_jacobian(current_);
    bool accepted = false;
    bool stationary = false;
    double improvement = 0.0;
    while (result.iterations < options_.max_iterations) {
      ++result.iterations;
      if (damped_step(lambda)) {
        if (step_.lpNorm<Eigen::Infinity>() < kTinyStep) {
          stationary = true;
          break;
        }
        double largest = 0.0;
        for (std::size_t b = 0; b < n; ++b) {
          if (dof_[b] >= 0) {
            largest = std::max(largest, step_.segment<3>(dof_[b]).norm());
          }
        }
        if (largest > options_.max_step_angle) {
          step_ *= options_.max_step_angle / largest;
        }
        for (std::size_t b = 0; b < n; ++b) {
          if (dof_[b] < 0) {
            continue;
          }
          const int p = parent_[b];
          const Eigen::Quaterniond& parent_delta = p < 0 ? root_delta_ : current_.delta[p];
          // Δ_b = Δ_parent·L_b, so a model-frame increment ω on Δ_b is the increment
          // Δ_parent⁻¹ω on L_b.
          const Eigen::Vector3d w = parent_delta.conjugate() * step_.segment<3>(dof_[b]);
          trial_local_[b] = (exp_map(w) * local_[b]).normalized();
          trial_stretch_[b] = std::clamp(stretch_[b] + step_[dof_[b] + 3], options_.min_stretch,
                                         options_.max_stretch);
        }
        forward(trial_local_, trial_stretch_, trial_);
        const double tc = cost(trial_);
        if (tc < c) {
          improvement = c - tc;
          c = tc;
          std::swap(current_, trial_);
          std::swap(local_, trial_local_);
          std::swap(stretch_, trial_stretch_);
          lambda = std::max(lambda * 0.5, kMinDamping);
          accepted = true;
          break;
        }
      }
      lambda *= 4.0;
      if (lambda > kMaxDamping) {
        stationary = true;
        break;
      }
    }
    if (stationary) {
      result.converged = true;
      break;
    }
    if (!accepted) {
      break; // out of iterations
    }
    if (improvement <= options_.min_relative_improvement * (c + improvement)) {
      result.converged = true;
      break;
    }
  }

  // --- Report.
  result.pose.bones.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    rig::BoneState& s = result.pose.bones[i];
    s.head = current_.head[i];
    s.rotation = (current_.delta[i] * rest_rotation_[i]).normalized();
    s.stretch = stretch_[i];
    s.lateral_scale = options_.preserve_volume ? 1.0 / std::sqrt(stretch_[i]) : 1.0;
  }
  result.pose.jaw = jaw;
  auto report = [&](const std::string& node, const Eigen::Vector3d& target, int bone,
                    bool is_implied) {
    TargetResult r;
    r.node = node;
    r.target = target;
    r.position = bone < 0 ? root_position_ : current_.tail[bone];
    r.residual = (r.target - r.position).norm();
    r.reached = r.residual <= options_.tolerance;
    r.is_jaw_implied = is_implied;
    result.targets.push_back(std::move(r));
  };
  result.targets.reserve(targets.size() + implied.size());
  for (std::size_t t = 0; t < targets.size(); ++t) {
    report(targets[t].node, targets[t].position, bone_of[t], false);
    if (targets[t].direction_weight > 0.0) {
      const Eigen::Vector3d carried = current_.delta[bone_of[t]] * targets[t].rest_direction;
      result.targets.back().angle_error_rad =
          std::atan2(carried.cross(targets[t].direction).norm(), carried.dot(targets[t].direction));
    }
  }
  for (int b : implied) {
    report(armature_.bones[b].name, jaw.apply(armature_.bones[b].tail), b, true);
  }
  double sum2 = 0.0;
  for (const TargetResult& r : result.targets) {
    sum2 += r.residual * r.residual;
    result.max_residual = std::max(result.max_residual, r.residual);
  }
  result.rms_residual =
      result.targets.empty() ? 0.0 : std::sqrt(sum2 / double(result.targets.size()));
  last_pose_ = result.pose;
  return result;
}

SolveResult solve(const rig::Armature& armature, const std::vector<Target>& targets,
                  const RigidTransform& jaw, const SolveOptions& options) {
  Solver solver(armature, options);
  return solver.solve(targets, jaw);
}

} // namespace artimate::ik
