#include "core/error.h"
#include "mesh/check.h"
#include "mesh/decimate.h"
#include "mesh/measures.h"
#include "mesh_helpers.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <array>
#include <limits>
#include <map>
#include <vector>

using namespace artimate;
using namespace artimate::mesh;
using artimate::test::icosphere;
using artimate::test::make_mesh;
using artimate::test::point_triangle_distance;

namespace {

/// Axis-aligned box [0, sx]×[0, sy]×[0, sz], each side an nx×ny (...) grid of squares split
/// into two triangles, outward: flat regions with many collapsible vertices.
SurfaceMesh grid_box(double sx, double sy, double sz, int nx, int ny, int nz) {
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> f;
  std::map<std::array<long, 3>, int> index;
  auto vertex = [&](const Eigen::Vector3d& p) {
    const std::array<long, 3> key = {std::lround(p.x() * 1e9), std::lround(p.y() * 1e9),
                                     std::lround(p.z() * 1e9)};
    auto it = index.find(key);
    if (it != index.end()) {
      return it->second;
    }
    v.push_back(p);
    index.emplace(key, int(v.size()) - 1);
    return int(v.size()) - 1;
  };
  const Eigen::Vector3d size(sx, sy, sz);
  const int n[3] = {nx, ny, nz};
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, w = (axis + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      for (int i = 0; i < n[u]; ++i) {
        for (int j = 0; j < n[w]; ++j) {
          auto corner = [&](int di, int dj) {
            Eigen::Vector3d p;
            p[axis] = side * size[axis];
            p[u] = size[u] * double(i + di) / n[u];
            p[w] = size[w] * double(j + dj) / n[w];
            return vertex(p);
          };
          const int a = corner(0, 0), b = corner(1, 0), c = corner(1, 1), d = corner(0, 1);
          if (side == 1) {
            f.emplace_back(a, b, c);
            f.emplace_back(a, c, d);
          } else {
            f.emplace_back(a, c, b);
            f.emplace_back(a, d, c);
          }
        }
      }
    }
  }
  return make_mesh(v, f, "grid box");
}

/// A prism over an irregular, sharp ten-point star (outer radius 1, inner 0.25), with a
/// centre vertex fanning its top (z = 0.5) and bottom (z = 0). No boundary vertex of the
/// star sees the whole star, so every zero-error collapse (a centre onto a star vertex,
/// within the flat top or bottom) folds a triangle over.
SurfaceMesh star_prism() {
  const double pi = 3.14159265358979323846;
  const int k = 10;
  std::vector<Eigen::Vector3d> v;
  for (int level = 0; level < 2; ++level) {
    for (int i = 0; i < k; ++i) {
      const double r = (i % 2 == 0 ? 1.0 : 0.25) * (1.0 + 0.03 * std::sin(3.0 * i));
      const double a = 2.0 * pi * i / k + 0.02 * std::cos(5.0 * i);
      v.emplace_back(r * std::cos(a), r * std::sin(a), 0.5 * level);
    }
  }
  v.emplace_back(0.013, -0.008, 0.0); // bottom centre, 2k
  v.emplace_back(0.011, 0.009, 0.5);  // top centre, 2k + 1
  std::vector<Eigen::Vector3i> f;
  for (int i = 0; i < k; ++i) {
    const int j = (i + 1) % k;
    f.emplace_back(2 * k + 1, k + i, k + j); // top, +z
    f.emplace_back(2 * k, j, i);             // bottom, −z
    f.emplace_back(i, j, k + j);             // side
    f.emplace_back(i, k + j, k + i);
  }
  return make_mesh(v, f, "star prism");
}

/// Faces of `m` lying in the plane z = `z` whose normal's z has the sign opposite to
/// `outward` (+1 on the top, −1 on the bottom): faces turned over.
int turned_over_at(const SurfaceMesh& m, double z, double outward) {
  int count = 0;
  for (Eigen::Index f = 0; f < m.num_faces(); ++f) {
    const Eigen::Vector3d a = m.vertices.row(m.faces(f, 0)), b = m.vertices.row(m.faces(f, 1)),
                          c = m.vertices.row(m.faces(f, 2));
    if (std::abs(a.z() - z) < 1e-12 && std::abs(b.z() - z) < 1e-12 && std::abs(c.z() - z) < 1e-12 &&
        outward * (b - a).cross(c - a).z() < 0.0) {
      ++count;
    }
  }
  return count;
}

int turned_over(const SurfaceMesh& m) {
  return turned_over_at(m, 0.5, 1.0) + turned_over_at(m, 0.0, -1.0);
}

DecimateOptions to_faces(Eigen::Index n) {
  DecimateOptions o;
  o.target_faces = n;
  return o;
}

} // namespace

