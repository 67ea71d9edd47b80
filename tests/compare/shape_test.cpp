// Shape measures on meshes whose answers are known by construction: an extruded slab with
// a chosen dorsum profile (grooved, convex, pushed out on one side), a sphere, the default
// tongue (left–right symmetric by construction).
#include "compare/shape.h"

#include "core/error.h"
#include "mesh/measures.h"
#include "mesh_helpers.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <functional>
#include <limits>

namespace artimate::compare {
namespace {

// A slab extruded along +x over [0, length]: its cross-section (y = lateral u, z = up) has a
// flat bottom at z = 0 between u = ±half_width and a top z = top(u) sampled at `columns`
// lateral positions (symmetric about u = 0, including 0 and ±half_width). Closed and
// outward-oriented. Vertices: ring r (x = r·length/(rings−1)), bottoms then tops per column.
struct Slab {
  mesh::SurfaceMesh mesh;
  std::vector<double> columns;
  int rings = 0;
};

Slab make_slab(const std::vector<double>& columns, const std::function<double(double)>& top,
               double length = 0.04, int rings = 9) {
  Slab s;
  s.columns = columns;
  s.rings = rings;
  const int k = static_cast<int>(columns.size());
  const int per_ring = 2 * k;
  s.mesh.name = "slab";
  s.mesh.vertices.resize(rings * per_ring, 3);
  auto bottom = [&](int r, int c) { return r * per_ring + c; };
  auto topv = [&](int r, int c) { return r * per_ring + k + c; };
  for (int r = 0; r < rings; ++r) {
    const double x = length * r / (rings - 1);
    for (int c = 0; c < k; ++c) {
      s.mesh.vertices.row(bottom(r, c)) << x, columns[c], 0.0;
      s.mesh.vertices.row(topv(r, c)) << x, columns[c], top(columns[c]);
    }
  }
  // Ring order: bottoms from −w to +w, then tops from +w to −w (counter-clockwise about +x).
  std::vector<int> ring;
  for (int c = 0; c < k; ++c) ring.push_back(c);
  for (int c = k - 1; c >= 0; --c) ring.push_back(k + c);
  std::vector<Eigen::Vector3i> faces;
  auto quad = [&](int a, int b, int c, int d) {
    faces.emplace_back(a, b, c);
    faces.emplace_back(a, c, d);
  };
  for (int r = 0; r + 1 < rings; ++r) {
    for (std::size_t j = 0; j < ring.size(); ++j) {
      const int a = ring[j], b = ring[(j + 1) % ring.size()];
      quad(r * per_ring + a, r * per_ring + b, (r + 1) * per_ring + b, (r + 1) * per_ring + a);
    }
  }
  for (int c = 0; c + 1 < k; ++c) {
    const int e = rings - 1;
    quad(bottom(e, c), bottom(e, c + 1), topv(e, c + 1), topv(e, c)); // +x cap
    quad(bottom(0, c), topv(0, c), topv(0, c + 1), bottom(0, c + 1)); // −x cap
  }
  s.mesh.faces.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f) {
    s.mesh.faces.row(static_cast<Eigen::Index>(f)) = faces[f].transpose();
  }
  return s;
}

constexpr double kW = 0.02;  // half width, m
constexpr double kH = 0.01;  // height of the flat top, m
constexpr double kA = 0.01;  // groove half width, m
constexpr double kG = 0.003; // groove depth, m

std::vector<double> symmetric_columns() {
  // Symmetric by construction: each negative column is the exact negation of a positive one.
  const std::vector<double> pos = {0.0025, 0.005, 0.0075, 0.01, 0.0125, 0.015, 0.0175, 0.02};
  std::vector<double> c;
  for (auto it = pos.rbegin(); it != pos.rend(); ++it) c.push_back(-*it);
  c.push_back(0.0);
  for (double p : pos) c.push_back(p);
  return c;
}

// V-shaped groove: kG deep at the midline, rising linearly to the flat top at |u| = kA.
double grooved_top(double u) { return kH - kG * std::max(0.0, 1.0 - std::abs(u) / kA); }

MidsagittalPlane y0_plane() { return MidsagittalPlane{}; }

ShapeOptions given_plane() {
  ShapeOptions o;
  o.plane = y0_plane();
  return o;
}

TEST(ShapeTest, slab_is_closed_and_outward) {
  const Slab s = make_slab(symmetric_columns(), grooved_top);
  const double expected = 0.04 * (2 * kW * kH - kA * kG); // box minus the V groove
  EXPECT_NEAR(mesh::signed_volume(s.mesh), expected, 1e-12);
}

TEST(ShapeTest, asymmetry_of_mirror_symmetric_mesh_is_zero) {
  const Slab s = make_slab(symmetric_columns(), grooved_top);
  const Eigen::VectorXd a = asymmetry_mm(s.mesh.vertices, s.mesh.faces, y0_plane());
  ASSERT_EQ(a.size(), s.mesh.num_vertices());
  EXPECT_LT(a.cwiseAbs().maxCoeff(), 1e-9);

  const mesh::SurfaceMesh sphere = test::icosphere(3, 0.01);
  const Eigen::VectorXd b = asymmetry_mm(sphere.vertices, sphere.faces, y0_plane());
  EXPECT_LT(b.cwiseAbs().maxCoeff(), 1e-9);
}

TEST(ShapeTest, asymmetry_of_pushed_side_is_the_push) {
  const double d = 0.0015; // m
  Slab s = make_slab(symmetric_columns(), grooved_top);
  for (Eigen::Index i = 0; i < s.mesh.num_vertices(); ++i) {
    if (s.mesh.vertices(i, 1) == kW) {
      s.mesh.vertices(i, 1) = kW + d; // left wall pushed out by d
    }
  }
  const ShapeReference ref(s.mesh, given_plane());
  const ShapeFrame f = shape_measures(ref, s.mesh.vertices);
  int pushed = 0, opposite = 0;
  for (Eigen::Index i = 0; i < s.mesh.num_vertices(); ++i) {
    const double y = s.mesh.vertices(i, 1);
    if (y == kW + d) {
      EXPECT_NEAR(f.asymmetry_mm[i], 1e3 * d, 1e-9) << "vertex " << i; // outside its mirror
      ++pushed;
    } else if (y == -kW) {
      // The other wall's vertices are corners on the bottom and top, which the mirror image
      // (now wider by d) still contains: they lie on it.
      EXPECT_NEAR(f.asymmetry_mm[i], 0.0, 1e-9) << "vertex " << i;
      ++opposite;
    } else if (std::abs(y) <= kA) {
      EXPECT_NEAR(f.asymmetry_mm[i], 0.0, 1e-9) << "vertex " << i; // the middle is symmetric
    }
  }
  EXPECT_EQ(pushed, 2 * s.rings);
  EXPECT_EQ(opposite, 2 * s.rings);
  EXPECT_NEAR(f.summary.max_abs_asymmetry_mm, 1e3 * d, 1e-9);
}

TEST(ShapeTest, groove_depth_of_grooved_slab_is_its_construction) {
  const Slab s = make_slab(symmetric_columns(), grooved_top);
  const ShapeReference ref(s.mesh, given_plane());
  const ShapeFrame f = shape_measures(ref, s.mesh.vertices);
  ASSERT_EQ(f.slices.size(), 24u);
  for (const GrooveSlice& g : f.slices) {
    ASSERT_TRUE(g.is_valid) << g.position_mm;
    EXPECT_NEAR(g.depth_mm, 1e3 * kG, 1e-9);
    EXPECT_NEAR(g.midline_height_mm, 1e3 * (kH - kG), 1e-9);
  }
  EXPECT_NEAR(f.slices.front().position_mm, 40.0 * 0.5 / 24, 1e-9);
  EXPECT_NEAR(f.slices.back().fraction, 23.5 / 24, 1e-12);
  for (Eigen::Index i = 0; i < f.groove_depth_mm.size(); ++i) {
    EXPECT_NEAR(f.groove_depth_mm[i], 1e3 * kG, 1e-9);
  }
  EXPECT_NEAR(f.summary.deepest_groove_mm, 1e3 * kG, 1e-9);
  EXPECT_GE(f.summary.deepest_groove_slice, 0);
}

TEST(ShapeTest, groove_depth_of_convex_slab_is_negative) {
  // Tent: kH + c at the midline falling linearly to kH at the sides. The lateral maxima are
  // where the search starts, |u| = f·kW, at height kH + c(1 − f): depth −c·f.
  const double c = 0.004;
  const Slab s = make_slab(symmetric_columns(),
                           [&](double u) { return kH + c * (1.0 - std::abs(u) / kW); });
  ShapeOptions o = given_plane();
  o.lateral_fraction = 0.3;
  o.num_slices = 7;
  const ShapeReference ref(s.mesh, o);
  const ShapeFrame f = shape_measures(ref, s.mesh.vertices);
  for (const GrooveSlice& g : f.slices) {
    ASSERT_TRUE(g.is_valid);
    EXPECT_NEAR(g.depth_mm, -1e3 * c * 0.3, 1e-9);
  }
}

TEST(ShapeTest, groove_varies_along_the_length_and_deepest_is_found) {
  // Groove depth growing linearly with x: kG·x/L. Slices at the centres measure exactly
  // that (the surface is linear between rings along x), the deepest is the last one.
  const double length = 0.04;
  const int rings = 9;
  Slab s = make_slab(symmetric_columns(), [](double) { return kH; }, length, rings);
  for (Eigen::Index i = 0; i < s.mesh.num_vertices(); ++i) {
    const double x = s.mesh.vertices(i, 0), u = s.mesh.vertices(i, 1);
    if (s.mesh.vertices(i, 2) == kH) {
      s.mesh.vertices(i, 2) = kH - kG * (x / length) * std::max(0.0, 1.0 - std::abs(u) / kA);
    }
  }
  ShapeOptions o = given_plane();
  o.num_slices = 8;
  const ShapeReference ref(s.mesh, o);
  const ShapeFrame f = shape_measures(ref, s.mesh.vertices);
  for (const GrooveSlice& g : f.slices) {
    ASSERT_TRUE(g.is_valid);
    EXPECT_NEAR(g.depth_mm, 1e3 * kG * (g.position_mm / 40.0), 1e-9);
  }
  EXPECT_EQ(f.summary.deepest_groove_slice, 7);
  EXPECT_NEAR(f.summary.deepest_groove_position_mm, 40.0 * 7.5 / 8, 1e-9);
  EXPECT_NEAR(f.summary.deepest_groove_fraction, 7.5 / 8, 1e-12);
  EXPECT_NEAR(f.summary.deepest_groove_mm, 1e3 * kG * 7.5 / 8, 1e-9);
}

TEST(ShapeTest, measures_do_not_depend_on_the_frame) {
  // The grooved slab moved rigidly, with the plane and long axis moved alike.
  const Slab s = make_slab(symmetric_columns(), grooved_top);
  const Eigen::Matrix3d r =
      (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  const Eigen::Vector3d t(0.01, -0.02, 0.005);
  mesh::SurfaceMesh moved = s.mesh;
  moved.vertices = (s.mesh.vertices * r.transpose()).rowwise() + t.transpose();
  ShapeOptions o;
  o.plane = MidsagittalPlane{t, r * Eigen::Vector3d::UnitY()};
  o.long_axis = r * Eigen::Vector3d::UnitX();
  const ShapeReference ref(moved, o);
  const ShapeFrame f = shape_measures(ref, moved.vertices);
  EXPECT_LT(f.asymmetry_mm.cwiseAbs().maxCoeff(), 1e-9);
  for (const GrooveSlice& g : f.slices) {
    ASSERT_TRUE(g.is_valid);
    EXPECT_NEAR(g.depth_mm, 1e3 * kG, 1e-9);
  }
}

// An egg: an icosphere stretched to 60 × 40 × 30 mm and tapered along x, so that y = 0 is
// its only mirror plane near the start (x = 0 is not one, z = 0 is far from the start).
mesh::SurfaceMesh egg() {
  mesh::SurfaceMesh m = test::icosphere(3, 1.0);
  for (Eigen::Index i = 0; i < m.num_vertices(); ++i) {
    const double x = m.vertices(i, 0), y = m.vertices(i, 1), z = m.vertices(i, 2);
    const double taper = 1.0 - 0.3 * x;
    m.vertices.row(i) << 0.03 * x, 0.02 * y * taper, 0.015 * z * taper;
  }
  m.name = "egg";
  return m;
}

TEST(ShapeTest, fits_the_plane_of_a_symmetric_surface) {
  const mesh::SurfaceMesh e = egg();
  const PlaneFit fit = fit_midsagittal_plane(e);
  EXPECT_GT(fit.plane.normal.dot(Eigen::Vector3d::UnitY()), 1.0 - 1e-9);
  EXPECT_NEAR(fit.plane.point.y(), 0.0, 1e-9);
  EXPECT_LT(fit.rms_m, 1e-9);
  // Symmetric: its asymmetry about the fitted plane vanishes.
  const ShapeReference ref(e);
  const ShapeFrame f = shape_measures(ref, e.vertices);
  EXPECT_LT(f.summary.max_abs_asymmetry_mm, 1e-6);
  EXPECT_EQ(f.summary.max_displacement_mm, 0.0);
}

TEST(ShapeTest, fits_a_moved_plane_from_a_tilted_start) {
  mesh::SurfaceMesh e = egg();
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.15, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d t(0.004, 0.006, -0.002);
  e.vertices = (e.vertices * r.transpose()).rowwise() + t.transpose();
  const Eigen::Vector3d truth = r * Eigen::Vector3d::UnitY();
  PlaneFitOptions o;
  o.initial_normal = Eigen::Vector3d::UnitY(); // about 8.6° off
  const PlaneFit fit = fit_midsagittal_plane(e, o);
  EXPECT_GT(fit.plane.normal.dot(truth), std::cos(1e-4)) << fit.plane.normal.transpose();
  EXPECT_NEAR(fit.plane.signed_distance(t), 0.0, 1e-6);
  EXPECT_LT(fit.rms_m, 1e-6);
}

TEST(ShapeTest, displacement_is_distance_from_rest) {
  const Slab s = make_slab(symmetric_columns(), grooved_top);
  const ShapeReference ref(s.mesh, given_plane());
  const Eigen::RowVector3d shift(0.001, 0.0, 0.002); // 1 and 2 mm: √5 mm, within the plane
  const Eigen::MatrixX3d posed = s.mesh.vertices.rowwise() + shift;
  const ShapeFrame f = shape_measures(ref, posed);
  for (Eigen::Index i = 0; i < f.displacement_mm.size(); ++i) {
    EXPECT_NEAR(f.displacement_mm[i], std::sqrt(5.0), 1e-9);
  }
  EXPECT_NEAR(f.summary.mean_displacement_mm, std::sqrt(5.0), 1e-9);
  EXPECT_LT(f.asymmetry_mm.cwiseAbs().maxCoeff(), 1e-9); // moved within the plane
}

TEST(ShapeTest, mean_curvature_of_sphere_is_one_over_radius) {
  const double r = 0.01; // 10 mm → 0.1 /mm
  const mesh::SurfaceMesh sphere = test::icosphere(4, r);
  const Eigen::VectorXd h = mean_curvature(sphere.vertices, sphere.faces);
  for (Eigen::Index i = 0; i < h.size(); ++i) {
    EXPECT_NEAR(h[i], 0.1, 0.1 * 0.01) << i;
  }
  const mesh::SurfaceMesh inside_out = test::inverted(sphere);
  const Eigen::VectorXd hi = mean_curvature(inside_out.vertices, inside_out.faces);
  EXPECT_NEAR(hi.mean(), -0.1, 0.001); // the sign follows the orientation
  // Flat interior of a slab's top: zero.
  const Slab s = make_slab(symmetric_columns(), [](double) { return kH; });
  const Eigen::VectorXd hs = mean_curvature(s.mesh.vertices, s.mesh.faces);
  for (int ring = 2; ring < 7; ++ring) {
    const int per_ring = 2 * static_cast<int>(s.columns.size());
    const int mid_top = ring * per_ring + static_cast<int>(s.columns.size()) + 8; // u = 0
    EXPECT_NEAR(hs[mid_top], 0.0, 1e-9);
  }
}

TEST(ShapeTest, names_units_and_arrays) {
  EXPECT_EQ(shape_measure_names(),
            (std::vector<std::string>{"asymmetry_mm", "groove_depth_mm", "displacement_mm",
                                      "mean_curvature"}));
  EXPECT_EQ(shape_measure_unit("asymmetry_mm"), "mm");
  EXPECT_EQ(shape_measure_unit("mean_curvature"), "1/mm");
  EXPECT_THROW(shape_measure_unit("volume"), InputError);
  const Slab s = make_slab(symmetric_columns(), grooved_top);
  const ShapeFrame f = shape_measures(ShapeReference(s.mesh, given_plane()), s.mesh.vertices);
  const auto arrays = shape_point_arrays(f);
  ASSERT_EQ(arrays.size(), 4u);
  EXPECT_EQ(arrays[1].first, "groove_depth_mm");
  EXPECT_EQ(arrays[1].second, f.groove_depth_mm);
  EXPECT_EQ(&shape_array(f, "displacement_mm"), &f.displacement_mm);
  EXPECT_THROW(shape_array(f, "nope"), InputError);
}

TEST(ShapeTest, summary_csv_text) {
  ShapeSummary a;
  a.time_s = 0.004;
  a.mean_abs_asymmetry_mm = 0.25;
  a.max_abs_asymmetry_mm = 1.5;
  a.mean_displacement_mm = 2.0;
  a.max_displacement_mm = 3.125;
  a.deepest_groove_slice = 3;
  a.deepest_groove_mm = -0.5;
  a.deepest_groove_position_mm = 12.0;
  a.deepest_groove_fraction = 0.375;
  ShapeSummary b;
  b.deepest_groove_mm = std::numeric_limits<double>::quiet_NaN();
  b.deepest_groove_position_mm = std::numeric_limits<double>::quiet_NaN();
  b.deepest_groove_fraction = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(shape_summary_csv({a, b}),
            "frame,time_s,mean_abs_asymmetry_mm,max_abs_asymmetry_mm,mean_displacement_mm,"
            "max_displacement_mm,deepest_groove_mm,deepest_groove_position_mm,"
            "deepest_groove_fraction\n"
            "0,0.004000,0.2500,1.5000,2.0000,3.1250,-0.5000,12.0000,0.3750\n"
            "1,0.000000,0.0000,0.0000,0.0000,0.0000,nan,nan,nan\n");
}

TEST(ShapeTest, rejects_bad_input_without_changing_it) {
  const Slab s = make_slab(symmetric_columns(), grooved_top);
  const mesh::SurfaceMesh before = s.mesh;
  const ShapeReference ref(s.mesh, given_plane());

  Eigen::MatrixX3d short_rows = s.mesh.vertices.topRows(5);
  EXPECT_THROW(shape_measures(ref, short_rows), InputError);
  Eigen::MatrixX3d nan_rows = s.mesh.vertices;
  nan_rows(3, 1) = std::numeric_limits<double>::quiet_NaN();
  const Eigen::MatrixX3d nan_copy = nan_rows;
  EXPECT_THROW(shape_measures(ref, nan_rows), InputError);
  EXPECT_TRUE(nan_rows.row(3).hasNaN() && nan_rows.bottomRows(nan_rows.rows() - 4) ==
                                              nan_copy.bottomRows(nan_copy.rows() - 4));

  ShapeOptions slices = given_plane();
  slices.num_slices = 0;
  EXPECT_THROW(ShapeReference(s.mesh, slices), InputError);
  ShapeOptions fraction = given_plane();
  fraction.lateral_fraction = 1.0;
  EXPECT_THROW(ShapeReference(s.mesh, fraction), InputError);
  ShapeOptions zero_normal;
  zero_normal.plane = MidsagittalPlane{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  EXPECT_THROW(ShapeReference(s.mesh, zero_normal), InputError);
  ShapeOptions parallel = given_plane();
  parallel.long_axis = Eigen::Vector3d::UnitY();
  EXPECT_THROW(ShapeReference(s.mesh, parallel), InputError);
  mesh::SurfaceMesh bad_face = s.mesh;
  bad_face.faces(0, 0) = 100000;
  EXPECT_THROW(ShapeReference(bad_face, given_plane()), InputError);
  EXPECT_THROW(ShapeReference(mesh::SurfaceMesh{}, given_plane()), InputError);
  PlaneFitOptions fit;
  fit.initial_normal = Eigen::Vector3d::Zero();
  EXPECT_THROW(fit_midsagittal_plane(s.mesh, fit), InputError);
  EXPECT_THROW(asymmetry_mm(s.mesh.vertices, s.mesh.faces,
                            MidsagittalPlane{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}),
               InputError);

  EXPECT_EQ(s.mesh.vertices, before.vertices);
  EXPECT_EQ(s.mesh.faces, before.faces);
}

// The per-frame path (ShapeReference's precomputed edge topology) gives what the one-off
// functions give, and the asymmetry magnitude is the brute-force distance to the mirrored
// triangles on a strongly deformed pose.
TEST(ShapeTest, per_frame_measures_match_one_off_functions_and_brute_force) {
  const double r = 0.01;
  const mesh::SurfaceMesh sphere = test::icosphere(3, r);
  const ShapeReference ref(sphere, given_plane());
  const ShapeReference copy = ref; // copies share the precomputed data
  Eigen::MatrixX3d posed = sphere.vertices;
  for (Eigen::Index i = 0; i < posed.rows(); ++i) {
    const Eigen::Vector3d p = sphere.vertices.row(i).transpose();
    // Left side pushed out by up to 4 mm, the whole surface sheared and shifted by 3 mm.
    posed(i, 1) += p.y() > 0.0 ? 0.4 * p.y() : 0.0;
    posed(i, 0) += 0.3 * p.z() + 0.003;
  }
  const ShapeFrame f = shape_measures(copy, posed);
  const Eigen::VectorXd one_off = asymmetry_mm(posed, sphere.faces, ref.plane());
  const Eigen::VectorXd curvature = mean_curvature(posed, sphere.faces);
  ASSERT_EQ(f.asymmetry_mm.size(), posed.rows());
  for (Eigen::Index i = 0; i < posed.rows(); ++i) {
    EXPECT_NEAR(f.asymmetry_mm[i], one_off[i], 1e-12) << i;
    EXPECT_EQ(f.mean_curvature[i], curvature[i]) << i;
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index t = 0; t < sphere.faces.rows(); ++t) {
      Eigen::Vector3d c[3];
      for (int k = 0; k < 3; ++k) {
        c[k] = ref.plane().reflect(posed.row(sphere.faces(t, k)).transpose());
      }
      best = std::min(best, test::point_triangle_distance(posed.row(i).transpose(), c[0], c[1],
                                                          c[2]));
    }
    EXPECT_NEAR(std::abs(f.asymmetry_mm[i]), 1e3 * best, 1e-9) << i;
  }
  EXPECT_GT(f.asymmetry_mm.maxCoeff(), 1.0); // the pushed side bulges
}

// A face that collapses in a pose: its edges stop counting, as in the one-off function.
TEST(ShapeTest, per_frame_curvature_handles_a_collapsed_face) {
  const mesh::SurfaceMesh sphere = test::icosphere(2, 0.01);
  const ShapeReference ref(sphere, given_plane());
  Eigen::MatrixX3d posed = sphere.vertices;
  const int a = sphere.faces(5, 0), b = sphere.faces(5, 1);
  posed.row(a) = posed.row(b);
  const ShapeFrame f = shape_measures(ref, posed);
  const Eigen::VectorXd h = mean_curvature(posed, sphere.faces);
  for (Eigen::Index i = 0; i < h.size(); ++i) {
    EXPECT_EQ(f.mean_curvature[i], h[i]) << i;
  }
}

} // namespace
} // namespace artimate::compare
