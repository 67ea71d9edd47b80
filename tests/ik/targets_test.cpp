#include "core/error.h"
#include "ik/solver.h"
#include "ik/targets.h"
#include "rig/armature.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

using namespace artimate;
using namespace artimate::ik;
using artimate::PointTrajectories;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<mesh::Landmark> seeds() {
  return {{"TRoot", {-0.070, 0, -0.035}},    {"TBackC", {-0.050, 0, -0.012}},
          {"TMidC", {-0.035, 0, -0.010}},    {"TTipC", {-0.010, 0, -0.014}},
          {"TMidL", {-0.035, 0.012, -0.012}}, {"TMidR", {-0.035, -0.012, -0.012}},
          {"TBladeL", {-0.022, 0.010, -0.014}}, {"TBladeR", {-0.022, -0.010, -0.014}},
          {"Jaw", {-0.002, 0, -0.016}}};
}

Eigen::Vector3d seed(const std::string& name) {
  for (const auto& s : seeds()) {
    if (s.name == name) {
      return s.position;
    }
  }
  ADD_FAILURE() << name;
  return {};
}

// NaN-aware equality, for "the input is unchanged" checks.
bool same(const std::vector<std::vector<Eigen::Vector3d>>& a,
          const std::vector<std::vector<Eigen::Vector3d>>& b) {
  if (a.size() != b.size()) {
    return false;
  }
  for (std::size_t f = 0; f < a.size(); ++f) {
    if (a[f].size() != b[f].size()) {
      return false;
    }
    for (std::size_t c = 0; c < a[f].size(); ++c) {
      for (int k = 0; k < 3; ++k) {
        const double x = a[f][c][k], y = b[f][c][k];
        if (!(x == y || (std::isnan(x) && std::isnan(y)))) {
          return false;
        }
      }
    }
  }
  return true;
}

// Coil trajectories as the tests write them: nodes, and positions/orientations per frame.
struct CoilTrajectories {
  std::vector<std::string> nodes;
  std::vector<std::vector<Eigen::Vector3d>> positions;
  std::vector<std::vector<Eigen::Vector3d>> orientations;
};

PointTrajectories to_points(const CoilTrajectories& c) {
  PointTrajectories t(c.nodes, static_cast<std::int64_t>(c.positions.size()), 100.0, 0.0,
                      !c.orientations.empty());
  for (std::size_t f = 0; f < c.positions.size(); ++f) {
    for (std::size_t k = 0; k < c.nodes.size(); ++k) {
      t.position(static_cast<std::int64_t>(f), static_cast<int>(k)) = c.positions[f][k];
      if (!c.orientations.empty()) {
        t.axis(static_cast<std::int64_t>(f), static_cast<int>(k)) = c.orientations[f][k];
      }
    }
  }
  return t;
}

// The frame's targets that are present, in point order (as the IK sees them).
std::vector<Target> frame(const CoilTargets& t, std::size_t f) {
  std::vector<Target> out;
  for (int k = 0; k < t.targets.num_points(); ++k) {
    if (t.targets.is_valid(static_cast<std::int64_t>(f), k)) {
      out.push_back({t.targets.names()[static_cast<std::size_t>(k)],
                     t.targets.position(static_cast<std::int64_t>(f), k), t.weight});
    }
  }
  return out;
}

const Target* find(const std::vector<Target>& frame, const std::string& node) {
  for (const Target& t : frame) {
    if (t.node == node) {
      return &t;
    }
  }
  return nullptr;
}

} // namespace

