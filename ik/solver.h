#pragma once
/// \file
/// \brief Multi-target inverse kinematics over a tongue armature: damped least squares
/// (Levenberg–Marquardt) with stretchable, volume-preserving bones and warm start.
///
/// **Degrees of freedom.** Every bone that is not fixed (`rig::Bone::is_fixed`) rotates about
/// its head (3 DOF) and stretches along its axis (1 DOF, `stretch` in
/// [min_stretch, max_stretch]); its other two axes are scaled by 1/sqrt(stretch) so that it
/// keeps its volume (Blender's Stretch To, "volume XZ"), or by 1 when volume preservation is
/// off. Bones are connected: a child's head sits at its parent's posed tail, and a child is
/// carried by its parent's rotation (not by its scale). A fixed bone has no DOF of its own:
/// it keeps its rest orientation relative to its parent and its rest length, so a fixed
/// chain leaving the root does not move. The root node never translates, except that when
/// it is jaw-attached (`rig::Armature::is_root_jaw_attached`) its position and the rest
/// frame of every bone leaving it move with the jaw's rigid motion of the frame.
///
/// **Targets.** A target names a node (= the bone ending there; its tail is the end
/// effector) and a position. A target on the root node cannot be influenced (the root is
/// fixed); it is reported but not solved for. A non-root node with `attach=jaw` that gets no
/// target from the caller receives the implied target jaw·seed, so it follows the jaw. A
/// target may also carry an orientation (Target::direction): three more residual rows, the
/// weighted difference between the target direction and a direction the bone carries, whose
/// Jacobian is that of a point at unit distance from the bone's head (rotation columns only;
/// stretch does not turn a bone).
///
/// **Method.** Δθ = Jᵀ(JJᵀ + λ²I)⁻¹e, e the weighted target − effector residuals, J analytic:
/// rotation columns ω × (p − head) with ω along the model axes, stretch columns rest length ·
/// bone axis; JJᵀ is assembled block-wise from the bones two effectors share. λ adapts as in
/// Levenberg–Marquardt (halved after a step that lowers the cost, quadrupled and the step
/// retried after one that does not); a stretch at a limit whose gradient points outward is
/// frozen for that step, and stretches are clamped to the limits. Iteration stops when every
/// solved target is within goal_residual, a step lowers the cost by a relative amount below
/// min_relative_improvement, no descending step exists (λ saturates), or max_iterations.
/// \cite Buss 2004, "Introduction to inverse kinematics with Jacobian transpose, pseudoinverse
/// and damped least squares methods"; Steiner et al. 2012 (the Artimate paper) for the rig.

#include "core/rigid.h"
#include "rig/animation.h"
#include "rig/armature.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <limits>
#include <string>
#include <vector>

namespace artimate::ik {

/// \brief Where one node should be: the tail of the bone named `node` (or the root node).
struct Target {
  std::string node;                                   ///< node name = bone name, e.g. "TTipC"
  Eigen::Vector3d position = Eigen::Vector3d::Zero(); ///< metres, model frame
  double weight = 1.0; ///< ≥ 0; relative importance (0: reported, not solved for)
  /// Optional orientation target (a coil's axis, AG500/AG501 or NDI Wave): with
  /// direction_weight > 0 the bone ending at `node` is also turned so that `rest_direction`
  /// — a direction carried by the bone, given as it points with the bone at rest (model
  /// frame, unit) — points along `direction` (model frame, unit). The residual is the
  /// difference of the two unit vectors times direction_weight (metres per unit: a
  /// direction error of θ radians counts like a position error of about θ·weight).
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();
  Eigen::Vector3d rest_direction = Eigen::Vector3d::Zero();
  double direction_weight = 0.0; ///< metres, ≥ 0; 0: no orientation target
};

struct SolveOptions {
  double min_stretch = 0.5;     ///< lower limit of every bone's stretch (posed/rest length), > 0
  double max_stretch = 2.0;     ///< upper limit of every bone's stretch, ≥ min_stretch
  bool preserve_volume = true;  ///< lateral_scale = 1/sqrt(stretch); false: lateral_scale = 1
  double tolerance = 1e-5;      ///< metres; a target is reached when its residual ≤ this
  int max_iterations = 100;     ///< cap on linear solves (accepted + rejected LM steps) per frame
  double goal_residual = 1e-9;  ///< metres; stop once every solved target is this close
  double min_relative_improvement = 1e-12; ///< stop when a step lowers the cost by less
  double initial_damping = 1e-3; ///< metres; λ at the start of each frame, > 0
  double max_step_angle = 0.5;  ///< radians; larger rotation increments are scaled down
  double jaw_attach_weight = 1.0; ///< weight of the implied jaw·seed target of attach=jaw nodes
};

/// \brief How close one target came.
struct TargetResult {
  std::string node;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();   ///< metres, model frame
  Eigen::Vector3d position = Eigen::Vector3d::Zero(); ///< the posed node, metres, model frame
  double residual = 0.0;  ///< |target − position|, metres (unweighted)
  bool reached = false;   ///< residual ≤ SolveOptions::tolerance
  bool is_jaw_implied = false; ///< the implied target of an attach=jaw node, not the caller's
  /// Angle between the target direction and the bone's carried direction, radians; NaN
  /// without an orientation target.
  double angle_error_rad = std::numeric_limits<double>::quiet_NaN();
};

/// \brief One frame's solution. An unreachable target is a result: the best pose found and
/// the residuals, never an exception.
struct SolveResult {
  rig::Pose pose;                   ///< per bone state (Armature::bones order) and the jaw
  std::vector<TargetResult> targets; ///< the caller's targets in their order, then implied ones
  int iterations = 0;               ///< linear solves used (0 when the start already fits)
  bool converged = false;           ///< stopped at a (local) optimum, not at max_iterations
  double rms_residual = 0.0;        ///< over all reported targets, metres
  double max_residual = 0.0;        ///< metres
};

/// \brief IK solver for one armature, reused across frames: it precomputes the chain
/// structure and warm-starts each frame from the previous frame's solution (the pose
/// relative to the jaw, so the tongue starts where the jaw carries it).
class Solver {
public:
  /// \throws InputError when the armature has no bones, a bone's parent index is not that of
  ///         an earlier bone, a bone position or rest rotation is not finite, a bone length is
  ///         not positive, or an option is out of range (each message names the value).
  explicit Solver(const rig::Armature& armature, const SolveOptions& options = {});

