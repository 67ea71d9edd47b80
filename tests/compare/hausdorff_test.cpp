// Tests of compare/hausdorff: closed-form distances between squares and cubes, symmetry,
// and the ArtiSynth tongue remeshed to 1 mm.
#include "compare/hausdorff.h"

#include "core/error.h"
#include "helpers.h"
#include "mesh/io.h"
#include "mesh/measures.h"
#include "mesh/repair.h"
#include "mesh_helpers.h"

#include <cmath>

namespace artimate::compare {
namespace {

/// Square [x0, x1]² in the plane z, two triangles.
mesh::SurfaceMesh square(double x0, double x1, double z) {
  return test::make_mesh({{x0, x0, z}, {x1, x0, z}, {x1, x1, z}, {x0, x1, z}}, {{0, 1, 2}, {0, 2, 3}},
                         "square");
}

TEST(HausdorffTest, parallel_squares_are_their_offset_apart) {
  const HausdorffDistances d = hausdorff_distances(square(0, 1, 0), square(0, 1, 0.25));
  EXPECT_NEAR(d.a_to_b, 0.25, d.error_bound);
  EXPECT_NEAR(d.b_to_a, 0.25, d.error_bound);
  EXPECT_NEAR(d.symmetric, 0.25, d.error_bound);
  EXPECT_GT(d.error_bound, 0.0);
  EXPECT_LE(d.error_bound, 1e-4 * std::sqrt(2.25) + 1e-15);
}

TEST(HausdorffTest, one_sided_distances_differ_for_nested_shapes) {
  // Small square [−0.5, 0.5]² at z = 0, large [−1, 1]² at z = 0.3: every small point is 0.3
  // above... below the large one; the large square's corner (1, 1) is √(0.5 + 0.09) away.
  const mesh::SurfaceMesh small = square(-0.5, 0.5, 0.0);
  const mesh::SurfaceMesh large = square(-1.0, 1.0, 0.3);
  HausdorffOptions o;
  o.error_bound = 1e-6;
  EXPECT_NEAR(hausdorff_one_sided(small, large, o).distance, 0.3, 1e-6);
  EXPECT_NEAR(hausdorff_one_sided(large, small, o).distance, std::sqrt(0.59), 1e-6);
  const HausdorffDistances d = hausdorff_distances(small, large, o);
  EXPECT_NEAR(d.symmetric, std::sqrt(0.59), 1e-6);
  EXPECT_DOUBLE_EQ(d.error_bound, 1e-6);
  // Cube [0,1]³ inside the cube of side 2 about the same centre: 0.5 one way, √3/2 the other.
  const mesh::SurfaceMesh cube = test::unit_cube();
  const mesh::SurfaceMesh big = test::transformed(test::unit_cube(), 2.0, {-0.5, -0.5, -0.5});
  const HausdorffDistances c = hausdorff_distances(cube, big, o);
  EXPECT_NEAR(c.a_to_b, 0.5, 1e-6);
  EXPECT_NEAR(c.b_to_a, std::sqrt(3.0) / 2, 1e-6);
}

TEST(HausdorffTest, identical_and_retriangulated_surfaces_are_zero_apart) {
  const mesh::SurfaceMesh s = test::icosphere(2, 0.05);
  EXPECT_NEAR(hausdorff_distances(s, s).symmetric, 0.0, 1e-12);
  // The same square split along the other diagonal.
  const mesh::SurfaceMesh other =
      test::make_mesh({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 3}, {1, 2, 3}});
  EXPECT_NEAR(hausdorff_distances(square(0, 1, 0), other).symmetric, 0.0, 2e-4);
}

TEST(HausdorffTest, preconditions_throw_and_leave_inputs_unchanged) {
  const mesh::SurfaceMesh a = square(0, 1, 0);
  const mesh::SurfaceMesh copy = a;
  mesh::SurfaceMesh empty;
  EXPECT_THROW(hausdorff_distances(a, empty), InputError);
  const mesh::SurfaceMesh degenerate = test::make_mesh({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{0, 1, 2}});
  EXPECT_THROW(hausdorff_one_sided(degenerate, a), InputError);
  HausdorffOptions o;
  o.error_bound = 0.0;
  EXPECT_THROW(hausdorff_distances(a, a, o), InputError);
  o.error_bound = std::nan("");
  EXPECT_THROW(hausdorff_distances(a, a, o), InputError);
  HausdorffOptions r;
  r.relative_error_bound = -1;
  EXPECT_THROW(hausdorff_distances(a, a, r), InputError);
  mesh::SurfaceMesh bad = a;
  bad.faces(0, 2) = 7;
  EXPECT_THROW(hausdorff_distances(bad, a), InputError);
  EXPECT_EQ(a.vertices, copy.vertices);
}

TEST(HausdorffTest, artisynth_tongue_remeshed_to_1mm_is_within_half_a_millimetre) {
  ARTIMATE_REQUIRE_SHARED_DATA(data);
  const mesh::SurfaceMesh tongue = mesh::read_mesh(data / "models/artisynth/badintongue.obj").mesh;
  const mesh::RemeshResult r = mesh::remesh_isotropic(mesh::repair_mesh(tongue).mesh, 0.001);
  const HausdorffDistances d = hausdorff_distances(r.mesh, tongue);
  EXPECT_LT(d.symmetric + d.error_bound, 0.0005) << d.a_to_b << " " << d.b_to_a;
  EXPECT_NEAR(mesh::signed_volume(r.mesh) / mesh::signed_volume(tongue), 1.0, 0.01);
}

} // namespace
} // namespace artimate::compare