TEST(TargetsTest, coil_displacement_moves_the_seed) {
  CoilTrajectories coils;
  coils.nodes = {"TTipC", "TMidC"};
  // Coils in the device frame, 100 mm away from the model; only displacements matter.
  const Eigen::Vector3d a0(0.1, 0.2, 0.3), b0(0.12, 0.2, 0.31);
  const Eigen::Vector3d da(0.001, -0.002, 0.003), db(-0.004, 0.0, 0.0005);
  coils.positions = {{a0, b0}, {a0 + da, b0 + db}, {a0 + 2 * da, b0}};
  const CoilTargets t = targets_from_coils(to_points(coils), seeds());
  ASSERT_EQ(static_cast<std::size_t>(t.targets.num_frames()), 3u);
  EXPECT_FALSE(t.has_jaw);
  EXPECT_FALSE(t.layout_fit.has_value());
  EXPECT_EQ(t.reference_rotation, Eigen::Matrix3d::Identity());
  ASSERT_EQ(frame(t, 1).size(), 2u);
  EXPECT_EQ(frame(t, 1)[0].node, "TTipC");
  EXPECT_LT((frame(t, 0)[0].position - seed("TTipC")).norm(), 1e-15);
  EXPECT_LT((frame(t, 1)[0].position - (seed("TTipC") + da)).norm(), 1e-15);
  EXPECT_LT((frame(t, 1)[1].position - (seed("TMidC") + db)).norm(), 1e-15);
  EXPECT_LT((frame(t, 2)[0].position - (seed("TTipC") + 2 * da)).norm(), 1e-15);
  EXPECT_EQ(frame(t, 2)[1].weight, 1.0);
  EXPECT_EQ(t.missing_samples, 0);
  EXPECT_EQ(t.jaw[1].translation, Eigen::Vector3d::Zero());
}

TEST(TargetsTest, reference_is_mean_of_first_valid_samples) {
  CoilTrajectories coils;
  coils.nodes = {"TTipC"};
  const Eigen::Vector3d nan(kNaN, 0, 0);
  coils.positions = {{nan}, {Eigen::Vector3d(0.001, 0, 0)}, {nan},
                     {Eigen::Vector3d(0.003, 0, 0)}, {Eigen::Vector3d(0.005, 0, 0)},
                     {Eigen::Vector3d(0.100, 0, 0)}};
  TargetOptions o;
  o.reference_frames = 3; // samples of frames 1, 3, 4: mean x = 3 mm
  const CoilTargets t = targets_from_coils(to_points(coils), seeds(), o);
  EXPECT_NEAR(t.reference[0].x(), 0.003, 1e-15);
  ASSERT_EQ(frame(t, 5).size(), 1u);
  EXPECT_NEAR(frame(t, 5)[0].position.x(), seed("TTipC").x() + 0.097, 1e-15);
  // Default: the first valid sample (frame 1, since frame 0 is missing).
  const CoilTargets d = targets_from_coils(to_points(coils), seeds());
  EXPECT_NEAR(d.reference[0].x(), 0.001, 1e-15);
  o.reference_frames = 1;
  o.reference_frame = 3;
  EXPECT_NEAR(targets_from_coils(to_points(coils), seeds(), o).reference[0].x(), 0.003, 1e-15);
}

TEST(TargetsTest, layout_fit_carries_displacements_into_model_frame) {
  // The device frame is the model frame rotated by R and shifted by t: coil = R·model + t.
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(0.6, Eigen::Vector3d(0.2, -1.0, 0.4).normalized()).toRotationMatrix();
  const Eigen::Vector3d shift(0.3, -0.1, 0.05);
  CoilTrajectories coils;
  coils.nodes = {"TRoot", "TBackC", "TTipC", "TMidL", "TMidR"};
  std::vector<Eigen::Vector3d> rest;
  for (const auto& n : coils.nodes) {
    rest.push_back(r * seed(n) + shift);
  }
  const Eigen::Vector3d move_model(0.002, 0.001, -0.003); // the tip moves, in the model frame
  std::vector<Eigen::Vector3d> moved = rest;
  moved[2] += r * move_model;
  coils.positions = {rest, moved};
  TargetOptions o;
  o.fit_layout = true;
  const CoilTargets t = targets_from_coils(to_points(coils), seeds(), o);
  ASSERT_TRUE(t.layout_fit.has_value());
  EXPECT_LT(t.layout_fit->rms, 1e-12);
  EXPECT_LT(t.layout_fit->max, 1e-12);
  ASSERT_EQ(t.layout_fit->residuals.size(), 5u);
  for (double res : t.layout_fit->residuals) {
    EXPECT_LT(res, 1e-12);
  }
  EXPECT_LT((t.reference_rotation - r.transpose()).norm(), 1e-12);
  EXPECT_LT((find(frame(t, 1), "TTipC")->position - (seed("TTipC") + move_model)).norm(), 1e-12);
  EXPECT_LT((find(frame(t, 1), "TMidL")->position - seed("TMidL")).norm(), 1e-12);
  // Without the fit, the displacement stays in device axes.
  const CoilTargets raw = targets_from_coils(to_points(coils), seeds());
  EXPECT_LT((find(frame(raw, 1), "TTipC")->position - (seed("TTipC") + r * move_model)).norm(),
            1e-12);

  // A layout that is not rigidly the seeds: moving one of five coils by 2 mm leaves a
  // non-zero rms, and the least-squares fit spreads the error (largest residual < 2 mm).
  CoilTrajectories bent = coils;
  bent.positions[0][4] += Eigen::Vector3d(0.0, 0.0, 0.002);
  const CoilTargets b = targets_from_coils(to_points(bent), seeds(), o);
  EXPECT_GT(b.layout_fit->rms, 1e-4);
  EXPECT_LT(b.layout_fit->max, 0.002);
}

