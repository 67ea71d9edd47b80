#include "core/error.h"
#include "data/default_model.h"
#include "helpers.h"
#include "mesh/io.h"
#include "mesh/measures.h"
#include "mesh_helpers.h"
#include "rig/armature.h"
#include "rig/poser.h"
#include "rig/skinning.h"
#include "rig/volume_correction.h"
#include "rig/weights.h"
#include "rig_helpers.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <limits>
#include <vector>

using namespace artimate;
using namespace artimate::rig;

namespace {

constexpr double kPi = 3.14159265358979323846;

double volume(const mesh::SurfaceMesh& rest, const Eigen::MatrixX3d& v) {
  mesh::SurfaceMesh m = rest;
  m.vertices = v;
  return mesh::signed_volume(m);
}

// Standard tube rig bent at its joint by `deg` about z: LBS loses volume where weights blend.
struct BentTube {
  test::TubeRig rig = test::two_bone_tube();
  SkinWeights weights = bone_heat_weights(rig.mesh, rig.armature).weights;
  Eigen::MatrixX3d pose(double deg, double stretch) const {
    const Eigen::Matrix3d r = Eigen::AngleAxisd(deg * kPi / 180, Eigen::Vector3d::UnitZ()).matrix();
    Pose p = rest_pose(rig.armature);
    p.bones[1] = test::moved_state(rig.armature.bones[1], r, rig.joint - r * rig.joint);
    p.bones[1].stretch = stretch;
    return skin_vertices(rig.mesh.vertices, weights, rig.armature, p);
  }
};

const BentTube& bent_tube() {
  static const BentTube t;
  return t;
}

// The tube rig's anchors: two points on the tube's surface (top, at x = 15 mm and 45 mm).
Eigen::MatrixX3d tube_anchors() {
  Eigen::MatrixX3d a(2, 3);
  a << 0.015, 0.0, 0.005, 0.045, 0.0, 0.005;
  return a;
}

} // namespace

