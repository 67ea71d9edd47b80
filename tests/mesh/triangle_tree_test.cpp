#include "mesh/triangle_tree.h"

#include "core/error.h"
#include "mesh_helpers.h"

#include <gtest/gtest.h>

#include <random>
#include <thread>

namespace artimate::mesh {
namespace {

using test::icosphere;
using test::open_box;
using test::point_triangle_distance;
using test::unit_cube;

TEST(TriangleTreeTest, triangle_regions_and_barycentric_weights) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  const TrianglePoint inside = closest_point_on_triangle({0.25, 0.25, 2.0}, a, b, c);
  EXPECT_EQ(inside.feature, TriangleFeature::face);
  EXPECT_NEAR((inside.point - Eigen::Vector3d(0.25, 0.25, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((inside.bary - Eigen::Vector3d(0.5, 0.25, 0.25)).norm(), 0.0, 1e-15);

  const TrianglePoint corner = closest_point_on_triangle({-1, -1, 0.5}, a, b, c);
  EXPECT_EQ(corner.feature, TriangleFeature::vertex_a);
  EXPECT_EQ(corner.bary, Eigen::Vector3d(1, 0, 0));

  const TrianglePoint edge = closest_point_on_triangle({0.5, -2, 0}, a, b, c);
  EXPECT_EQ(edge.feature, TriangleFeature::edge_ab);
  EXPECT_NEAR((edge.point - Eigen::Vector3d(0.5, 0, 0)).norm(), 0.0, 1e-15);

  const TrianglePoint hyp = closest_point_on_triangle({1, 1, 0}, a, b, c);
  EXPECT_EQ(hyp.feature, TriangleFeature::edge_bc);
  EXPECT_NEAR((hyp.point - Eigen::Vector3d(0.5, 0.5, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR(hyp.bary.sum(), 1.0, 1e-15);

  // A degenerate triangle (three collinear points) still gives a point on it.
  const TrianglePoint flat =
      closest_point_on_triangle({0.5, 1, 0}, a, b, Eigen::Vector3d(2, 0, 0));
  EXPECT_NEAR(flat.point.y(), 0.0, 1e-15);
  EXPECT_NEAR(flat.bary.sum(), 1.0, 1e-15);
}

TEST(TriangleTreeTest, tree_matches_brute_force_on_a_sphere) {
  const SurfaceMesh s = icosphere(3, 0.02);
  const TriangleTree tree(s.vertices, s.faces);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.04, 0.04);
  for (int q = 0; q < 500; ++q) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index f = 0; f < s.num_faces(); ++f) {
      best = std::min(best, point_triangle_distance(p, s.vertices.row(s.faces(f, 0)),
                                                    s.vertices.row(s.faces(f, 1)),
                                                    s.vertices.row(s.faces(f, 2))));
    }
    const SurfacePoint hit = tree.closest(p);
    ASSERT_NEAR(hit.distance, best, 1e-15);
    // The point is the blend of the face's corners by the barycentric weights.
    Eigen::Vector3d blend = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      blend += hit.bary[k] * s.vertices.row(s.faces(hit.face, k)).transpose();
    }
    ASSERT_NEAR((blend - hit.point).norm(), 0.0, 1e-15);
  }
}

TEST(TriangleTreeTest, signed_distance_of_a_cube_known_answers) {
  const SurfaceMesh cube = unit_cube();
  const SignedDistance sd(cube.vertices, cube.faces);
  EXPECT_NEAR(sd({0.5, 0.5, 0.5}), -0.5, 1e-15);
  EXPECT_NEAR(sd({0.5, 0.5, 0.9}), -0.1, 1e-15);
  EXPECT_NEAR(sd({0.5, 0.5, 1.3}), 0.3, 1e-15);
  // Beyond an edge and a corner the pseudo-normals still sign it outside.
  EXPECT_NEAR(sd({1.5, 0.5, 1.5}), std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(sd({2, 2, 2}), std::sqrt(3.0), 1e-15);
  // Just inside near a corner: negative.
  EXPECT_LT(sd({0.999, 0.999, 0.999}), 0.0);
  SurfacePoint s;
  sd({0.3, 0.2, 1.3}, &s);
  EXPECT_EQ(s.feature, TriangleFeature::face);
  EXPECT_NEAR((sd.pseudo_normal(s) - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-15);
}

TEST(TriangleTreeTest, signed_distance_sign_matches_inside_test_on_a_sphere) {
  const double r = 0.01;
  const SurfaceMesh s = icosphere(3, r);
  const SignedDistance sd(s.vertices, s.faces);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-2 * r, 2 * r);
  for (int q = 0; q < 400; ++q) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    SurfacePoint hit;
    const double d = sd(p, &hit);
    // Every feature's pseudo-normal is a unit vector (an uninitialised edge sum once gave
    // random signs in the shape measures).
    ASSERT_NEAR(sd.pseudo_normal(hit).norm(), 1.0, 1e-12);
    // The inscribed polyhedron lies within 1 % of the radius of the sphere: away from that
    // band the sign is the sphere's.
    if (std::abs(p.norm() - r) > 0.02 * r) {
      ASSERT_EQ(d < 0.0, p.norm() < r) << p.transpose();
    }
  }
}

TEST(TriangleTreeTest, open_shell_is_signed_by_its_face_normals) {
  const SurfaceMesh box = open_box(); // the unit cube without its top (z = 1)
  const SignedDistance sd(box.vertices, box.faces);
  EXPECT_LT(sd({0.5, 0.5, 0.1}), 0.0);
  EXPECT_GT(sd({0.5, 0.5, -0.1}), 0.0);
}

TEST(TriangleTreeTest, queries_from_several_threads_agree) {
  const SurfaceMesh s = icosphere(4, 1.0);
  const TriangleTree tree(s.vertices, s.faces);
  std::vector<Eigen::Vector3d> points;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2, 2);
  for (int i = 0; i < 2000; ++i) {
    points.emplace_back(u(rng), u(rng), u(rng));
  }
  std::vector<double> serial(points.size()), parallel(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    serial[i] = tree.closest(points[i]).distance;
  }
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (std::size_t i = static_cast<std::size_t>(t); i < points.size(); i += 4) {
        parallel[i] = tree.closest(points[i]).distance;
      }
    });
  }
  for (auto& t : threads) {
    t.join();
  }
  EXPECT_EQ(serial, parallel);
}

TEST(TriangleTreeTest, rejects_bad_surfaces) {
  const Eigen::MatrixX3d v = unit_cube().vertices;
  EXPECT_THROW(TriangleTree(v, Eigen::MatrixX3i(0, 3)), InputError);
  Eigen::MatrixX3i bad(1, 3);
  bad << 0, 1, 8;
  EXPECT_THROW(TriangleTree(v, bad), InputError);
  Eigen::MatrixX3d nan = v;
  nan(1, 0) = std::numeric_limits<double>::quiet_NaN();
  Eigen::MatrixX3i one(1, 3);
  one << 0, 1, 2;
  EXPECT_THROW(TriangleTree(nan, one), InputError);
  Eigen::MatrixX3i degenerate(1, 3);
  degenerate << 0, 0, 1;
  EXPECT_THROW(SignedDistance(v, degenerate), InputError);
  EXPECT_THROW(TriangleTree(v, degenerate), InputError);
}

} // namespace
} // namespace artimate::mesh