TEST(TargetsTest, missing_samples_give_no_target_and_are_counted) {
  CoilTrajectories coils;
  coils.nodes = {"TTipC", "TMidC", "TBackC"};
  const Eigen::Vector3d p(0.01, 0.02, 0.03), nan(0, kNaN, 0);
  coils.positions = {{p, p, nan}, {nan, p, nan}, {nan, nan, nan}, {p, p, nan}};
  const CoilTargets t = targets_from_coils(to_points(coils), seeds());
  EXPECT_EQ(frame(t, 0).size(), 2u);
  EXPECT_EQ(frame(t, 1).size(), 1u);
  EXPECT_EQ(frame(t, 1)[0].node, "TMidC");
  EXPECT_TRUE(frame(t, 2).empty());
  EXPECT_EQ(frame(t, 3).size(), 2u);
  EXPECT_EQ(t.missing_per_coil, (std::vector<std::int64_t>{2, 1, 4}));
  EXPECT_EQ(t.missing_samples, 7);
  EXPECT_FALSE(t.reference[2].allFinite()); // never valid: no reference
}

TEST(TargetsTest, jaw_coil_translates_the_jaw) {
  CoilTrajectories coils;
  coils.nodes = {"TTipC", "Jaw"};
  const Eigen::Vector3d tip(0.0, 0.0, 0.0), jaw(0.01, 0.0, -0.02), d(0.0005, 0.0, -0.004);
  coils.positions = {{tip, jaw}, {tip, jaw + d}, {tip, Eigen::Vector3d::Constant(kNaN)},
                     {tip, jaw + 2 * d}};
  TargetOptions o;
  o.jaw_node = "Jaw";
  const CoilTargets t = targets_from_coils(to_points(coils), seeds(), o);
  EXPECT_TRUE(t.has_jaw);
  ASSERT_EQ(t.jaw.size(), 4u);
  EXPECT_EQ(frame(t, 1).size(), 1u); // the jaw coil is not an IK target
  EXPECT_EQ(t.jaw[0].rotation, Eigen::Matrix3d::Identity());
  EXPECT_LT((t.jaw[1].translation - d).norm(), 1e-15);
  EXPECT_EQ(t.jaw[1].rotation, Eigen::Matrix3d::Identity());
  EXPECT_LT((t.jaw[2].translation - d).norm(), 1e-15); // held from frame 1
  EXPECT_LT((t.jaw[3].translation - 2 * d).norm(), 1e-15);
  EXPECT_EQ(t.jaw_missing_frames, 1);
  EXPECT_EQ(t.missing_per_coil[1], 1);
}