TEST(VolumeCorrectionTest, octahedron_scaled_by_1_1_is_offset_back_by_its_closed_form) {
  // The octahedron's area-weighted vertex normals are radial, so offsetting by α along them
  // scales it: V(α) = (4/3)(1.1 r + α)³ and V = V0 at α = −0.1 r exactly.
  const double r = 0.02;
  const mesh::SurfaceMesh rest = test::octahedron(r);
  const VolumeCorrector c(rest, Eigen::MatrixX3d(0, 3));
  EXPECT_NEAR(c.rest_volume_m3(), 4.0 / 3.0 * r * r * r, 1e-18);
  Eigen::MatrixX3d v = rest.vertices * 1.1;
  const VolumeCorrectionFrame f = c.correct(v);
  ASSERT_TRUE(f.converged);
  EXPECT_NEAR(f.ratio_before, 1.331, 1e-12);
  EXPECT_NEAR(f.alpha_m, -0.1 * r, 1e-15);
  EXPECT_NEAR(f.ratio_after, 1.0, 1e-12);
  EXPECT_NEAR(f.max_vertex_displacement_mm, 0.1 * r * 1e3, 1e-12);
  EXPECT_LE((v - rest.vertices).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(VolumeCorrectionTest, sphere_scaled_by_1_1_is_restored_to_v0) {
  const mesh::SurfaceMesh rest = test::icosphere(4, 0.03);
  const double v0 = mesh::signed_volume(rest);
  const VolumeCorrector c(rest, Eigen::MatrixX3d(0, 3));
  for (const double s : {1.1, 0.9}) {
    Eigen::MatrixX3d v = rest.vertices * s;
    const VolumeCorrectionFrame f = c.correct(v);
    ASSERT_TRUE(f.converged) << s;
    EXPECT_NEAR(f.ratio_before, s * s * s, 1e-12);
    // Independent measure: mesh::signed_volume of the corrected surface.
    EXPECT_NEAR(volume(rest, v) / v0, 1.0, 1e-9) << s;
    EXPECT_NEAR(f.ratio_after, 1.0, 1e-12);
    // Nearly radial normals: α ≈ −(s − 1) r (equal for exactly radial ones).
    EXPECT_NEAR(f.alpha_m, -(s - 1) * 0.03, 1e-3 * 0.03) << s;
    EXPECT_LE(f.iterations, 6);
  }
}

TEST(VolumeCorrectionTest, cubic_equals_volume_of_the_offset_surface) {
  const BentTube& t = bent_tube();
  const VolumeCorrector c(t.rig.mesh, tube_anchors());
  const Eigen::MatrixX3d posed = t.pose(60, 1.2);
  const std::array<double, 4> k = c.volume_cubic(posed);
  // Independent direction field: mesh::vertex_normals (area weighting) times the mask.
  mesh::SurfaceMesh m = t.rig.mesh;
  m.vertices = posed;
  mesh::VertexNormalOptions no;
  no.weighting = mesh::NormalWeighting::area;
  const Eigen::MatrixX3d d = c.mask().asDiagonal() * mesh::vertex_normals(m, no);
  for (const double a : {-0.002, -0.0005, 0.0, 0.0007, 0.003}) {
    const double expected = volume(t.rig.mesh, posed + a * d);
    const double cubic = k[0] + a * (k[1] + a * (k[2] + a * k[3]));
    EXPECT_NEAR(cubic / expected, 1.0, 1e-12) << a;
  }
  EXPECT_NEAR(k[0], volume(t.rig.mesh, posed), 1e-12 * k[0]);
  EXPECT_GT(k[1], 0.0); // dV/dα is the masked area
}

TEST(VolumeCorrectionTest, mask_vanishes_near_anchors_and_is_one_far_away) {
  const BentTube& t = bent_tube();
  VolumeCorrectionOptions o;
  o.inner_radius_m = 0.004;
  o.outer_radius_m = 0.010;
  const VolumeCorrector c(t.rig.mesh, tube_anchors(), o);
  ASSERT_EQ(c.anchors().size(), 2u);
  for (const mesh::SurfacePoint& a : c.anchors()) {
    EXPECT_LT(a.distance, 1e-4); // the anchors lie on the tube (within its faceting)
  }
  int zeros = 0, ones = 0;
  for (Eigen::Index i = 0; i < t.rig.mesh.num_vertices(); ++i) {
    const Eigen::RowVector3d p = t.rig.mesh.vertices.row(i);
    const double d = std::min((p - tube_anchors().row(0)).norm(), (p - tube_anchors().row(1)).norm());
    const double m = c.mask()[i];
    // Tolerance for the anchors' own closest point being within 0.1 mm of the given one.
    if (d <= o.inner_radius_m - 1e-4) {
      EXPECT_EQ(m, 0.0) << i;
      ++zeros;
    } else if (d >= o.outer_radius_m + 1e-4) {
      EXPECT_EQ(m, 1.0) << i;
      ++ones;
    } else {
      EXPECT_GE(m, 0.0);
      EXPECT_LE(m, 1.0);
    }
  }
  EXPECT_GT(zeros, 8);
  EXPECT_GT(ones, 100);
}

TEST(VolumeCorrectionTest, masked_vertices_and_anchors_do_not_move) {
  const BentTube& t = bent_tube();
  const VolumeCorrector c(t.rig.mesh, tube_anchors());
  const Eigen::MatrixX3d posed = t.pose(70, 1.25);
  Eigen::MatrixX3d v = posed;
  Eigen::MatrixX3d anchor_moves;
  const VolumeCorrectionFrame f = c.correct(v, anchor_moves);
  ASSERT_TRUE(f.converged);
  EXPECT_GT(std::abs(f.ratio_before - 1.0), 0.02); // the pose does change the volume
  EXPECT_NEAR(f.ratio_after, 1.0, 1e-12);
  EXPECT_NEAR(volume(t.rig.mesh, v) / c.rest_volume_m3(), 1.0, 1e-9);
  int fixed = 0;
  for (Eigen::Index i = 0; i < v.rows(); ++i) {
    if (c.mask()[i] == 0.0) {
      EXPECT_EQ(v.row(i), posed.row(i)) << i; // bit for bit
      ++fixed;
    } else {
      // Unmasked vertices move by α·m_i along a unit normal.
      EXPECT_NEAR((v.row(i) - posed.row(i)).norm(), std::abs(f.alpha_m) * c.mask()[i], 1e-15);
    }
  }
  EXPECT_GT(fixed, 8);
  ASSERT_EQ(anchor_moves.rows(), 2);
  EXPECT_EQ(anchor_moves.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(f.max_coil_displacement_mm, 0.0);
  EXPECT_NEAR(f.max_vertex_displacement_mm,
              (v - posed).rowwise().norm().maxCoeff() * 1e3, 1e-12);
}

TEST(VolumeCorrectionTest, anchor_triangles_stay_fixed_even_without_inner_radius) {
  // Inner radius 0: only the anchors' own triangle corners are masked, and they suffice to
  // keep the anchors still.
  const BentTube& t = bent_tube();
  VolumeCorrectionOptions o;
  o.inner_radius_m = 0.0;
  o.outer_radius_m = 0.010;
  const VolumeCorrector c(t.rig.mesh, tube_anchors(), o);
  int masked = 0;
  for (Eigen::Index i = 0; i < c.mask().size(); ++i) {
    masked += c.mask()[i] == 0.0 ? 1 : 0;
  }
  EXPECT_GE(masked, 3);
  EXPECT_LE(masked, 6); // two triangles' corners
  for (const mesh::SurfacePoint& s : c.anchors()) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(c.mask()[t.rig.mesh.faces(s.face, k)], 0.0);
    }
  }
  const Eigen::MatrixX3d posed = t.pose(70, 1.25);
  Eigen::MatrixX3d v = posed, moves;
  const VolumeCorrectionFrame f = c.correct(v, moves);
  ASSERT_TRUE(f.converged);
  EXPECT_EQ(f.max_coil_displacement_mm, 0.0);
  EXPECT_EQ(moves.cwiseAbs().maxCoeff(), 0.0);
}

TEST(VolumeCorrectionTest, anchor_displacement_is_reported_for_given_directions) {
  // correct_along() with directions that do not vanish at the anchors (here: the unmasked
  // posed normals): the anchors move, and the reported displacement is the barycentric blend
  // of their triangle's vertex displacements.
  const BentTube& t = bent_tube();
  const VolumeCorrector c(t.rig.mesh, tube_anchors());
  const Eigen::MatrixX3d posed = t.pose(70, 1.25);
  mesh::SurfaceMesh m = t.rig.mesh;
  m.vertices = posed;
  const Eigen::MatrixX3d n = mesh::vertex_normals(m);
  Eigen::MatrixX3d v = posed, moves;
  const VolumeCorrectionFrame f = c.correct_along(v, n, moves);
  ASSERT_TRUE(f.converged);
  EXPECT_NEAR(f.ratio_after, 1.0, 1e-12);
  double largest = 0.0;
  for (std::size_t a = 0; a < c.anchors().size(); ++a) {
    const mesh::SurfacePoint& s = c.anchors()[a];
    Eigen::RowVector3d expected = Eigen::RowVector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      const Eigen::Index i = t.rig.mesh.faces(s.face, k);
      expected += s.bary[static_cast<std::size_t>(k)] * (v.row(i) - posed.row(i));
    }
    EXPECT_LE((moves.row(static_cast<Eigen::Index>(a)) - expected).norm(), 1e-15);
    largest = std::max(largest, expected.norm());
  }
  EXPECT_NEAR(largest, std::abs(f.alpha_m), 1e-9); // unit normals: every vertex moves by |α|
  EXPECT_NEAR(f.max_coil_displacement_mm, largest * 1e3, 1e-12);
}

