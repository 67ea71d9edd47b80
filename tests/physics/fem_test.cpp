#include "physics/fem.h"

#include "core/error.h"
#include "mesh/tet_measures.h"
#include "physics/contact.h"
#include "physics_helpers.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SparseCore>

#include <cmath>
#include <functional>
#include <limits>

using namespace artimate;
using namespace artimate::physics;
using artimate::test::make_box;
using artimate::test::make_floor;
using artimate::test::nodes_at;

namespace {

const Eigen::Vector3d kCube(0.01, 0.01, 0.01); // 1 cm

Material material(MaterialModel m) {
  Material mat;
  mat.model = m;
  return mat;
}

Eigen::MatrixX3d perturbed(const mesh::TetMesh& m, double amount, unsigned seed) {
  std::srand(seed);
  return m.vertices + amount * Eigen::MatrixX3d::Random(m.num_vertices(), 3);
}

Eigen::VectorXd fd_gradient(const std::function<double(const Eigen::MatrixX3d&)>& f,
                            const Eigen::MatrixX3d& x, double h) {
  Eigen::VectorXd g(3 * x.rows());
  for (Eigen::Index i = 0; i < x.rows(); ++i)
    for (int a = 0; a < 3; ++a) {
      Eigen::MatrixX3d p = x, m = x;
      p(i, a) += h;
      m(i, a) -= h;
      g(3 * i + a) = (f(p) - f(m)) / (2 * h);
    }
  return g;
}

// Every boundary node fixed at its image under x ↦ A x + b.
FrameConstraints affine_boundary(const mesh::TetMesh& m, const Eigen::Matrix3d& A, const Eigen::Vector3d& b) {
  FrameConstraints fc;
  fc.fixed_positions.resize(m.num_surface_vertices, 3);
  for (Eigen::Index i = 0; i < m.num_surface_vertices; ++i) {
    fc.fixed_nodes.push_back(i);
    fc.fixed_positions.row(i) = (A * m.vertices.row(i).transpose() + b).transpose();
  }
  return fc;
}

} // namespace

TEST(FemTest, elastic_gradient_and_hessian_match_finite_differences) {
  const mesh::TetMesh box = make_box(kCube, 2, 2, 2);
  for (Formulation f : {Formulation::nodal_incompressibility, Formulation::linear_tet}) {
    for (MaterialModel mm : {MaterialModel::mooney_rivlin, MaterialModel::neo_hookean}) {
      FemOptions fo;
      fo.formulation = f;
      const TongueFem fem(box, material(mm), fo);
      const Eigen::MatrixX3d x = perturbed(box, 4e-4, 3);
      const double h = 1e-8;
      const Eigen::VectorXd g = fem.elastic_gradient(x);
      const Eigen::VectorXd gfd = fd_gradient([&](const Eigen::MatrixX3d& y) { return fem.elastic_energy(y); }, x, h);
      EXPECT_LT((g - gfd).norm(), 1e-6 * g.norm()) << to_string(f) << " " << to_string(mm);
      const Eigen::MatrixXd H = Eigen::MatrixXd(fem.elastic_hessian(x));
      Eigen::MatrixXd Hfd(H.rows(), H.cols());
      for (Eigen::Index i = 0; i < x.rows(); ++i)
        for (int a = 0; a < 3; ++a) {
          Eigen::MatrixX3d p = x, m = x;
          p(i, a) += h;
          m(i, a) -= h;
          Hfd.col(3 * i + a) = (fem.elastic_gradient(p) - fem.elastic_gradient(m)) / (2 * h);
        }
      EXPECT_LT((H - Hfd).norm(), 1e-5 * H.norm()) << to_string(f) << " " << to_string(mm);
      // The projected Hessian is positive semidefinite and symmetric.
      const Eigen::MatrixXd Hp = Eigen::MatrixXd(fem.elastic_hessian(x, true));
      EXPECT_LT((Hp - Hp.transpose()).norm(), 1e-12 * Hp.norm());
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Hp);
      EXPECT_GT(es.eigenvalues().minCoeff(), -1e-9 * es.eigenvalues().maxCoeff());
    }
  }
}