TEST(DecimateTest, sphere_stays_closed_manifold_and_near_the_sphere) {
  const double r = 0.03; // 30 mm, metres
  const SurfaceMesh sphere = icosphere(5, r); // 20480 faces, 10242 vertices
  const DecimateResult d = decimate(sphere.vertices, sphere.faces, to_faces(1000));
  EXPECT_EQ(d.input_faces, 20480);
  EXPECT_EQ(d.target_faces, 1000);
  EXPECT_EQ(d.stopped_by, DecimateStop::target_reached);
  // A closed surface loses two faces per collapse.
  EXPECT_GE(d.mesh.num_faces(), 999);
  EXPECT_LE(d.mesh.num_faces(), 1000);
  EXPECT_EQ(d.input_faces - d.mesh.num_faces(), 2 * d.collapses);
  const MeshCheck check = check_mesh(d.mesh);
  EXPECT_TRUE(check.is_ok()) << check.summary;
  EXPECT_EQ(genus(d.mesh), 0);
  // Half-edge collapses keep a subset of the vertices: all still on the sphere.
  for (Eigen::Index v = 0; v < d.mesh.num_vertices(); ++v) {
    EXPECT_NEAR(d.mesh.vertices.row(v).norm(), r, 1e-15);
  }
  // Hausdorff distance to the sphere. Output → sphere: the deepest point of a face is its
  // closest point to the centre (all corners lie on the sphere). Sphere → output: sampled at
  // the 10242 input vertices. 1000 faces of a 30 mm sphere have edges of about 5 mm, whose
  // sagitta is about 0.15 mm.
  double out_to_sphere = 0.0;
  for (Eigen::Index f = 0; f < d.mesh.num_faces(); ++f) {
    const double depth = r - point_triangle_distance(Eigen::Vector3d::Zero(),
                                                     d.mesh.vertices.row(d.mesh.faces(f, 0)),
                                                     d.mesh.vertices.row(d.mesh.faces(f, 1)),
                                                     d.mesh.vertices.row(d.mesh.faces(f, 2)));
    out_to_sphere = std::max(out_to_sphere, depth);
  }
  double sphere_to_out = 0.0;
  for (Eigen::Index v = 0; v < sphere.num_vertices(); ++v) {
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index f = 0; f < d.mesh.num_faces(); ++f) {
      best = std::min(best, point_triangle_distance(sphere.vertices.row(v),
                                                    d.mesh.vertices.row(d.mesh.faces(f, 0)),
                                                    d.mesh.vertices.row(d.mesh.faces(f, 1)),
                                                    d.mesh.vertices.row(d.mesh.faces(f, 2))));
    }
    sphere_to_out = std::max(sphere_to_out, best);
  }
  EXPECT_LT(out_to_sphere, 0.5e-3);
  EXPECT_LT(sphere_to_out, 0.5e-3);
  EXPECT_GT(out_to_sphere, 0.05e-3); // it did coarsen
  // Volume within 3 % of the ball's (an inscribed polyhedron is smaller).
  const double ball = 4.0 / 3.0 * 3.14159265358979323846 * r * r * r;
  EXPECT_LT(signed_volume(d.mesh), ball);
  EXPECT_GT(signed_volume(d.mesh), 0.97 * ball);
}

TEST(DecimateTest, ratio_sets_the_target) {
  const SurfaceMesh sphere = icosphere(3); // 1280 faces
  DecimateOptions o;
  o.ratio = 0.25;
  const DecimateResult d = decimate(sphere.vertices, sphere.faces, o);
  EXPECT_EQ(d.target_faces, 320);
  EXPECT_LE(d.mesh.num_faces(), 320);
  EXPECT_GE(d.mesh.num_faces(), 319);
  // A target at or above the input's face count leaves the surface as it is.
  o.ratio = 1.0;
  const DecimateResult same = decimate(sphere.vertices, sphere.faces, o);
  EXPECT_EQ(same.collapses, 0);
  EXPECT_EQ(same.stopped_by, DecimateStop::target_reached);
  EXPECT_EQ(same.mesh.faces, sphere.faces);
  EXPECT_EQ(same.mesh.vertices, sphere.vertices);
}