TEST(VolumeCorrectionTest, result_is_independent_of_frame_order) {
  const BentTube& t = bent_tube();
  const VolumeCorrector c(t.rig.mesh, tube_anchors());
  std::vector<Eigen::MatrixX3d> frames;
  for (int k = 0; k < 12; ++k) {
    frames.push_back(t.pose(10.0 * k - 40.0, 1.0 + 0.03 * (k - 6)));
  }
  std::vector<Eigen::MatrixX3d> forward = frames, backward = frames;
  std::vector<VolumeCorrectionFrame> rf(frames.size()), rb(frames.size());
  for (std::size_t k = 0; k < frames.size(); ++k) {
    rf[k] = c.correct(forward[k]);
  }
  for (std::size_t k = frames.size(); k-- > 0;) {
    rb[k] = c.correct(backward[k]);
  }
  for (std::size_t k = 0; k < frames.size(); ++k) {
    EXPECT_EQ(forward[k], backward[k]) << k;
    EXPECT_EQ(rf[k].alpha_m, rb[k].alpha_m);
    EXPECT_EQ(rf[k].ratio_after, rb[k].ratio_after);
    EXPECT_TRUE(rf[k].converged);
    EXPECT_NEAR(rf[k].ratio_after, 1.0, 1e-12);
  }
}

