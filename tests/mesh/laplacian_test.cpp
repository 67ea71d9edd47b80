#include "mesh/laplacian.h"

#include "mesh/measures.h"
#include "mesh_helpers.h"

#include <gtest/gtest.h>

namespace artimate::mesh {
namespace {

TEST(LaplacianTest, rows_sum_to_zero_and_matrix_is_symmetric_psd) {
  const SurfaceMesh s = test::icosphere(2, 0.03);
  const CotangentLaplacian c = cotangent_laplacian(s.vertices, s.faces);
  const Eigen::SparseMatrix<double> l = c.matrix(s.num_vertices());
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(s.num_vertices());
  EXPECT_LT((l * ones).cwiseAbs().maxCoeff(), 1e-12);
  const Eigen::SparseMatrix<double> lt = l.transpose();
  EXPECT_LT((l - lt).norm(), 1e-12);
  // Dirichlet energy ½ xᵀ L x of the coordinate functions is ≥ 0.
  for (int k = 0; k < 3; ++k) {
    const Eigen::VectorXd x = s.vertices.col(k);
    EXPECT_GT(x.dot(l * x), 0.0);
  }
}

TEST(LaplacianTest, mixed_areas_add_up_to_the_surface_area) {
  for (const SurfaceMesh& s : {test::icosphere(2, 1.0), test::unit_cube(), test::torus(3, 1, 24, 12)}) {
    const CotangentLaplacian c = cotangent_laplacian(s.vertices, s.faces);
    EXPECT_NEAR(c.areas.sum(), surface_area(s), 1e-12 * surface_area(s)) << s.name;
    LaplacianOptions bary;
    bary.vertex_area = VertexArea::barycentric;
    EXPECT_NEAR(cotangent_laplacian(s.vertices, s.faces, bary).areas.sum(), surface_area(s),
                1e-12 * surface_area(s));
  }
}

TEST(LaplacianTest, mean_curvature_normal_of_a_sphere_is_two_over_r) {
  const double r = 0.025;
  const SurfaceMesh s = test::icosphere(4, r);
  const CotangentLaplacian c = cotangent_laplacian(s.vertices, s.faces);
  const Eigen::MatrixX3d lx = c.matrix(s.num_vertices()) * s.vertices;
  for (Eigen::Index i = 0; i < s.num_vertices(); ++i) {
    const double kn = lx.row(i).norm() / c.areas[i]; // |2 H n| = 2/r
    ASSERT_NEAR(kn * r, 2.0, 0.02) << i;
    // Pointing outward along the position (the Laplacian of x is −2H n, L being PSD: +).
    ASSERT_GT(lx.row(i).dot(s.vertices.row(i)), 0.0);
  }
}

TEST(LaplacianTest, flat_interior_vertices_have_zero_laplacian_of_position) {
  // A 3×3 vertex grid in the plane z = 0: the centre vertex's L x vanishes.
  std::vector<Eigen::Vector3d> v;
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 3; ++x) {
      v.emplace_back(x * 0.01, y * 0.013, 0.0);
    }
  }
  std::vector<Eigen::Vector3i> f;
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 2; ++x) {
      const int a = y * 3 + x;
      f.emplace_back(a, a + 1, a + 4);
      f.emplace_back(a, a + 4, a + 3);
    }
  }
  const SurfaceMesh m = test::make_mesh(v, f);
  const CotangentLaplacian c = cotangent_laplacian(m.vertices, m.faces);
  const Eigen::MatrixX3d lx = c.matrix(m.num_vertices()) * m.vertices;
  EXPECT_LT(lx.row(4).norm(), 1e-15);
}

TEST(LaplacianTest, degenerate_faces_are_left_out) {
  SurfaceMesh m = test::make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}, {1e-12, 1e-12, 0}},
                                  {{0, 1, 2}, {0, 1, 3}, {0, 0, 1}, {0, 1, 4}});
  const CotangentLaplacian exact = cotangent_laplacian(m.vertices, m.faces);
  EXPECT_EQ(exact.is_used_face, (std::vector<char>{1, 0, 0, 1}));
  LaplacianOptions o;
  o.degenerate_ratio = 1e-10;
  const CotangentLaplacian tol = cotangent_laplacian(m.vertices, m.faces, o);
  EXPECT_EQ(tol.is_used_face, (std::vector<char>{1, 0, 0, 0}));
  for (const auto& t : tol.triplets) {
    EXPECT_TRUE(std::isfinite(t.value()));
  }
}

} // namespace
} // namespace artimate::mesh