TEST(TargetsTest, jaw_hinge_from_coil_orientation) {
  const double angle = 0.2; // jaw opening about the model's y axis
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d hinge_point(-0.09, 0.0, 0.0); // condyles
  auto jaw_motion = [&](const Eigen::Vector3d& p) { return rot * (p - hinge_point) + hinge_point; };
  CoilTrajectories coils;
  coils.nodes = {"Jaw", "TTipC"};
  const Eigen::Vector3d jaw0 = seed("Jaw");
  const Eigen::Vector3d axis0 = Eigen::Vector3d(1.0, 0.3, 0.2).normalized();
  coils.positions = {{jaw0, Eigen::Vector3d::Zero()}, {jaw_motion(jaw0), Eigen::Vector3d::Zero()}};
  coils.orientations = {{axis0, Eigen::Vector3d::Constant(kNaN)},
                        {rot * axis0, Eigen::Vector3d::Constant(kNaN)}};
  TargetOptions o;
  o.jaw_node = "Jaw";
  o.jaw_model = JawModel::hinge;
  const CoilTargets t = targets_from_coils(to_points(coils), seeds(), o);
  EXPECT_LT((t.jaw[1].rotation - rot).norm(), 1e-12);
  // The whole mandible moves as the hinge rotation would move it.
  for (const Eigen::Vector3d& p : {jaw0, Eigen::Vector3d(-0.05, 0.03, -0.03)}) {
    EXPECT_LT((t.jaw[1].apply(p) - jaw_motion(p)).norm(), 1e-12);
  }
  EXPECT_LT((t.jaw[0].rotation - Eigen::Matrix3d::Identity()).norm(), 1e-15);
  // No orientations: InputError.
  CoilTrajectories no_orientation = coils;
  no_orientation.orientations.clear();
  EXPECT_THROW(targets_from_coils(to_points(no_orientation), seeds(), o), InputError);
  // Coil axis along the hinge: the angle is unobservable.
  CoilTrajectories parallel = coils;
  parallel.orientations[0][0] = parallel.orientations[1][0] = Eigen::Vector3d::UnitY();
  EXPECT_THROW(targets_from_coils(to_points(parallel), seeds(), o), InputError);
}

TEST(TargetsTest, coil_targets_drive_the_solver) {
  // Coils in a rotated device frame follow a known articulation of the default rig; with the
  // layout fit, the targets are the posed tails and IK reaches them.
  const char* dot = R"(digraph { TRoot [fixed=true, attach=jaw];
    TRoot -> TBackC; TBackC -> TMidL; TMidL -> TBladeL; TBackC -> TMidR; TMidR -> TBladeR;
    TBackC -> TMidC; TMidC -> TTipC; })";
  const rig::Armature arm = rig::build_armature(rig::parse_armature_dot(dot, "d.dot"), seeds());
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d shift(0.05, 0.0, 0.1);
  CoilTrajectories coils;
  coils.nodes.push_back("TRoot");
  for (const auto& b : arm.bones) {
    coils.nodes.push_back(b.name);
  }
  std::vector<std::vector<Eigen::Vector3d>> truth;
  for (int f = 0; f < 20; ++f) {
    std::vector<rig::BoneState> s(arm.bones.size());
    std::vector<Eigen::Vector3d> frame{arm.root_position};
    for (std::size_t i = 0; i < arm.bones.size(); ++i) {
      const rig::Bone& b = arm.bones[i];
      s[i].head = b.parent < 0 ? arm.root_position : rig::posed_tail(arm.bones[b.parent], s[b.parent]);
      s[i].rotation = Eigen::AngleAxisd(0.01 * f, Eigen::Vector3d(0.2, 1, 0.1 * double(i)).normalized()) *
                      Eigen::Quaterniond(b.rest_rotation);
      s[i].stretch = 1.0 + 0.01 * f * (i % 2 ? 1 : -1);
      frame.push_back(rig::posed_tail(b, s[i]));
    }
    truth.push_back(frame);
    std::vector<Eigen::Vector3d> device;
    for (const auto& p : frame) {
      device.push_back(r * p + shift);
    }
    coils.positions.push_back(device);
  }
  coils.positions[7][3] = Eigen::Vector3d::Constant(kNaN);
  TargetOptions o;
  o.fit_layout = true;
  const CoilTargets t = targets_from_coils(to_points(coils), seeds(), o);
  EXPECT_LT(t.layout_fit->rms, 1e-12);
  EXPECT_EQ(t.missing_samples, 1);
  Solver solver(arm);
  for (std::size_t f = 0; f < static_cast<std::size_t>(t.targets.num_frames()); ++f) {
    EXPECT_EQ(frame(t, f).size(), f == 7 ? 7u : 8u);
    const SolveResult res = solver.solve(frame(t, f), t.jaw[f]);
    for (std::size_t k = 0; k < res.targets.size(); ++k) {
      EXPECT_TRUE(res.targets[k].reached) << f << " " << res.targets[k].node;
    }
    const int tip = arm.find_bone("TTipC");
    EXPECT_LT((rig::posed_tail(arm.bones[tip], res.pose.bones[tip]) - truth[f][tip + 1]).norm(),
              1e-5);
  }
}

