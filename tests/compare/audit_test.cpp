// Tests of compare/audit.h: J under rigid motion and uniform scale, a capsule twisted under
// LBS and DQS, tet vs surface volume, regions, stretch correlation, inversions, the
// corrected mode, threads, and every precondition.
#include "compare/audit.h"

#include "core/error.h"
#include "mesh/measures.h"
#include "mesh/tet_measures.h"
#include "mesh/tetrahedralize.h"
#include "rig/skinning.h"
#include "rig/tet_weights.h"
#include "rig/weights.h"

#include "rig_helpers.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace artimate {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Capsule along x from 0 to 60 mm, radius 5 mm: a cylinder from x = 5 to 55 mm with
/// hemispherical caps, revolved from a profile of `cap_rings` rings per cap and `rings`
/// cylinder segments, `segments` around.
mesh::SurfaceMesh capsule(int rings = 20, int cap_rings = 5, int segments = 16) {
  const double r = 0.005, x0 = 0.005, x1 = 0.055;
  std::vector<std::pair<double, double>> profile; // (x, radius), excluding the poles
  for (int i = 1; i <= cap_rings; ++i) {
    const double a = 0.5 * kPi * i / cap_rings; // from the pole
    profile.emplace_back(x0 - r * std::cos(a), r * std::sin(a));
  }
  for (int i = 1; i < rings; ++i) {
    profile.emplace_back(x0 + (x1 - x0) * i / rings, r);
  }
  for (int i = cap_rings; i >= 1; --i) {
    const double a = 0.5 * kPi * i / cap_rings;
    profile.emplace_back(x1 + r * std::cos(a), r * std::sin(a));
  }
  std::vector<Eigen::Vector3d> v;
  for (const auto& [x, rad] : profile) {
    for (int j = 0; j < segments; ++j) {
      const double phi = 2 * kPi * j / segments;
      v.emplace_back(x, rad * std::cos(phi), rad * std::sin(phi));
    }
  }
  const int pole0 = static_cast<int>(v.size());
  v.emplace_back(x0 - r, 0, 0);
  const int pole1 = static_cast<int>(v.size());
  v.emplace_back(x1 + r, 0, 0);
  const int nr = static_cast<int>(profile.size());
  auto at = [segments](int i, int j) { return i * segments + (j % segments); };
  std::vector<Eigen::Vector3i> f;
  for (int i = 0; i + 1 < nr; ++i) {
    for (int j = 0; j < segments; ++j) {
      f.emplace_back(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      f.emplace_back(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  }
  for (int j = 0; j < segments; ++j) {
    f.emplace_back(pole0, at(0, j), at(0, j + 1));
    f.emplace_back(pole1, at(nr - 1, j + 1), at(nr - 1, j));
  }
  mesh::SurfaceMesh m;
  m.name = "capsule";
  m.vertices.resize(static_cast<Eigen::Index>(v.size()), 3);
  for (std::size_t i = 0; i < v.size(); ++i) {
    m.vertices.row(static_cast<Eigen::Index>(i)) = v[i].transpose();
  }
  m.faces.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t i = 0; i < f.size(); ++i) {
    m.faces.row(static_cast<Eigen::Index>(i)) = f[i].transpose();
  }
  if (mesh::signed_volume(m) < 0) {
    m.faces.col(1).swap(m.faces.col(2));
  }
  return m;
}

struct CapsuleRig {
  mesh::SurfaceMesh surface;
  rig::Armature armature;
  rig::SkinWeights surface_weights;
  mesh::TetMesh tets;
  rig::SkinWeights weights;
};

const CapsuleRig& capsule_rig() {
  static const CapsuleRig rig = [] {
    CapsuleRig c;
    c.surface = capsule();
    c.armature = test::chain_armature({Eigen::Vector3d(0.005, 0, 0), Eigen::Vector3d(0.030, 0, 0),
                                       Eigen::Vector3d(0.055, 0, 0)});
    c.surface_weights = rig::bone_heat_weights(c.surface, c.armature).weights;
    mesh::TetrahedralizeOptions o;
    o.max_volume = 2e-9;
    c.tets = mesh::tetrahedralize(c.surface, o);
    c.weights = rig::tet_weights(c.tets, c.surface_weights);
    return c;
  }();
  return rig;
}

/// Bone 1 (B → C) twisted by `angle` about its own axis (x), bone 0 at rest.
rig::Pose twist(const rig::Armature& arm, double angle) {
  rig::Pose p = rig::rest_pose(arm);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Vector3d joint = arm.bones[1].head;
  p.bones[1] = test::moved_state(arm.bones[1], r, joint - r * joint);
  return p;
}

rig::Animation animation_of(std::vector<rig::Pose> poses, double rate = 100.0) {
  rig::Animation a;
  a.frame_rate_hz = rate;
  a.frames = std::move(poses);
  return a;
}

compare::AuditOptions modes_options(std::vector<compare::AuditMode> modes) {
  compare::AuditOptions o;
  o.modes = std::move(modes);
  return o;
}

const compare::AuditMode kLbs{rig::SkinningMethod::lbs, compare::BoneScale::volume_preserving, false};
const compare::AuditMode kDqs{rig::SkinningMethod::dqs, compare::BoneScale::volume_preserving, false};

TEST(AuditTest, rigid_motion_gives_j_one) {
  const CapsuleRig& c = capsule_rig();
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.9, Eigen::Vector3d(0.3, -1, 2).normalized()).toRotationMatrix();
  rig::Pose p = test::rigid_pose(c.armature, r, Eigen::Vector3d(0.01, 0.02, -0.03));
  const compare::VolumeAudit a =
      compare::audit_volume(c.tets, c.armature, c.weights, animation_of({rig::rest_pose(c.armature), p}));
  ASSERT_EQ(a.modes.size(), 4u);
  for (const compare::ModeAudit& m : a.modes) {
    for (const compare::FrameAudit& f : m.frames) {
      EXPECT_NEAR(f.j.min, 1.0, 1e-12) << m.name;
      EXPECT_NEAR(f.j.max, 1.0, 1e-12) << m.name;
      EXPECT_NEAR(f.ratio, 1.0, 1e-12) << m.name;
      EXPECT_NEAR(f.surface_ratio, 1.0, 1e-12) << m.name;
      EXPECT_EQ(f.num_inverted, 0);
      for (double rr : f.region_ratios) {
        EXPECT_NEAR(rr, 1.0, 1e-12);
      }
    }
  }
}

TEST(AuditTest, uniform_scale_gives_j_s_cubed) {
  const CapsuleRig& c = capsule_rig();
  // Every vertex on the jaw; the jaw scales uniformly by s about a point.
  const rig::SkinWeights jaw = rig::jaw_weights(c.tets.num_vertices(), c.armature);
  const double s = 1.25;
  rig::Pose p = rig::rest_pose(c.armature);
  p.jaw.scale = s;
  p.jaw.rotation = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.jaw.translation = Eigen::Vector3d(0.003, -0.01, 0.002);
  const compare::VolumeAudit a = compare::audit_volume(c.tets, c.armature, jaw, animation_of({p}));
  ASSERT_EQ(a.regions.size(), 1u);
  EXPECT_EQ(a.regions[0].name, "jaw");
  for (const compare::ModeAudit& m : a.modes) {
    const compare::FrameAudit& f = m.frames[0];
    EXPECT_NEAR(f.j.min, s * s * s, 1e-11) << m.name;
    EXPECT_NEAR(f.j.max, s * s * s, 1e-11) << m.name;
    EXPECT_NEAR(f.ratio, s * s * s, 1e-12) << m.name;
    EXPECT_NEAR(f.surface_ratio, s * s * s, 1e-12) << m.name;
  }
}

TEST(AuditTest, twisted_capsule_loses_volume_under_lbs_much_less_under_dqs) {
  const CapsuleRig& c = capsule_rig();
  const double v0 = mesh::total_volume(c.tets);
  const compare::VolumeAudit a =
      compare::audit_volume(c.tets, c.armature, c.weights,
                            animation_of({twist(c.armature, kPi / 2), twist(c.armature, 0.75 * kPi)}),
                            modes_options({kLbs, kDqs}));
  const compare::ModeAudit& lbs = a.modes[0];
  const compare::ModeAudit& dqs = a.modes[1];
  EXPECT_NEAR(a.rest_volume_m3, v0, 1e-18);
  // 90° twist: LBS's candy wrapper loses 2 % to 15 %; DQS keeps the volume within 1 %,
  // and loses less than a fifth of what LBS loses. Worse at 135°.
  EXPECT_LT(lbs.frames[0].ratio, 0.98);
  EXPECT_GT(lbs.frames[0].ratio, 0.85);
  EXPECT_NEAR(dqs.frames[0].ratio, 1.0, 0.01);
  EXPECT_LT(std::abs(dqs.frames[0].ratio - 1.0), 0.2 * std::abs(lbs.frames[0].ratio - 1.0));
  EXPECT_LT(lbs.frames[1].ratio, lbs.frames[0].ratio);
  EXPECT_LT(std::abs(dqs.frames[1].ratio - 1.0), 0.2 * std::abs(lbs.frames[1].ratio - 1.0));
  EXPECT_EQ(lbs.min_ratio_frame, 1u);
  // The two volume measures agree far below 1e-9.
  EXPECT_LT(lbs.max_surface_discrepancy, 1e-12);
  EXPECT_LT(dqs.max_surface_discrepancy, 1e-12);
  // The surface volume is that of the surface skinned on its own.
  for (std::size_t f = 0; f < 2; ++f) {
    for (const auto& [m, opt] : {std::pair{&lbs, rig::SkinningMethod::lbs}, std::pair{&dqs, rig::SkinningMethod::dqs}}) {
      rig::SkinningOptions so;
      so.method = opt;
      const mesh::SurfaceMesh posed =
          rig::skin(c.surface, c.surface_weights, c.armature, a.modes[0].frames[f].frame == 0
                                                                   ? twist(c.armature, kPi / 2)
                                                                   : twist(c.armature, 0.75 * kPi),
                    so);
      EXPECT_NEAR(m->frames[f].surface_ratio, mesh::signed_volume(posed) / mesh::signed_volume(c.surface), 1e-12);
    }
  }
  // Regions: the two bones; their volumes add up to the total.
  ASSERT_EQ(a.regions.size(), 2u);
  double rest_sum = 0.0, posed_sum = 0.0;
  for (std::size_t r = 0; r < a.regions.size(); ++r) {
    rest_sum += a.regions[r].rest_volume_m3;
    posed_sum += a.regions[r].rest_volume_m3 * lbs.frames[0].region_ratios[r];
  }
  EXPECT_NEAR(rest_sum / v0, 1.0, 1e-12);
  EXPECT_NEAR(posed_sum / v0, lbs.frames[0].ratio, 1e-12);
  // Quantiles are ordered and match an independent sort of the frame's J.
  const compare::PosedTets posed = compare::VolumeAuditor(c.tets, c.armature, c.weights, modes_options({kLbs}))
                                       .pose(twist(c.armature, kPi / 2), kLbs);
  std::vector<double> j(posed.j.data(), posed.j.data() + posed.j.size());
  std::sort(j.begin(), j.end());
  const auto q = [&](double p) { return j[static_cast<std::size_t>(std::llround(p * double(j.size() - 1)))]; };
  const compare::Quantiles& qs = lbs.frames[0].j;
  EXPECT_EQ(qs.min, j.front());
  EXPECT_EQ(qs.p1, q(0.01));
  EXPECT_EQ(qs.p5, q(0.05));
  EXPECT_EQ(qs.median, q(0.5));
  EXPECT_EQ(qs.p95, q(0.95));
  EXPECT_EQ(qs.p99, q(0.99));
  EXPECT_EQ(qs.max, j.back());
  EXPECT_NEAR(posed.ratio, lbs.frames[0].ratio, 1e-14);
}

TEST(AuditTest, quantiles_are_exact_on_large_meshes) {
  // Above 16,384 tets the quantiles come from a binned selection: still the exact order
  // statistics of an independent sort.
  const CapsuleRig& c = capsule_rig();
  mesh::TetrahedralizeOptions o;
  o.max_volume = 2e-10;
  const mesh::TetMesh fine = mesh::tetrahedralize(c.surface, o);
  ASSERT_GT(fine.num_tets(), 16384);
  const rig::SkinWeights w = rig::tet_weights(fine, c.surface_weights);
  const compare::VolumeAuditor auditor(fine, c.armature, w, modes_options({kLbs, kDqs}));
  const rig::Animation anim = animation_of({twist(c.armature, kPi / 2), rig::rest_pose(c.armature)});
  const compare::VolumeAudit a = auditor.audit(anim);
  for (std::size_t k = 0; k < 2; ++k) {
    const compare::PosedTets posed = auditor.pose(anim.frames[0], a.modes[k].mode);
    std::vector<double> j(posed.j.data(), posed.j.data() + posed.j.size());
    std::sort(j.begin(), j.end());
    const auto q = [&](double p) { return j[static_cast<std::size_t>(std::llround(p * double(j.size() - 1)))]; };
    const compare::Quantiles& qs = a.modes[k].frames[0].j;
    EXPECT_EQ(qs.min, j.front());
    EXPECT_EQ(qs.p1, q(0.01));
    EXPECT_EQ(qs.p5, q(0.05));
    EXPECT_EQ(qs.median, q(0.5));
    EXPECT_EQ(qs.p95, q(0.95));
    EXPECT_EQ(qs.p99, q(0.99));
    EXPECT_EQ(qs.max, j.back());
    // The rest frame: every J is 1 (the constant case).
    EXPECT_NEAR(a.modes[k].frames[1].j.p1, 1.0, 1e-12);
    EXPECT_NEAR(a.modes[k].frames[1].j.p99, 1.0, 1e-12);
  }
}

TEST(AuditTest, stretch_is_reported_and_correlates_with_volume_without_vp) {
  const CapsuleRig& c = capsule_rig();
  std::vector<rig::Pose> poses;
  for (int f = 0; f < 9; ++f) {
    rig::Pose p = rig::rest_pose(c.armature);
    p.bones[1].stretch = 0.8 + 0.05 * f; // 0.8 .. 1.2
    poses.push_back(p);
  }
  const compare::AuditMode novp{rig::SkinningMethod::lbs, compare::BoneScale::none, false};
  const compare::VolumeAudit a =
      compare::audit_volume(c.tets, c.armature, c.weights, animation_of(poses), modes_options({novp, kLbs}));
  const compare::ModeAudit& m = a.modes[0];
  EXPECT_DOUBLE_EQ(m.frames[0].min_stretch, 0.8);
  EXPECT_EQ(m.frames[0].min_stretch_bone, 1);
  EXPECT_DOUBLE_EQ(m.frames[8].max_stretch, 1.2);
  EXPECT_EQ(m.frames[8].max_stretch_bone, 1);
  // Stretching along the axis only adds volume; compressing removes it.
  EXPECT_GT(m.frames[8].ratio, 1.02);
  EXPECT_LT(m.frames[0].ratio, 0.98);
  // max stretch is max(1, s) (bone 0 stays at 1), min stretch min(1, s): each follows the
  // volume on half the frames, so both correlate strongly but not perfectly (0.89).
  EXPECT_GT(m.corr_max_stretch, 0.85);
  EXPECT_GT(m.corr_min_stretch, 0.85);
  // Volume-preserving bone scale changes the volume much less.
  EXPECT_LT(a.modes[1].max_abs_change, 0.5 * m.max_abs_change);
  EXPECT_EQ(a.modes[1].name, "lbs-vp");
  EXPECT_EQ(m.name, "lbs-novp");
}

TEST(AuditTest, folding_inverts_tets_and_locates_them) {
  const CapsuleRig& c = capsule_rig();
  // Bone 1 folded back by 170° about z: the tube is crushed at the joint.
  rig::Pose p = rig::rest_pose(c.armature);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(170.0 / 180.0 * kPi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d joint = c.armature.bones[1].head;
  p.bones[1] = test::moved_state(c.armature.bones[1], r, joint - r * joint);
  const compare::VolumeAudit a = compare::audit_volume(c.tets, c.armature, c.weights,
                                                       animation_of({rig::rest_pose(c.armature), p}),
                                                       modes_options({kLbs}));
  const compare::ModeAudit& m = a.modes[0];
  EXPECT_EQ(m.frames[0].num_inverted, 0);
  ASSERT_GT(m.frames[1].num_inverted, 0);
  EXPECT_LE(m.min_j, 0.0);
  EXPECT_EQ(m.min_j_frame, 1u);
  EXPECT_EQ(m.frames_with_inversion, 1u);
  EXPECT_EQ(m.inverted_tet_frames, static_cast<std::uint64_t>(m.frames[1].num_inverted));
  ASSERT_FALSE(m.worst_inverted.empty());
  EXPECT_EQ(m.worst_inverted.front().tet, m.frames[1].worst_tet);
  EXPECT_EQ(m.worst_inverted.front().j, m.min_j);
  for (const compare::InvertedTet& t : m.worst_inverted) {
    EXPECT_LE(t.j, 0.0);
    EXPECT_GE(t.region, 0);
    EXPECT_NEAR(t.rest_centroid.x(), 0.030, 0.015); // at the joint
  }
  for (std::size_t i = 1; i < m.worst_inverted.size(); ++i) {
    EXPECT_LE(m.worst_inverted[i - 1].j, m.worst_inverted[i].j);
  }
  // The histogram counts every tet of every frame.
  std::uint64_t total = m.j_histogram.below + m.j_histogram.above;
  for (auto n : m.j_histogram.counts) {
    total += n;
  }
  EXPECT_EQ(total, 2u * static_cast<std::uint64_t>(c.tets.num_tets()));
}

TEST(AuditTest, corrected_mode_holds_the_volume) {
  const CapsuleRig& c = capsule_rig();
  compare::AuditMode corrected = kLbs;
  corrected.corrected = true;
  compare::AuditOptions o = modes_options({kLbs, corrected});
  o.correction_anchors.resize(1, 3);
  o.correction_anchors.row(0) = Eigen::RowVector3d(0.055, 0.0, 0.005);
  const compare::VolumeAudit a = compare::audit_volume(
      c.tets, c.armature, c.weights, animation_of({twist(c.armature, kPi / 2), twist(c.armature, 0.75 * kPi)}), o);
  EXPECT_EQ(a.modes[1].name, "lbs-vp-corrected");
  for (const compare::FrameAudit& f : a.modes[1].frames) {
    EXPECT_NEAR(f.ratio, 1.0, 1e-9);
    EXPECT_NEAR(f.surface_ratio, 1.0, 1e-9);
    EXPECT_GT(f.correction_alpha_m, 0.0); // inflates what LBS lost
  }
  EXPECT_LT(a.modes[0].frames[0].ratio, 0.98);
  EXPECT_EQ(a.modes[1].correction_failures, 0u);
}

TEST(AuditTest, per_frame_statistics_match_an_independent_serial_pass) {
  // The audit's tet pass keeps four interleaved lanes and its scatter pass four copies of
  // each accumulator; an independent serial pass over pose()'s J gives the same counts, the
  // same first worst tet, and the same sums to rounding. On a mesh above 16,384 tets (the
  // binned quantile path) and a small one.
  const CapsuleRig& c = capsule_rig();
  mesh::TetrahedralizeOptions to;
  to.max_volume = 2e-10;
  const mesh::TetMesh fine = mesh::tetrahedralize(c.surface, to);
  const rig::SkinWeights fine_w = rig::tet_weights(fine, c.surface_weights);
  const rig::Animation anim =
      animation_of({twist(c.armature, kPi / 2), twist(c.armature, 0.9 * kPi), rig::rest_pose(c.armature)});
  for (const auto& [tets, w] : {std::pair{&fine, &fine_w}, std::pair{&c.tets, &c.weights}}) {
    compare::AuditOptions o = modes_options({kLbs});
    o.histogram_bins = 37;
    o.histogram_min = 0.2;
    o.histogram_max = 1.3;
    const compare::VolumeAuditor auditor(*tets, c.armature, *w, o);
    const compare::VolumeAudit a = auditor.audit(anim);
    const Eigen::VectorXd& v0 = auditor.rest_tet_volumes();
    std::vector<std::uint64_t> counts(37, 0);
    std::uint64_t below = 0, above = 0;
    for (std::size_t f = 0; f < anim.frames.size(); ++f) {
      const compare::PosedTets p = auditor.pose(anim.frames[f], kLbs);
      const compare::FrameAudit& fa = a.modes[0].frames[f];
      Eigen::Index worst = 0, inverted = 0;
      double total = 0.0;
      std::vector<double> region(a.regions.size(), 0.0);
      for (Eigen::Index t = 0; t < p.j.size(); ++t) {
        if (p.j[t] < p.j[worst]) {
          worst = t;
        }
        inverted += p.j[t] <= 0.0 ? 1 : 0;
        total += p.j[t] * v0[t];
        region[static_cast<std::size_t>(a.tet_region[t])] += p.j[t] * v0[t];
        if (p.j[t] < 0.2) {
          ++below;
        } else if (p.j[t] >= 1.3) {
          ++above;
        } else {
          ++counts[std::min<std::size_t>(static_cast<std::size_t>((p.j[t] - 0.2) * (37.0 / (1.3 - 0.2))), 36)];
        }
      }
      EXPECT_EQ(fa.worst_tet, worst);
      EXPECT_EQ(fa.j.min, p.j[worst]);
      EXPECT_EQ(fa.j.max, p.j.maxCoeff());
      EXPECT_EQ(fa.num_inverted, inverted);
      EXPECT_NEAR(fa.ratio, total / a.rest_volume_m3, 1e-14);
      for (std::size_t r = 0; r < region.size(); ++r) {
        EXPECT_NEAR(fa.region_ratios[r], region[r] / a.regions[r].rest_volume_m3, 1e-14);
      }
    }
    EXPECT_GT(a.modes[0].inverted_tet_frames + below + above, 0u); // the ranges are exercised
    EXPECT_EQ(a.modes[0].j_histogram.counts, counts);
    EXPECT_EQ(a.modes[0].j_histogram.below, below);
    EXPECT_EQ(a.modes[0].j_histogram.above, above);
  }
}

TEST(AuditTest, corrected_interior_is_the_harmonic_extension_of_the_surface_correction) {
  // The corrected mode carries the interior by its own sweep of the interior Laplacian's
  // factor (three coordinates at once); rig::harmonic_extension() solves the same system
  // with Eigen's SimplicialLDLT.
  const CapsuleRig& c = capsule_rig();
  compare::AuditMode corrected = kLbs;
  corrected.corrected = true;
  compare::AuditOptions o = modes_options({corrected});
  o.correction_anchors.resize(1, 3);
  o.correction_anchors.row(0) = Eigen::RowVector3d(0.055, 0.0, 0.005);
  const compare::VolumeAuditor auditor(c.tets, c.armature, c.weights, o);
  const rig::Pose pose = twist(c.armature, kPi / 2);
  const compare::PosedTets p = auditor.pose(pose, corrected);
  const Eigen::MatrixX3d skinned = rig::skin_vertices(c.tets.vertices, c.weights, c.armature, pose);
  const Eigen::Index ns = c.tets.num_surface_vertices;
  ASSERT_GT(c.tets.num_interior_vertices(), 0);
  const Eigen::MatrixXd d = p.vertices.topRows(ns) - skinned.topRows(ns);
  EXPECT_GT(d.norm(), 1e-5); // the correction moved the surface
  const Eigen::MatrixXd ext = rig::harmonic_extension(c.tets, d);
  const Eigen::MatrixXd interior = p.vertices.bottomRows(c.tets.num_interior_vertices()) -
                                   skinned.bottomRows(c.tets.num_interior_vertices());
  EXPECT_LE((interior - ext.bottomRows(c.tets.num_interior_vertices())).cwiseAbs().maxCoeff(),
            1e-12 * d.cwiseAbs().maxCoeff());
}

TEST(AuditTest, threads_and_frame_selection_do_not_change_results) {
  const CapsuleRig& c = capsule_rig();
  std::vector<rig::Pose> poses;
  for (int f = 0; f < 40; ++f) {
    poses.push_back(twist(c.armature, 0.05 * f));
  }
  compare::AuditOptions one = modes_options({kLbs, kDqs});
  one.num_threads = 1;
  compare::AuditOptions two = one;
  two.num_threads = 2;
  const rig::Animation anim = animation_of(poses);
  const compare::VolumeAudit a = compare::audit_volume(c.tets, c.armature, c.weights, anim, one);
  const compare::VolumeAudit b = compare::audit_volume(c.tets, c.armature, c.weights, anim, two);
  for (std::size_t k = 0; k < 2; ++k) {
    for (std::size_t i = 0; i < a.frames.size(); ++i) {
      EXPECT_EQ(a.modes[k].frames[i].ratio, b.modes[k].frames[i].ratio);
      EXPECT_EQ(a.modes[k].frames[i].j.median, b.modes[k].frames[i].j.median);
    }
    EXPECT_EQ(a.modes[k].j_histogram.counts, b.modes[k].j_histogram.counts);
  }
  compare::AuditOptions some = one;
  some.frames = {39, 3, 10};
  const compare::VolumeAudit s = compare::audit_volume(c.tets, c.armature, c.weights, anim, some);
  ASSERT_EQ(s.modes[0].frames.size(), 3u);
  EXPECT_EQ(s.modes[0].frames[0].frame, 39u);
  EXPECT_DOUBLE_EQ(s.modes[0].frames[0].time_s, 0.39);
  EXPECT_EQ(s.modes[0].frames[0].ratio, a.modes[0].frames[39].ratio);
  EXPECT_EQ(s.modes[0].frames[2].ratio, a.modes[0].frames[10].ratio);
}

TEST(AuditTest, json_csv_and_table) {
  const CapsuleRig& c = capsule_rig();
  const compare::VolumeAudit a = compare::audit_volume(
      c.tets, c.armature, c.weights, animation_of({rig::rest_pose(c.armature), twist(c.armature, 1.0)}));
  const nlohmann::json j = compare::to_json(a);
  EXPECT_NEAR(j["rest_volume_mm3"].get<double>(), a.rest_volume_m3 * 1e9, 1e-9);
  ASSERT_EQ(j["modes"].size(), 4u);
  EXPECT_EQ(j["modes"][0]["name"], "lbs-vp");
  EXPECT_EQ(j["modes"][3]["name"], "dqs-novp");
  EXPECT_TRUE(j["modes"][0].contains("j_histogram"));
  EXPECT_EQ(j["regions"].size(), a.regions.size());
  const std::string csv = compare::frames_csv(a);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 2 * 4);
  EXPECT_EQ(csv.rfind("frame,time_s,mode,volume_ratio,surface_volume_ratio,j_min", 0), 0u);
  EXPECT_NE(csv.find("region_B"), std::string::npos);
  EXPECT_NE(csv.find("\n1,0.01,dqs-novp,"), std::string::npos);
  const std::string table = compare::comparison_table(a);
  EXPECT_NE(table.find("lbs-novp"), std::string::npos);
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 5);
}