TEST(VolumeCorrectionTest, rest_pose_is_left_unchanged) {
  const BentTube& t = bent_tube();
  const VolumeCorrector c(t.rig.mesh, tube_anchors());
  Eigen::MatrixX3d v = t.rig.mesh.vertices;
  const VolumeCorrectionFrame f = c.correct(v);
  EXPECT_TRUE(f.converged);
  EXPECT_EQ(f.iterations, 0);
  EXPECT_EQ(f.alpha_m, 0.0);
  EXPECT_EQ(v, t.rig.mesh.vertices);
}

TEST(VolumeCorrectionTest, fully_masked_surface_is_not_converged_and_unchanged) {
  // Every vertex within the inner radius: nothing may move, so no correction exists.
  const BentTube& t = bent_tube();
  VolumeCorrectionOptions o;
  o.inner_radius_m = 0.1;
  o.outer_radius_m = 0.2;
  const VolumeCorrector c(t.rig.mesh, tube_anchors(), o);
  const Eigen::MatrixX3d posed = t.pose(60, 1.2);
  Eigen::MatrixX3d v = posed;
  const VolumeCorrectionFrame f = c.correct(v);
  EXPECT_FALSE(f.converged);
  EXPECT_EQ(f.alpha_m, 0.0);
  EXPECT_EQ(f.ratio_after, f.ratio_before);
  EXPECT_EQ(v, posed);
}

TEST(VolumeCorrectionTest, volume_error_beyond_the_search_range_is_not_converged) {
  const mesh::SurfaceMesh rest = test::icosphere(2, 0.03);
  VolumeCorrectionOptions o;
  o.max_offset_fraction = 0.01; // 0.6 mm on a 60 mm sphere; the error needs 3 mm
  const VolumeCorrector c(rest, Eigen::MatrixX3d(0, 3), o);
  Eigen::MatrixX3d v = rest.vertices * 1.1;
  const Eigen::MatrixX3d before = v;
  const VolumeCorrectionFrame f = c.correct(v);
  EXPECT_FALSE(f.converged);
  EXPECT_EQ(v, before);
}