TEST(DecimateTest, flat_regions_collapse_to_the_corners) {
  // 6 sides × 8×8 squares × 2 = 768 faces; every vertex but the corners lies on flat sides
  // or straight edges, so collapses cost nothing until the 8 corners are left.
  const SurfaceMesh box = grid_box(1.0, 1.0, 1.0, 8, 8, 8);
  ASSERT_EQ(box.num_faces(), 768);
  DecimateOptions o = to_faces(12);
  o.max_aspect_ratio.reset(); // the cube's final triangles are fine; no need for the guard
  const DecimateResult d = decimate(box.vertices, box.faces, o);
  EXPECT_EQ(d.mesh.num_faces(), 12);
  EXPECT_EQ(d.mesh.num_vertices(), 8);
  for (Eigen::Index v = 0; v < d.mesh.num_vertices(); ++v) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_TRUE(d.mesh.vertices(v, c) == 0.0 || d.mesh.vertices(v, c) == 1.0);
    }
  }
  EXPECT_NEAR(signed_volume(d.mesh), 1.0, 1e-12);
  EXPECT_TRUE(check_mesh(d.mesh).is_ok());
}

TEST(DecimateTest, normal_guard_stops_folds) {
  const SurfaceMesh star = star_prism();
  ASSERT_TRUE(check_mesh(star).is_ok()) << check_mesh(star).summary;
  ASSERT_EQ(turned_over(star), 0);
  DecimateOptions o = to_faces(star.num_faces() - 2); // one collapse
  o.max_aspect_ratio.reset();
  // Without the guard, the cheapest collapse folds the flat top or bottom over itself.
  o.max_normal_deviation_deg.reset();
  const DecimateResult folded = decimate(star.vertices, star.faces, o);
  EXPECT_EQ(folded.collapses, 1);
  EXPECT_GT(turned_over(folded.mesh), 0);
  EXPECT_FALSE(check_mesh(folded.mesh).is_ok());
  // With it, no face turns over, and the result is a valid closed surface.
  o.max_normal_deviation_deg = 45.0;
  const DecimateResult guarded = decimate(star.vertices, star.faces, o);
  EXPECT_EQ(turned_over(guarded.mesh), 0);
  const MeshCheck check = check_mesh(guarded.mesh);
  EXPECT_TRUE(check.is_ok()) << check.summary;
}

TEST(DecimateTest, a_tight_normal_guard_stops_the_decimation_and_says_so) {
  // Neighbouring faces of this sphere differ by about 7°: with a 2° guard, few collapses
  // are allowed, and the decimation ends far above the target.
  const SurfaceMesh sphere = icosphere(3); // 1280 faces
  DecimateOptions o = to_faces(100);
  o.max_normal_deviation_deg = 2.0;
  o.max_aspect_ratio.reset();
  const DecimateResult stopped = decimate(sphere.vertices, sphere.faces, o);
  EXPECT_EQ(stopped.stopped_by, DecimateStop::no_legal_collapse);
  EXPECT_GT(stopped.mesh.num_faces(), 100);
  EXPECT_GT(stopped.blocked.by_normal, 0);
  EXPECT_EQ(stopped.blocked.legal, 0);
  EXPECT_TRUE(check_mesh(stopped.mesh).is_ok());
}

TEST(DecimateTest, aspect_guard_bounds_the_worst_triangle) {
  // A 10 × 1 × 1 bar: its flat sides collapse into slivers unless the guard refuses them.
  const SurfaceMesh bar = grid_box(10.0, 1.0, 1.0, 40, 4, 4);
  const TriangleQuality before = triangle_quality(bar.vertices, bar.faces);
  ASSERT_LT(before.aspect_max, 4.0);
  DecimateOptions o = to_faces(12);
  o.max_aspect_ratio.reset();
  const DecimateResult free = decimate(bar.vertices, bar.faces, o);
  EXPECT_GT(triangle_quality(free.mesh.vertices, free.mesh.faces).aspect_max, 8.0);
  o.max_aspect_ratio = 4.0;
  const DecimateResult guarded = decimate(bar.vertices, bar.faces, o);
  const TriangleQuality after = triangle_quality(guarded.mesh.vertices, guarded.mesh.faces);
  EXPECT_LE(after.aspect_max, 4.0 * (1.0 + 1e-6)); // the module compares in float
  EXPECT_EQ(guarded.stopped_by, DecimateStop::no_legal_collapse);
  EXPECT_GT(guarded.blocked.by_aspect, 0);
  EXPECT_LT(guarded.mesh.num_faces(), bar.num_faces() / 2);
  EXPECT_TRUE(check_mesh(guarded.mesh).is_ok());
}

TEST(DecimateTest, vtk_method_reaches_the_target) {
  const SurfaceMesh sphere = icosphere(4, 0.03); // 5120 faces
  DecimateOptions o = to_faces(500);
  o.method = DecimationMethod::vtk;
  const DecimateResult d = decimate(sphere.vertices, sphere.faces, o);
  EXPECT_NEAR(double(d.mesh.num_faces()), 500.0, 10.0);
  EXPECT_TRUE(check_mesh(d.mesh).is_closed);
  EXPECT_EQ(d.blocked.by_topology + d.blocked.by_normal + d.blocked.by_aspect, 0);
}

