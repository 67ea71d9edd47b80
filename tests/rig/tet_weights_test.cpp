// Tests of rig/tet_weights.h: the tet Laplacian's linear precision, harmonic extension of
// linear data (exact), and the interior skin weights of a tetrahedralised tube.
#include "rig/tet_weights.h"

#include "core/error.h"
#include "mesh/tetrahedralize.h"
#include "rig/weights.h"

#include "mesh_helpers.h"
#include "rig_helpers.h"

#include <gtest/gtest.h>

#include <cmath>

namespace artimate {
namespace {

mesh::TetMesh sphere_tets() {
  mesh::TetrahedralizeOptions o;
  o.max_volume = 2e-8;
  return mesh::tetrahedralize(test::icosphere(2, 0.02), o);
}

TEST(TetWeightsTest, laplacian_rows_sum_to_zero_and_annihilate_linear_functions) {
  const mesh::TetMesh t = sphere_tets();
  ASSERT_GT(t.num_interior_vertices(), 0);
  const Eigen::SparseMatrix<double> l = rig::tet_laplacian(t);
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(t.num_vertices());
  EXPECT_LE((l * ones).cwiseAbs().maxCoeff(), 1e-14);
  const Eigen::VectorXd x = t.vertices * Eigen::Vector3d(1.0, -2.0, 0.5) + 0.3 * ones;
  const Eigen::VectorXd lx = l * x;
  const Eigen::Index ni = t.num_interior_vertices();
  EXPECT_LE(lx.tail(ni).cwiseAbs().maxCoeff(), 1e-14);
  // Symmetric to rounding (entries are summed in different orders), positive diagonal.
  const Eigen::MatrixXd dense(l);
  EXPECT_LE((dense - dense.transpose()).cwiseAbs().maxCoeff(), 1e-13 * dense.cwiseAbs().maxCoeff());
  for (Eigen::Index i = 0; i < l.rows(); ++i) {
    EXPECT_GT(l.coeff(i, i), 0.0);
  }
}

TEST(TetWeightsTest, harmonic_extension_reproduces_linear_data) {
  const mesh::TetMesh t = sphere_tets();
  const Eigen::Index ns = t.num_surface_vertices;
  Eigen::MatrixXd values(ns, 2);
  values.col(0) = t.vertices.topRows(ns) * Eigen::Vector3d(10, 0, 0) + Eigen::VectorXd::Constant(ns, 0.5);
  values.col(1) = t.vertices.topRows(ns) * Eigen::Vector3d(0, -3, 7);
  const Eigen::MatrixXd ext = rig::harmonic_extension(t, values);
  ASSERT_EQ(ext.rows(), t.num_vertices());
  EXPECT_EQ(ext.topRows(ns), values);
  for (Eigen::Index v = ns; v < t.num_vertices(); ++v) {
    EXPECT_NEAR(ext(v, 0), 10 * t.vertices(v, 0) + 0.5, 1e-12);
    EXPECT_NEAR(ext(v, 1), -3 * t.vertices(v, 1) + 7 * t.vertices(v, 2), 1e-12);
  }
}

TEST(TetWeightsTest, interior_weights_blend_along_the_tube) {
  const test::TubeRig rig = test::two_bone_tube();
  const rig::BoneHeatResult heat = rig::bone_heat_weights(rig.mesh, rig.armature);
  mesh::TetrahedralizeOptions o;
  o.max_volume = 2e-9;
  const mesh::TetMesh t = mesh::tetrahedralize(rig.mesh, o);
  ASSERT_GT(t.num_interior_vertices(), 0);
  const rig::SkinWeights w = rig::tet_weights(t, heat.weights);
  ASSERT_EQ(w.num_vertices(), t.num_vertices());
  EXPECT_EQ(w.num_bones, heat.weights.num_bones);
  EXPECT_NO_THROW(rig::require_valid_weights(w, t.num_vertices(), w.num_bones));
  for (Eigen::Index v = 0; v < t.num_surface_vertices; ++v) {
    EXPECT_EQ(w.vertices[static_cast<std::size_t>(v)].index, heat.weights.vertices[static_cast<std::size_t>(v)].index);
    EXPECT_EQ(w.vertices[static_cast<std::size_t>(v)].weight, heat.weights.vertices[static_cast<std::size_t>(v)].weight);
  }
  // The bone-1 weight grows along x through the interior as it does on the surface; near
  // each end the interior is bound to that end's bone.
  const Eigen::MatrixXd dense = w.dense();
  for (Eigen::Index v = t.num_surface_vertices; v < t.num_vertices(); ++v) {
    const double x = t.vertices(v, 0);
    EXPECT_LE(w.vertices[static_cast<std::size_t>(v)].count(), rig::kMaxInfluences);
    if (x < 0.008) {
      EXPECT_GT(dense(v, 0), 0.9) << "x = " << x;
    } else if (x > 0.052) {
      EXPECT_GT(dense(v, 1), 0.9) << "x = " << x;
    }
  }
}

TEST(TetWeightsTest, rejects_weights_that_do_not_fit) {
  const test::TubeRig rig = test::two_bone_tube();
  const rig::BoneHeatResult heat = rig::bone_heat_weights(rig.mesh, rig.armature);
  const mesh::TetMesh t = mesh::tetrahedralize(rig.mesh);
  rig::SkinWeights short_weights = heat.weights;
  short_weights.vertices.pop_back();
  const rig::SkinWeights copy = short_weights;
  EXPECT_THROW(rig::tet_weights(t, short_weights), InputError);
  EXPECT_EQ(short_weights.vertices.size(), copy.vertices.size());
  EXPECT_THROW(rig::harmonic_extension(t, Eigen::MatrixXd::Zero(3, 1)), InputError);
  Eigen::MatrixXd nan = Eigen::MatrixXd::Zero(t.num_surface_vertices, 1);
  nan(0, 0) = std::nan("");
  EXPECT_THROW(rig::harmonic_extension(t, nan), InputError);
  mesh::TetMesh broken = t;
  broken.tets(0, 0) = -1;
  EXPECT_THROW(rig::tet_weights(broken, heat.weights), InputError);
}

} // namespace
} // namespace artimate