TEST(TargetsTest, rejects_bad_input_and_leaves_it_unchanged) {
  CoilTrajectories coils;
  coils.nodes = {"TTipC", "TMidC", "TBackC"};
  const Eigen::Vector3d p(0.01, 0.02, 0.03);
  coils.positions = {{p, p, p}, {p, p, Eigen::Vector3d::Constant(kNaN)}};
  const CoilTrajectories original = coils;
  const auto original_seeds = seeds();

  auto expect_rejected = [&](const CoilTrajectories& c, const std::vector<mesh::Landmark>& s,
                             const TargetOptions& o, const std::string& fragment) {
    const CoilTrajectories c_copy = c;
    const auto s_copy = s;
    try {
      targets_from_coils(to_points(c), s, o);
      ADD_FAILURE() << "no InputError for " << fragment;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
    EXPECT_EQ(c.nodes, c_copy.nodes);
    EXPECT_TRUE(same(c.positions, c_copy.positions));
    ASSERT_EQ(s.size(), s_copy.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
      EXPECT_EQ(s[i].name, s_copy[i].name);
    }
  };
  CoilTrajectories unknown = coils;
  unknown.nodes[1] = "TNowhere";
  expect_rejected(unknown, seeds(), {}, "TNowhere");
  auto nan_seeds = seeds();
  nan_seeds[3].position.z() = kNaN; // TTipC
  expect_rejected(coils, nan_seeds, {}, "not finite");
  CoilTrajectories twice = coils; // one point per node: PointTrajectories refuses repeats
  twice.nodes[2] = "TTipC";
  expect_rejected(twice, seeds(), {}, "twice");
  TargetOptions no_jaw;
  no_jaw.jaw_node = "Jaw";
  expect_rejected(coils, seeds(), no_jaw, "jaw node \"Jaw\" has no coil");
  TargetOptions fast;
  fast.smooth_hz = 50.0; // the test rate is 100 Hz: not below Nyquist
  expect_rejected(coils, seeds(), fast, "smooth_hz");
  CoilTrajectories empty = coils;
  empty.positions.clear();
  expect_rejected(empty, seeds(), {}, "no frames");
  TargetOptions o;
  o.reference_frame = 2;
  expect_rejected(coils, seeds(), o, "reference_frame");
  o = {};
  o.reference_frames = 0;
  expect_rejected(coils, seeds(), o, "reference_frames");
  o = {};
  o.weight = -1.0;
  expect_rejected(coils, seeds(), o, "weight");
  CoilTrajectories two = coils;
  two.nodes.pop_back();
  for (auto& f : two.positions) {
    f.pop_back();
  }
  o = {};
  o.fit_layout = true;
  expect_rejected(two, seeds(), o, "at least 3");
  // Collinear layout: the fit's rotation is undetermined.
  CoilTrajectories line = coils;
  line.positions[0] = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.01, 0, 0),
                       Eigen::Vector3d(0.02, 0, 0)};
  expect_rejected(line, seeds(), o, "fit_layout");
  EXPECT_EQ(coils.nodes, original.nodes);
  EXPECT_TRUE(same(coils.positions, original.positions));
}