  /// \brief Solves one frame, starting from the previous solution (rest for the first).
  /// \param targets at most one per node; nodes must exist in the armature
  /// \param jaw the jaw's rigid motion of this frame relative to rest, model frame
  /// \throws InputError for an unknown node, two targets on one node, a non-finite position,
  ///         a negative or non-finite weight, or a non-finite or non-rigid jaw transform; the
  ///         solver's warm-start state is then unchanged.
  SolveResult solve(const std::vector<Target>& targets,
                    const RigidTransform& jaw = RigidTransform::identity());

  /// Forgets the warm start: the next frame starts from the rest pose.
  void reset();
  /// The pose the next solve starts from (rest pose after construction or reset()).
  const rig::Pose& last_pose() const { return last_pose_; }
  const rig::Armature& armature() const { return armature_; }
  const SolveOptions& options() const { return options_; }

private:
  struct Effector {
    int bone = -1;               ///< bone whose tail is the end effector (-1: root node)
    Eigen::Vector3d target;      ///< position, or direction for a direction effector
    double sqrt_weight = 1.0;
    bool is_direction = false;   ///< the bone's carried direction instead of its tail
    Eigen::Vector3d rest_direction = Eigen::Vector3d::Zero();
  };
  /// Posed frames of every bone for one state.
  struct Kinematics {
    std::vector<Eigen::Quaterniond> delta; ///< posed rotation · rest rotationᵀ, per bone
    std::vector<Eigen::Vector3d> head, tail, axis; ///< metres / unit y axis, model frame
  };
  /// What an effector measures: the bone's tail, or its carried direction.
  Eigen::Vector3d effector_value(const Effector& e, const Kinematics& k) const {
    return e.is_direction ? Eigen::Vector3d(k.delta[e.bone] * e.rest_direction) : k.tail[e.bone];
  }
  void forward(const std::vector<Eigen::Quaterniond>& local, const std::vector<double>& stretch,
               Kinematics& k) const;
  double cost(const Kinematics& k) const;
  void build_jacobian(const Kinematics& k);
  bool damped_step(double lambda);
  void reset_state();

  rig::Armature armature_;
  SolveOptions options_;
  // Chain structure.
  std::vector<int> parent_;
  std::vector<double> length_;
  std::vector<Eigen::Vector3d> rest_axis_;     ///< rest y axis, model frame
  std::vector<Eigen::Quaterniond> rest_rotation_;
  std::vector<int> dof_;                       ///< first column of a bone's 4 DOF, -1 if fixed
  std::vector<std::vector<int>> free_chain_;   ///< per bone: itself and its ancestors with DOF
  std::vector<int> jaw_nodes_;                 ///< non-root attach=jaw bones
  int num_dof_ = 0;
  // Warm-start state: rotation relative to the parent's frame, and stretch.
  std::vector<Eigen::Quaterniond> local_;
  std::vector<double> stretch_;
  rig::Pose last_pose_;
  // Per-frame work space (kept to avoid reallocation).
  Eigen::Vector3d root_position_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond root_delta_ = Eigen::Quaterniond::Identity();
  Kinematics current_, trial_;
  std::vector<Effector> effectors_;
  std::vector<Eigen::Quaterniond> trial_local_;
  std::vector<double> trial_stretch_;
  using Block = Eigen::Matrix<double, 3, 4>; ///< ∂tail/∂(ω, stretch) of one effector, one bone
  std::vector<Block> blocks_;        ///< per effector, one per bone of its free chain
  std::vector<int> block_start_;     ///< per effector, index of its first block
  std::vector<double> stretch_gradient_;
  Eigen::MatrixXd normal_, factor_;  ///< JJᵀ (lower triangle) and the damped Cholesky factor
  Eigen::VectorXd error_, rhs_, step_;
};

/// \brief One-off solve from the rest pose (no warm start); see Solver.
/// \throws InputError as Solver's constructor and Solver::solve.
SolveResult solve(const rig::Armature& armature, const std::vector<Target>& targets,
                  const RigidTransform& jaw = RigidTransform::identity(),
                  const SolveOptions& options = {});

} // namespace artimate::ik
