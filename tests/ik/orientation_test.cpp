// Orientation targets (ik::Target::direction) in the solver and over an animation: a coil's
// axis fixes the roll about its bone that positions leave free.
#include "core/error.h"
#include "ik/animation.h"
#include "ik/solver.h"
#include "rig/animation.h"
#include "rig/armature.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace artimate;
using namespace artimate::ik;

namespace {

// Root R at the origin, A 20 mm along x, B 15 mm further along x and 5 mm up.
rig::Armature chain() {
  return rig::build_armature(rig::parse_armature_dot("digraph { R [fixed=true]; R -> A; A -> B; }", "chain.dot"),
                             {{"R", {0, 0, 0}}, {"A", {0.020, 0, 0}}, {"B", {0.035, 0, 0.005}}});
}

Eigen::Quaterniond aa(double angle, const Eigen::Vector3d& axis) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis.normalized()));
}

/// The pose with world rotation deltas (posed = delta · rest) and stretches per bone.
std::vector<rig::BoneState> pose_of(const rig::Armature& arm, const std::vector<Eigen::Quaterniond>& delta,
                                    const std::vector<double>& stretch) {
  std::vector<rig::BoneState> s(arm.bones.size());
  for (std::size_t i = 0; i < arm.bones.size(); ++i) {
    const rig::Bone& b = arm.bones[i];
    s[i].head = b.parent < 0 ? arm.root_position : rig::posed_tail(arm.bones[b.parent], s[b.parent]);
    s[i].rotation = delta[i] * Eigen::Quaterniond(b.rest_rotation);
    s[i].stretch = stretch[i];
    s[i].lateral_scale = 1.0 / std::sqrt(stretch[i]);
  }
  return s;
}

/// Angle between two bone frames, radians.
double frame_angle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return Eigen::AngleAxisd(a.conjugate() * b).angle();
}

TEST(IkOrientation, direction_targets_fix_the_roll_positions_leave_free) {
  const rig::Armature arm = chain();
  // Each bone rolls about its own axis as well as turning: positions cannot see the roll.
  std::vector<Eigen::Quaterniond> d(2);
  for (std::size_t i = 0; i < 2; ++i) {
    const Eigen::Vector3d axis = arm.bones[i].rest_rotation * Eigen::Vector3d::UnitY();
    d[i] = aa(0.5 - 0.3 * double(i), {0.2, 0.4, 1.0}) * aa(0.6, axis);
  }
  const std::vector<double> s{1.2, 0.9};
  const std::vector<rig::BoneState> truth = pose_of(arm, d, s);
  // A coil glued across each bone: its axis is the bone's local z.
  std::vector<Target> targets;
  for (std::size_t i = 0; i < 2; ++i) {
    Target t{arm.bones[i].name, rig::posed_tail(arm.bones[i], truth[i])};
    t.rest_direction = arm.bones[i].rest_rotation * Eigen::Vector3d::UnitZ();
    t.direction = (d[i] * t.rest_direction).normalized();
    t.direction_weight = 0.01;  // a unit direction error weighs like 10 mm
    targets.push_back(t);
  }
  const SolveResult with = solve(arm, targets);
  ASSERT_EQ(with.targets.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_LT(with.targets[i].residual, 1e-7) << i;
    EXPECT_LT(with.targets[i].angle_error_rad, 1e-5) << i;
    EXPECT_LT(frame_angle(with.pose.bones[i].rotation, truth[i].rotation), 1e-5) << i;
    EXPECT_NEAR(with.pose.bones[i].stretch, s[i], 1e-6) << i;
  }
  // Positions alone reach the tails but not the roll, and report no angle.
  std::vector<Target> positions = targets;
  for (Target& t : positions) {
    t.direction_weight = 0.0;
  }
  const SolveResult without = solve(arm, positions);
  EXPECT_LT(without.targets[1].residual, 1e-7);
  EXPECT_TRUE(std::isnan(without.targets[1].angle_error_rad));
  EXPECT_GT(frame_angle(without.pose.bones[1].rotation, truth[1].rotation), 0.1);
}