TEST(VolumeCorrectionTest, skinned_morph_target_reproduces_the_corrected_frame_under_lbs) {
  // Exportable form: a rest-frame morph target (mask × rest normals) with weight α, skinned.
  const BentTube& t = bent_tube();
  const VolumeCorrector c(t.rig.mesh, tube_anchors());
  const Eigen::Matrix3d r = Eigen::AngleAxisd(70 * kPi / 180, Eigen::Vector3d::UnitZ()).matrix();
  Pose p = rest_pose(t.rig.armature);
  p.bones[1] = test::moved_state(t.rig.armature.bones[1], r, t.rig.joint - r * t.rig.joint);
  p.bones[1].stretch = 1.25;
  const Eigen::MatrixX3d& morph = c.rest_morph_target();
  EXPECT_EQ(morph.rows(), t.rig.mesh.num_vertices());
  for (Eigen::Index i = 0; i < morph.rows(); ++i) {
    EXPECT_NEAR(morph.row(i).norm(), c.mask()[i], 1e-15);
  }
  const Eigen::MatrixX3d posed = skin_vertices(t.rig.mesh.vertices, t.weights, t.rig.armature, p);
  const Eigen::MatrixX3d shifted =
      skin_vertices(t.rig.mesh.vertices + morph, t.weights, t.rig.armature, p);
  Eigen::MatrixX3d v = posed, moves;
  const VolumeCorrectionFrame f = c.correct_along(v, shifted - posed, moves);
  ASSERT_TRUE(f.converged);
  EXPECT_GT(std::abs(f.ratio_before - 1.0), 0.02);
  EXPECT_NEAR(f.ratio_after, 1.0, 1e-12);
  const Eigen::MatrixX3d exported =
      skin_vertices(t.rig.mesh.vertices + f.alpha_m * morph, t.weights, t.rig.armature, p);
  EXPECT_LE((exported - v).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_NEAR(volume(t.rig.mesh, exported) / c.rest_volume_m3(), 1.0, 1e-9);
  EXPECT_EQ(f.max_coil_displacement_mm, 0.0);
  Eigen::MatrixX3d wrong = (shifted - posed).topRows(5);
  const Eigen::MatrixX3d before = v;
  EXPECT_THROW(c.correct_along(v, wrong, moves), InputError);
  EXPECT_EQ(v, before);
}

TEST(VolumeCorrectionTest, one_off_matches_the_corrector) {
  const BentTube& t = bent_tube();
  const Eigen::MatrixX3d posed = t.pose(45, 0.85);
  const VolumeCorrectionResult r = correct_volume(t.rig.mesh, tube_anchors(), posed);
  const VolumeCorrector c(t.rig.mesh, tube_anchors());
  Eigen::MatrixX3d v = posed;
  const VolumeCorrectionFrame f = c.correct(v);
  EXPECT_EQ(r.vertices, v);
  EXPECT_EQ(r.frame.alpha_m, f.alpha_m);
}

TEST(VolumeCorrectionTest, rejects_bad_input_without_changing_it) {
  const BentTube& t = bent_tube();
  const mesh::SurfaceMesh rest = t.rig.mesh;
  auto opts = [](double in, double out, double tol, int it, double frac) {
    VolumeCorrectionOptions o;
    o.inner_radius_m = in;
    o.outer_radius_m = out;
    o.tolerance = tol;
    o.max_iterations = it;
    o.max_offset_fraction = frac;
    return o;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(VolumeCorrector(rest, tube_anchors(), opts(-1e-3, 0.01, 1e-12, 50, 0.25)), InputError);
  EXPECT_THROW(VolumeCorrector(rest, tube_anchors(), opts(0.01, 0.01, 1e-12, 50, 0.25)), InputError);
  EXPECT_THROW(VolumeCorrector(rest, tube_anchors(), opts(0.0, nan, 1e-12, 50, 0.25)), InputError);
  EXPECT_THROW(VolumeCorrector(rest, tube_anchors(), opts(0.0, 0.01, 0.0, 50, 0.25)), InputError);
  EXPECT_THROW(VolumeCorrector(rest, tube_anchors(), opts(0.0, 0.01, 1e-2, 50, 0.25)), InputError);
  EXPECT_THROW(VolumeCorrector(rest, tube_anchors(), opts(0.0, 0.01, 1e-12, 0, 0.25)), InputError);
  EXPECT_THROW(VolumeCorrector(rest, tube_anchors(), opts(0.0, 0.01, 1e-12, 50, 0.0)), InputError);
  EXPECT_THROW(VolumeCorrector(rest, tube_anchors(), opts(0.0, 0.01, 1e-12, 50, 1.5)), InputError);
  Eigen::MatrixX3d bad_anchor = tube_anchors();
  bad_anchor(1, 2) = nan;
  EXPECT_THROW(VolumeCorrector(rest, bad_anchor, {}), InputError);
  // An inverted surface (negative volume) and one without faces.
  EXPECT_THROW(VolumeCorrector(test::inverted_cube(), Eigen::MatrixX3d(0, 3), {}), InputError);
  mesh::SurfaceMesh no_faces = rest;
  no_faces.faces.resize(0, 3);
  EXPECT_THROW(VolumeCorrector(no_faces, Eigen::MatrixX3d(0, 3), {}), InputError);
  mesh::SurfaceMesh bad_index = rest;
  bad_index.faces(3, 1) = static_cast<int>(rest.num_vertices());
  EXPECT_THROW(VolumeCorrector(bad_index, Eigen::MatrixX3d(0, 3), {}), InputError);
  EXPECT_EQ(rest.vertices, t.rig.mesh.vertices);
  EXPECT_EQ(rest.faces, t.rig.mesh.faces);

  const VolumeCorrector c(rest, tube_anchors());
  Eigen::MatrixX3d too_few = t.pose(30, 1.1).topRows(10);
  const Eigen::MatrixX3d too_few_before = too_few;
  EXPECT_THROW(c.correct(too_few), InputError);
  EXPECT_EQ(too_few, too_few_before);
  Eigen::MatrixX3d with_nan = t.pose(30, 1.1);
  with_nan(17, 0) = nan;
  const Eigen::MatrixX3d with_nan_before = with_nan;
  Eigen::MatrixX3d moves;
  EXPECT_THROW(c.correct(with_nan, moves), InputError);
  EXPECT_TRUE(with_nan.row(17).hasNaN());
  EXPECT_EQ(with_nan.topRows(17), with_nan_before.topRows(17));
  EXPECT_EQ(with_nan.bottomRows(with_nan.rows() - 18), with_nan_before.bottomRows(with_nan.rows() - 18));
  EXPECT_THROW(c.volume_cubic(too_few), InputError);
}

// The embedded default tongue (5,000 vertices, 8 seeds 0.5 mm below the dorsum), bone-heat
// weights on the default armature, and a 2 s, 100 Hz animation of the kind IK produces
// without volume preservation: every bone bends in the midsagittal plane and twists
// slightly (±20°, ±8°) and stretches ±20 %, out of phase. LBS then changes the volume by
// several per cent; the correction must hold |V/V0 − 1| ≤ 1 % on every frame while the
// virtual coils (the seeds, carried at their closest surface point) move ≤ 0.1 mm.
TEST(VolumeCorrectionTest, default_tongue_animation_holds_volume_within_one_percent) {
  const model::DefaultModel dm = model::make_default_model();
  const mesh::SurfaceMesh& tongue = dm.part("tongue");
  std::vector<mesh::Landmark> seeds;
  for (const model::Seed& s : dm.seeds) {
    if (s.role == model::SeedRole::tongue) {
      seeds.push_back({s.name, s.position});
    }
  }
  const Armature arm =
      build_armature(parse_armature_dot(dm.armature_dot, "default_armature.dot"), seeds);
  const SkinWeights w = bone_heat_weights(tongue, arm).weights;
  Eigen::MatrixX3d anchors(static_cast<Eigen::Index>(seeds.size()), 3);
  for (std::size_t k = 0; k < seeds.size(); ++k) {
    anchors.row(static_cast<Eigen::Index>(k)) = seeds[k].position.transpose();
  }
  const VolumeCorrector corrector(tongue, anchors);
  for (const mesh::SurfacePoint& a : corrector.anchors()) {
    EXPECT_LT(a.distance, 1e-3); // seeds are 0.5 mm below the surface
  }
  for (SkinningMethod method : {SkinningMethod::lbs, SkinningMethod::dqs}) {
    SkinningOptions so;
    so.method = method;
    Skinner skinner(arm, w, tongue.vertices, so);
    const int frames = 200;
    double worst_before = 0.0, worst_after = 0.0, worst_coil_mm = 0.0, worst_vertex_mm = 0.0;
    Eigen::MatrixX3d v;
    for (int f = 0; f < frames; ++f) {
      const double t = f / 100.0;
      Pose pose = rest_pose(arm);
      std::vector<Eigen::Matrix3d> delta(arm.bones.size());
      for (std::size_t b = 0; b < arm.bones.size(); ++b) {
        const Bone& bone = arm.bones[b];
        const double phase = 1.3 * double(b);
        const Eigen::Matrix3d local =
            (Eigen::AngleAxisd(20 * kPi / 180 * std::sin(2 * kPi * 1.1 * t + phase), Eigen::Vector3d::UnitY()) *
             Eigen::AngleAxisd(8 * kPi / 180 * std::sin(2 * kPi * 0.7 * t + 2 * phase), bone.rest_rotation.col(1)))
                .matrix();
        delta[b] = bone.parent < 0 ? local : Eigen::Matrix3d(delta[static_cast<std::size_t>(bone.parent)] * local);
        BoneState& s = pose.bones[b];
        s.head = bone.parent < 0 ? bone.head
                                 : posed_tail(arm.bones[static_cast<std::size_t>(bone.parent)],
                                              pose.bones[static_cast<std::size_t>(bone.parent)]);
        s.rotation = Eigen::Quaterniond(delta[b] * bone.rest_rotation);
        s.stretch = 1.0 + 0.2 * std::sin(2 * kPi * 1.7 * t + 0.7 * phase);
      }
      skinner.skin(pose, v);
      Eigen::MatrixX3d moves;
      const VolumeCorrectionFrame r = corrector.correct(v, moves);
      ASSERT_TRUE(r.converged) << to_string(method) << " frame " << f;
      worst_before = std::max(worst_before, std::abs(r.ratio_before - 1.0));
      worst_after = std::max(worst_after, std::abs(volume(tongue, v) / corrector.rest_volume_m3() - 1.0));
      worst_coil_mm = std::max(worst_coil_mm, r.max_coil_displacement_mm);
      worst_vertex_mm = std::max(worst_vertex_mm, r.max_vertex_displacement_mm);
    }
    EXPECT_GT(worst_before, 0.03) << to_string(method); // the animation does change the volume
    EXPECT_LE(worst_after, 0.01) << to_string(method);
    EXPECT_LE(worst_after, 1e-9) << to_string(method); // in fact exact
    EXPECT_LE(worst_coil_mm, 0.1) << to_string(method);
    EXPECT_LT(worst_vertex_mm, 10.0) << to_string(method);
    std::printf("[ %s ] worst |V/V0-1| before %.4f after %.2e, coil %.4f mm, vertex %.3f mm\n",
                std::string(to_string(method)).c_str(), worst_before, worst_after, worst_coil_mm,
                worst_vertex_mm);
  }
}

// The ArtiSynth tongue (370 vertices, coarse: edges of several mm), stretched 10 % along its
// length and compressed 5 % across: the correction restores V0 exactly, and three anchors
// on the dorsum (its highest vertices) stay fixed although their triangles are large.
TEST(VolumeCorrectionTest, artisynth_tongue_under_anisotropic_scale) {
  ARTIMATE_REQUIRE_SHARED_DATA(data);
  const mesh::SurfaceMesh rest = mesh::read_mesh(data / "models/artisynth/badintongue.obj").mesh;
  const Eigen::RowVector3d c = rest.vertices.colwise().mean();
  std::vector<Eigen::Index> order(static_cast<std::size_t>(rest.num_vertices()));
  for (std::size_t i = 0; i < order.size(); ++i) {
    order[i] = static_cast<Eigen::Index>(i);
  }
  const int up = 2; // z
  std::sort(order.begin(), order.end(),
            [&](Eigen::Index a, Eigen::Index b) { return rest.vertices(a, up) > rest.vertices(b, up); });
  Eigen::MatrixX3d anchors(3, 3);
  for (int k = 0; k < 3; ++k) {
    anchors.row(k) = rest.vertices.row(order[static_cast<std::size_t>(k) * 20]);
  }
  const VolumeCorrector corrector(rest, anchors);
  Eigen::MatrixX3d v = rest.vertices;
  v = (v.rowwise() - c) * Eigen::Vector3d(1.10, 0.95, 0.95).asDiagonal();
  v.rowwise() += c;
  const Eigen::MatrixX3d posed = v;
  Eigen::MatrixX3d moves;
  const VolumeCorrectionFrame f = corrector.correct(v, moves);
  ASSERT_TRUE(f.converged);
  EXPECT_NEAR(f.ratio_before, 1.10 * 0.95 * 0.95, 1e-12);
  EXPECT_NEAR(volume(rest, v) / mesh::signed_volume(rest), 1.0, 1e-9);
  EXPECT_EQ(f.max_coil_displacement_mm, 0.0);
  for (const mesh::SurfacePoint& a : corrector.anchors()) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Index i = rest.faces(a.face, k);
      EXPECT_EQ(v.row(i), posed.row(i));
    }
  }
  EXPECT_GT(f.max_vertex_displacement_mm, 0.0);
}