TEST(FemTest, contact_and_pull_derivatives_match_finite_differences) {
  const mesh::TetMesh box = make_box(kCube, 1, 1, 1);
  const Eigen::MatrixX3d x = perturbed(box, 1e-3, 5);
  std::vector<HalfSpace> hs;
  for (Eigen::Index i = 0; i < box.num_vertices(); ++i) {
    hs.push_back(HalfSpace{i, Eigen::Vector3d(0.005, 0.005, 0.005),
                           Eigen::Vector3d(1, 2, 3 - double(i)).normalized(), 1e-4});
  }
  const std::vector<Eigen::Index> pn = {0, 3, 5};
  const Eigen::MatrixX3d targets = Eigen::MatrixX3d::Random(3, 3) * 0.01;
  auto check = [&](const std::function<double(const Eigen::MatrixX3d&, Eigen::VectorXd*,
                                              std::vector<Eigen::Triplet<double>>*)>& e) {
    Eigen::VectorXd g = Eigen::VectorXd::Zero(3 * x.rows());
    std::vector<Eigen::Triplet<double>> t;
    e(x, &g, &t);
    const double h = 1e-7;
    const Eigen::VectorXd gfd = fd_gradient([&](const Eigen::MatrixX3d& y) { return e(y, nullptr, nullptr); }, x, h);
    EXPECT_LT((g - gfd).norm(), 1e-6 * g.norm());
    Eigen::SparseMatrix<double> H(3 * x.rows(), 3 * x.rows());
    H.setFromTriplets(t.begin(), t.end());
    for (Eigen::Index i = 0; i < x.rows(); ++i)
      for (int a = 0; a < 3; ++a) {
        Eigen::MatrixX3d p = x, m = x;
        p(i, a) += h;
        m(i, a) -= h;
        Eigen::VectorXd gp = Eigen::VectorXd::Zero(3 * x.rows()), gm = gp;
        e(p, &gp, nullptr);
        e(m, &gm, nullptr);
        EXPECT_LT((Eigen::VectorXd(H.col(3 * i + a)) - (gp - gm) / (2 * h)).norm(), 1e-5 * g.norm() + 1e-9);
      }
  };
  check([&](const Eigen::MatrixX3d& y, Eigen::VectorXd* g, std::vector<Eigen::Triplet<double>>* t) {
    return contact_penalty(y, hs, 1e4, g, t);
  });
  check([&](const Eigen::MatrixX3d& y, Eigen::VectorXd* g, std::vector<Eigen::Triplet<double>>* t) {
    return pull_energy(y, pn, targets, 30.0, g, t);
  });
}

TEST(FemTest, patch_test_reproduces_an_affine_displacement) {
  const mesh::TetMesh box = make_box(kCube, 3, 3, 3);
  ASSERT_GT(box.num_interior_vertices(), 0);
  Eigen::Matrix3d A;
  A << 1.1, 0.05, 0.0, -0.03, 0.95, 0.1, 0.02, 0.0, 0.97;
  const Eigen::Vector3d b(0.001, -0.002, 0.0005);
  for (Formulation f : {Formulation::nodal_incompressibility, Formulation::linear_tet}) {
    FemOptions fo;
    fo.formulation = f;
    const TongueFem fem(box, Material{}, fo);
    SolveOptions so;
    so.residual_tolerance = 1e-12;
    const SolveResult r = fem.solve(affine_boundary(box, A, b), box.vertices, so);
    ASSERT_TRUE(r.converged) << r.failure;
    EXPECT_EQ(r.load_steps, 1);
    for (Eigen::Index i = 0; i < box.num_vertices(); ++i) {
      const Eigen::Vector3d expected = A * box.vertices.row(i).transpose() + b;
      EXPECT_LT((r.positions.row(i).transpose() - expected).norm(), 1e-10) << "node " << i;
    }
    for (Eigen::Index t = 0; t < box.num_tets(); ++t) EXPECT_NEAR(r.tet_j(t), A.determinant(), 1e-9);
  }
}