TEST(IkOrientation, a_conflicting_direction_trades_off_by_its_weight) {
  // A fixed: B turns about (0.02, 0, 0) and cannot both point up and reach its rest tail.
  const rig::Armature arm = rig::build_armature(
      rig::parse_armature_dot("digraph { R [fixed=true]; A [fixed=true]; R -> A; A -> B; }", "chain.dot"),
      {{"R", {0, 0, 0}}, {"A", {0.020, 0, 0}}, {"B", {0.035, 0, 0.005}}});
  Target t{"B", rig::posed_tail(arm.bones[1], rig::rest_state(arm.bones[1]))};
  t.rest_direction = arm.bones[1].rest_rotation * Eigen::Vector3d::UnitY();  // along the bone
  t.direction = Eigen::Vector3d(0, 0, 1);                                   // pointing up
  double previous = 0.0;
  for (const double w : {1e-4, 1e-2, 1.0}) {
    t.direction_weight = w;
    const SolveResult r = solve(arm, {t});
    // A heavier direction turns the bone further up, at the cost of the position.
    EXPECT_GE(r.targets[0].residual, previous - 1e-12) << w;
    previous = r.targets[0].residual;
  }
  EXPECT_GT(previous, 1e-3);
}

TEST(IkOrientation, rejects_bad_directions) {
  const rig::Armature arm = chain();
  Target t{"B", Eigen::Vector3d(0.035, 0, 0.005)};
  t.direction_weight = 0.01;
  t.direction = Eigen::Vector3d(0, 0, 2);  // not a unit vector
  t.rest_direction = Eigen::Vector3d(0, 0, 1);
  EXPECT_THROW(solve(arm, {t}), InputError);
  t.direction = Eigen::Vector3d(0, 0, 1);
  t.direction_weight = -1.0;
  EXPECT_THROW(solve(arm, {t}), InputError);
  Target root{"R", Eigen::Vector3d::Zero()};
  root.direction = root.rest_direction = Eigen::Vector3d(0, 0, 1);
  root.direction_weight = 0.01;
  try {
    solve(arm, {root});
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("root node cannot take an orientation"), std::string::npos) << e.what();
  }
}

TEST(IkOrientation, animation_fixes_each_axis_on_its_bone_at_its_first_valid_frame) {
  const rig::Armature arm = chain();
  const int nf = 12;
  PointTrajectories targets({"A", "B"}, nf, 100.0, 0.0, /*with_axes=*/true);
  std::vector<rig::BoneState> first;
  for (int f = 0; f < nf; ++f) {
    std::vector<Eigen::Quaterniond> d(2);
    for (std::size_t i = 0; i < 2; ++i) {
      const Eigen::Vector3d axis = arm.bones[i].rest_rotation * Eigen::Vector3d::UnitY();
      d[i] = aa(0.04 * f, {0.2, 0.4, 1.0}) * aa(0.05 * f * (1.0 + double(i)), axis);
    }
    const std::vector<rig::BoneState> s = pose_of(arm, d, {1.0, 1.0});
    for (int i = 0; i < 2; ++i) {
      targets.position(f, i) = rig::posed_tail(arm.bones[static_cast<std::size_t>(i)], s[static_cast<std::size_t>(i)]);
      // Coil axis: the bone's local z; frame 0 is at rest (d = identity), so the axis is
      // fixed on the bone exactly.
      targets.axis(f, i) = d[static_cast<std::size_t>(i)] *
                           (arm.bones[static_cast<std::size_t>(i)].rest_rotation * Eigen::Vector3d::UnitZ());
    }
  }
  AnimationOptions o;
  o.orientation_weight_m = 0.01;
  const std::vector<RigidTransform> jaw(nf, RigidTransform::identity());
  const AnimationSolution a = solve_animation(arm, targets, jaw, o);
  EXPECT_TRUE(a.oriented[0]);
  EXPECT_TRUE(a.oriented[1]);
  for (int f = 1; f < nf; ++f) {
    for (int k = 0; k < 2; ++k) {
      EXPECT_LT(a.angle_error_rad[static_cast<std::size_t>(f)][static_cast<std::size_t>(k)], 1e-4) << f << " " << k;
    }
  }
  // Positions only: the roll drifts (no angle is reported), the tails are still reached.
  const AnimationSolution p = solve_animation(arm, targets, jaw, {});
  EXPECT_FALSE(p.oriented[1]);
  EXPECT_TRUE(std::isnan(p.angle_error_rad[5][1]));
  // Orientation targets without any axis: one clear error naming the coils.
  PointTrajectories bare({"A", "B"}, nf, 100.0);
  for (int f = 0; f < nf; ++f) {
    bare.position(f, 0) = targets.position(f, 0);
    bare.position(f, 1) = targets.position(f, 1);
  }
  try {
    solve_animation(arm, bare, jaw, o);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no coil orientations (coils A, B)"), std::string::npos) << e.what();
  }
  PointTrajectories missing({"A", "B"}, nf, 100.0, 0.0, true);  // axes all NaN
  for (int f = 0; f < nf; ++f) {
    missing.position(f, 0) = targets.position(f, 0);
    missing.position(f, 1) = targets.position(f, 1);
  }
  EXPECT_THROW(solve_animation(arm, missing, jaw, o), InputError);
}

} // namespace