// The stage over an animation: α per frame, and the two clamped morph targets that a player
// (here rig::Poser, as glTF defines it) replays to the rest volume.
TEST(VolumeCorrectionTest, animation_stage_gives_morph_targets_that_replay_the_rest_volume) {
  const BentTube& t = bent_tube();
  SkinnedModel model;
  model.parts.push_back(t.rig.mesh);
  model.weights.emplace_back(t.weights);
  model.armature = t.rig.armature;
  model.animation.frame_rate_hz = 100.0;
  for (int f = 0; f < 12; ++f) {
    const double deg = 8.0 * f;
    const Eigen::Matrix3d r = Eigen::AngleAxisd(deg * kPi / 180, Eigen::Vector3d::UnitZ()).matrix();
    Pose p = rest_pose(t.rig.armature);
    p.bones[1] = test::moved_state(t.rig.armature.bones[1], r, t.rig.joint - r * t.rig.joint);
    p.bones[1].stretch = 1.0 + 0.02 * f - 0.1;
    model.animation.frames.push_back(p);
  }
  const AnimationVolumeCorrection c = correct_animation_volume(model, 0, tube_anchors());
  ASSERT_EQ(c.alpha_m.size(), 12u);
  EXPECT_EQ(c.summary.frames, 12);
  EXPECT_EQ(c.summary.frames_not_converged, 0);
  EXPECT_GT(c.summary.ratio_before_max - c.summary.ratio_before_min, 0.01); // the bend changes V
  model.morph_targets = c.morph_targets(0);
  ASSERT_EQ(model.morph_targets.size(), 2u);
  const double v0 = volume(t.rig.mesh, t.rig.mesh.vertices);
  Poser poser(model);
  Eigen::MatrixX3d posed;
  for (std::size_t f = 0; f < 12; ++f) {
    const double up = model.morph_targets[0].weights[f], down = model.morph_targets[1].weights[f];
    EXPECT_GE(up, 0.0);
    EXPECT_LE(up, 1.0);
    EXPECT_GE(down, 0.0);
    EXPECT_LE(down, 1.0);
    EXPECT_TRUE(up == 0.0 || down == 0.0);
    poser.pose(0, f, posed);
    EXPECT_NEAR(volume(t.rig.mesh, posed) / v0, 1.0, 1e-10) << f;
  }
  EXPECT_THROW(correct_animation_volume(model, 1, tube_anchors()), InputError);
}