TEST(FemTest, rigid_motion_has_zero_energy_and_stress) {
  const mesh::TetMesh box = make_box(kCube, 2, 2, 2);
  const TongueFem fem(box, Material{});
  const Eigen::Matrix3d R = Eigen::AngleAxisd(1.1, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  Eigen::MatrixX3d x = (box.vertices * R.transpose()).rowwise() + Eigen::RowVector3d(0.03, -0.01, 0.2);
  EXPECT_NEAR(fem.elastic_energy(x), 0.0, 1e-15);
  EXPECT_LT(fem.von_mises(x).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT(fem.elastic_gradient(x).norm(), 1e-10); // N; forces here are ~ μ h² = 0.05 N
  // And the solver keeps a rigidly moved body where its fixed nodes put it.
  const SolveResult r = fem.solve(affine_boundary(box, R, Eigen::Vector3d(0.03, -0.01, 0.2)), box.vertices);
  ASSERT_TRUE(r.converged) << r.failure;
  EXPECT_LT((r.positions - x).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_NEAR(r.elastic_energy_j, 0.0, 1e-15);
}

TEST(FemTest, rejects_bad_inputs) {
  const mesh::TetMesh box = make_box(kCube, 1, 1, 1);
  const TongueFem fem(box, Material{});
  const Eigen::MatrixX3d x = box.vertices;
  FrameConstraints fc;
  fc.fixed_nodes = {0, 1};
  fc.fixed_positions = x.topRows(1);
  EXPECT_THROW(fem.solve(fc, x), InputError); // rows ≠ nodes
  fc.fixed_positions = x.topRows(2);
  fc.fixed_nodes = {0, 99};
  EXPECT_THROW(fem.solve(fc, x), InputError); // out of range
  fc.fixed_nodes = {0, 0};
  EXPECT_THROW(fem.solve(fc, x), InputError); // repeated
  fc.fixed_nodes = {0, 1};
  fc.fixed_positions(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(fem.solve(fc, x), InputError); // not finite
  fc.fixed_positions = x.topRows(2);
  EXPECT_THROW(fem.solve(fc, x.topRows(3)), InputError); // wrong initial size
  Eigen::MatrixX3d inverted = x;
  inverted.col(2) *= -1.0;
  EXPECT_THROW(fem.solve(fc, inverted), InputError);
  FrameConstraints fo = fc;
  fo.obstacles.push_back(Obstacle{"palate", nullptr});
  EXPECT_THROW(fem.solve(fo, x), InputError);
  FrameConstraints fp = fc;
  fp.pull_nodes = {3};
  EXPECT_THROW(fem.solve(fp, x), InputError); // no target row
  fp.pull_targets = x.topRows(1);
  fp.pull_stiffness_n_per_m = -1;
  EXPECT_THROW(fem.solve(fp, x), InputError);
  SolveOptions so;
  so.max_newton_iterations = 0;
  EXPECT_THROW(fem.solve(fc, x, so), InputError);
  EXPECT_THROW(fem.elastic_energy(x.topRows(2)), InputError);
  // Bad meshes and materials.
  mesh::TetMesh bad = box;
  bad.tets(0, 0) = 1000;
  EXPECT_THROW(TongueFem(bad, Material{}), InputError);
  Material m;
  m.c10_pa = -1;
  EXPECT_THROW(TongueFem(box, m), InputError);
  // A valid call after the rejected ones still works.
  const SolveResult r = fem.solve(fc, x);
  EXPECT_TRUE(r.converged) << r.failure;
}

TEST(FemTest, surface_patch_selects_surface_nodes_within_radius) {
  const mesh::TetMesh box = make_box(kCube, 2, 2, 2);
  const auto patch = surface_patch(box, Eigen::Vector3d(0.005, 0.005, 0.0), 0.0051);
  // (0.005, 0.005, 0) and its 4 edge neighbours on the face z = 0; the centre is interior.
  EXPECT_EQ(patch.size(), 5u);
  for (Eigen::Index i : patch) EXPECT_LT(i, box.num_surface_vertices);
  EXPECT_TRUE(surface_patch(box, Eigen::Vector3d(1, 1, 1), 0.001).empty());
  EXPECT_THROW(surface_patch(box, Eigen::Vector3d::Zero(), -1.0), InputError);
}