TEST(DecimateTest, triangle_quality_known_answers) {
  // Equilateral: 60°, aspect 2/√3; right isosceles: 45°, aspect 2.
  const SurfaceMesh m = make_mesh({{0, 0, 0}, {1, 0, 0}, {0.5, std::sqrt(3.0) / 2, 0}, {0, 1, 0}},
                                  {{0, 1, 2}, {0, 1, 3}}, "two");
  const TriangleQuality q = triangle_quality(m.vertices, m.faces);
  EXPECT_NEAR(q.min_angle_deg, 45.0, 1e-12);
  EXPECT_NEAR(q.aspect_max, 2.0, 1e-12);
  EXPECT_EQ(q.below_20_deg, 0);
  const SurfaceMesh eq = make_mesh({{0, 0, 0}, {1, 0, 0}, {0.5, std::sqrt(3.0) / 2, 0}}, {{0, 1, 2}}, "eq");
  EXPECT_NEAR(triangle_quality(eq.vertices, eq.faces).aspect_max, 2.0 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(triangle_quality(eq.vertices, eq.faces).min_angle_deg, 60.0, 1e-12);
}

TEST(DecimateTest, rejects_bad_input_and_leaves_it_unchanged) {
  const SurfaceMesh sphere = icosphere(2);
  const SurfaceMesh copy = sphere;
  auto bad = [&](DecimateOptions o) {
    EXPECT_THROW(decimate(sphere.vertices, sphere.faces, o), InputError);
  };
  bad(DecimateOptions{}); // no target
  DecimateOptions both = to_faces(10);
  both.ratio = 0.5;
  bad(both);
  bad(to_faces(0));
  for (double r : {0.0, -0.5, 1.5, std::nan("")}) {
    DecimateOptions o;
    o.ratio = r;
    bad(o);
  }
  for (double deg : {0.0, 180.0, 200.0}) {
    DecimateOptions o = to_faces(10);
    o.max_normal_deviation_deg = deg;
    bad(o);
  }
  for (double a : {1.0, 1.15, std::numeric_limits<double>::infinity()}) {
    DecimateOptions o = to_faces(10);
    o.max_aspect_ratio = a;
    bad(o);
  }
  EXPECT_EQ(sphere.vertices, copy.vertices);
  EXPECT_EQ(sphere.faces, copy.faces);

  auto bad_mesh = [&](const Eigen::MatrixX3d& v, const Eigen::MatrixX3i& f, const char* what) {
    try {
      decimate(v, f, to_faces(4));
      ADD_FAILURE() << "no error for " << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  bad_mesh(sphere.vertices, Eigen::MatrixX3i(0, 3), "no faces");
  Eigen::MatrixX3i out_of_range = sphere.faces;
  out_of_range(3, 1) = int(sphere.num_vertices());
  bad_mesh(sphere.vertices, out_of_range, "face 3");
  Eigen::MatrixX3d nan = sphere.vertices;
  nan(5, 2) = std::nan("");
  bad_mesh(nan, sphere.faces, "vertex 5");
  Eigen::MatrixX3i repeated = sphere.faces;
  repeated(7, 2) = repeated(7, 0);
  bad_mesh(sphere.vertices, repeated, "face 7 repeats a vertex");
  // Three faces on one edge; a face turned over.
  Eigen::MatrixX3i three(sphere.num_faces() + 1, 3);
  int other = 0;
  while (other == sphere.faces(0, 0) || other == sphere.faces(0, 1) || other == sphere.faces(0, 2)) {
    ++other;
  }
  three << sphere.faces, sphere.faces(0, 0), sphere.faces(0, 1), other;
  bad_mesh(sphere.vertices, three, "three or more faces");
  Eigen::MatrixX3i flipped = sphere.faces;
  std::swap(flipped(9, 0), flipped(9, 1));
  bad_mesh(sphere.vertices, flipped, "inconsistent orientation");
  // VTK needs no manifold input, but still well-formed input.
  DecimateOptions v = to_faces(4);
  v.method = DecimationMethod::vtk;
  EXPECT_THROW(decimate(sphere.vertices, out_of_range, v), InputError);
}

TEST(DecimateTest, method_names) {
  EXPECT_EQ(to_string(DecimationMethod::openmesh), "openmesh");
  EXPECT_EQ(decimation_method_from_string("vtk"), DecimationMethod::vtk);
  EXPECT_THROW(decimation_method_from_string("pmp"), InputError);
  EXPECT_EQ(to_string(DecimateStop::no_legal_collapse), "no legal collapse");
}
