// Tests of rig/tet_poser.h: the tet mesh's surface rows are exactly what rig::Poser gives the
// part, the interior follows the tet weights' skinning, and morph targets are carried inside
// by harmonic extension (exact for constant and linear displacements).
#include "rig/tet_poser.h"

#include "core/error.h"
#include "mesh/tetrahedralize.h"
#include "rig/poser.h"
#include "rig/tet_weights.h"
#include "rig/weights.h"

#include "rig_helpers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace artimate::rig {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Fixture {
  test::TubeRig rig = test::two_bone_tube();
  SkinnedModel model;
  mesh::TetMesh tets;
  SkinWeights tet_weights;

  Fixture() {
    const BoneHeatResult heat = bone_heat_weights(rig.mesh, rig.armature);
    model.parts.push_back(rig.mesh);
    model.weights.emplace_back(heat.weights);
    model.armature = rig.armature;
    model.animation.frame_rate_hz = 50.0;
    for (int f = 0; f < 4; ++f) {
      const Eigen::Matrix3d r = Eigen::AngleAxisd(10.0 * f * kPi / 180, Eigen::Vector3d::UnitZ()).matrix();
      Pose p = rest_pose(rig.armature);
      p.bones[1] = test::moved_state(rig.armature.bones[1], r, rig.joint - r * rig.joint);
      model.animation.frames.push_back(p);
    }
    mesh::TetrahedralizeOptions o;
    o.max_volume = 2e-9;
    tets = mesh::tetrahedralize(rig.mesh, o);
    tet_weights = rig::tet_weights(tets, heat.weights);
  }

  /// A morph target of the part: displacement(x) per rest vertex, with weights per frame.
  void add_morph(const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& d, std::vector<double> w) {
    SkinnedModel::MorphTarget t;
    t.name = "m" + std::to_string(model.morph_targets.size());
    t.part = 0;
    t.displacements.resize(rig.mesh.num_vertices(), 3);
    for (Eigen::Index v = 0; v < rig.mesh.num_vertices(); ++v) {
      t.displacements.row(v) = d(rig.mesh.vertices.row(v).transpose()).transpose();
    }
    t.weights = std::move(w);
    model.morph_targets.push_back(std::move(t));
  }
};

TEST(TetPoserTest, surface_rows_equal_the_posers_and_the_interior_is_skinned_by_the_tet_weights) {
  Fixture fx;
  ASSERT_GT(fx.tets.num_interior_vertices(), 0);
  TetPoser tp(fx.model, 0, fx.tets, fx.tet_weights);
  Poser surface(fx.model);
  Skinner interior(fx.model.armature, fx.tet_weights, fx.tets.vertices);
  Eigen::MatrixX3d x, s, ref;
  for (std::size_t f = 0; f < 4; ++f) {
    tp.pose(f, x);
    surface.pose(0, f, s);
    ASSERT_EQ(x.rows(), fx.tets.num_vertices());
    EXPECT_EQ(x.topRows(fx.tets.num_surface_vertices), s) << f;
    interior.skin(fx.model.animation.frames[f], ref);
    EXPECT_LE((x - ref).cwiseAbs().maxCoeff(), 1e-15) << f;
  }
  EXPECT_TRUE(tp.morph_displacements().empty());
  EXPECT_EQ(tp.num_frames(), 4u);
}

TEST(TetPoserTest, constant_and_linear_morph_targets_are_carried_inside_exactly) {
  Fixture fx;
  const Eigen::Vector3d shift(0.5e-3, -0.2e-3, 0.1e-3);
  fx.add_morph([&](const Eigen::Vector3d&) { return shift; }, {0.0, 1.0, 0.5, 0.25});
  // A linear field (a small shear): harmonic extension reproduces it (linear precision).
  fx.add_morph([](const Eigen::Vector3d& p) { return Eigen::Vector3d(0.02 * p.y(), 0.0, -0.01 * p.x()); },
               {1.0, 0.0, 1.0, 0.0});
  TetPoser tp(fx.model, 0, fx.tets, fx.tet_weights);
  ASSERT_EQ(tp.morph_displacements().size(), 2u);
  const Eigen::MatrixX3d& d0 = tp.morph_displacements()[0];
  const Eigen::MatrixX3d& d1 = tp.morph_displacements()[1];
  for (Eigen::Index v = 0; v < fx.tets.num_vertices(); ++v) {
    const Eigen::Vector3d p = fx.tets.vertices.row(v).transpose();
    EXPECT_LE((d0.row(v).transpose() - shift).norm(), 1e-15) << v;
    EXPECT_LE((d1.row(v).transpose() - Eigen::Vector3d(0.02 * p.y(), 0.0, -0.01 * p.x())).norm(), 1e-15) << v;
  }
  // At frame 0 (bones at rest) the tets are the rest tets plus 0·shift + 1·shear.
  Eigen::MatrixX3d x;
  tp.pose(0, x);
  EXPECT_LE((x - (fx.tets.vertices + d1)).cwiseAbs().maxCoeff(), 1e-15);
  // Every frame: the surface rows are the surface Poser's, morphs included.
  Poser surface(fx.model);
  Eigen::MatrixX3d s;
  for (std::size_t f = 0; f < 4; ++f) {
    tp.pose(f, x);
    surface.pose(0, f, s);
    EXPECT_LE((x.topRows(fx.tets.num_surface_vertices) - s).cwiseAbs().maxCoeff(), 1e-15) << f;
  }
  // The caller's own pose and weights.
  tp.pose(rest_pose(fx.model.armature), {2.0, 0.0}, x);
  EXPECT_LE((x - (fx.tets.vertices.rowwise() + 2.0 * shift.transpose())).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_THROW(tp.pose(rest_pose(fx.model.armature), {1.0}, x), InputError);
}

TEST(TetPoserTest, rejects_tets_and_weights_of_another_part) {
  Fixture fx;
  mesh::TetMesh other = fx.tets;
  other.vertices(0, 0) += 1e-3;
  EXPECT_THROW(TetPoser(fx.model, 0, other, fx.tet_weights), InputError);
  SkinWeights short_weights = fx.tet_weights;
  short_weights.vertices.pop_back();
  EXPECT_THROW(TetPoser(fx.model, 0, fx.tets, short_weights), InputError);
  EXPECT_THROW(TetPoser(fx.model, 1, fx.tets, fx.tet_weights), InputError);
  SkinnedModel unweighted = fx.model;
  unweighted.weights[0].reset();
  EXPECT_THROW(TetPoser(unweighted, 0, fx.tets, fx.tet_weights), InputError);
}

} // namespace
} // namespace artimate::rig