TEST(AuditTest, parses_modes) {
  const auto all = compare::parse_modes("all");
  ASSERT_EQ(all.size(), 5u);
  EXPECT_EQ(all[4].name(), "lbs-vp-corrected");
  const auto some = compare::parse_modes(" dqs , lbs-vp,dqs-vp ");
  ASSERT_EQ(some.size(), 3u);
  EXPECT_EQ(some[0].name(), "dqs-vp");
  EXPECT_EQ(some[1].name(), "dqs-novp");
  EXPECT_EQ(some[2].name(), "lbs-vp");
  EXPECT_EQ(compare::parse_modes("dqs-novp-corrected")[0].name(), "dqs-novp-corrected");
  EXPECT_THROW(compare::parse_modes("lbs,xyz"), InputError);
  EXPECT_THROW(compare::parse_modes(""), InputError);
}

TEST(AuditTest, rejects_bad_input_without_changing_it) {
  const CapsuleRig& c = capsule_rig();
  const rig::Animation anim = animation_of({rig::rest_pose(c.armature)});
  rig::SkinWeights surface_only = c.surface_weights; // the model's weights, not the tets'
  EXPECT_THROW(compare::audit_volume(c.tets, c.armature, surface_only, anim), InputError);
  EXPECT_EQ(surface_only.vertices.size(), c.surface_weights.vertices.size());
  compare::AuditOptions o;
  o.frames = {0, 1};
  try {
    compare::audit_volume(c.tets, c.armature, c.weights, anim, o);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 1 is out of range"), std::string::npos) << e.what();
  }
  EXPECT_THROW(compare::audit_volume(c.tets, c.armature, c.weights, animation_of({})), InputError);
  o = {};
  o.modes.clear();
  EXPECT_THROW(compare::audit_volume(c.tets, c.armature, c.weights, anim, o), InputError);
  o = {};
  o.histogram_bins = 0;
  EXPECT_THROW(compare::audit_volume(c.tets, c.armature, c.weights, anim, o), InputError);
  rig::Animation bad = anim;
  bad.frames[0].bones[0].stretch = -1;
  try {
    compare::audit_volume(c.tets, c.armature, c.weights, bad, modes_options({kLbs}));
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 0"), std::string::npos) << e.what();
  }
  mesh::TetMesh flipped = c.tets;
  std::swap(flipped.tets(0, 0), flipped.tets(0, 1));
  EXPECT_THROW(compare::audit_volume(flipped, c.armature, c.weights, anim), InputError);
}

} // namespace
} // namespace artimate
