// Tests of mesh/repair: soups welded and closed, holes filled, orientation fixed outward,
// self-intersections reported or removed, and isotropic remeshing of the ArtiSynth tongue.
#include "mesh/repair.h"

#include "core/error.h"
#include "helpers.h"
#include "mesh/io.h"
#include "mesh/measures.h"
#include "mesh/weld.h"
#include "mesh_helpers.h"

#include <cmath>
#include <limits>

namespace artimate::mesh {
namespace {

using test::point_triangle_distance;

/// Largest distance from the vertices and face centroids of `from` to the faces of `to`.
double sampled_distance(const SurfaceMesh& from, const SurfaceMesh& to) {
  std::vector<Eigen::Vector3d> samples;
  for (Eigen::Index v = 0; v < from.num_vertices(); ++v) samples.push_back(from.vertices.row(v).transpose());
  for (Eigen::Index f = 0; f < from.num_faces(); ++f) {
    samples.push_back((from.vertices.row(from.faces(f, 0)) + from.vertices.row(from.faces(f, 1)) +
                       from.vertices.row(from.faces(f, 2))).transpose() / 3.0);
  }
  double worst = 0.0;
  for (const Eigen::Vector3d& p : samples) {
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index f = 0; f < to.num_faces(); ++f) {
      const Eigen::Vector3d a = to.vertices.row(to.faces(f, 0)).transpose();
      const Eigen::Vector3d b = to.vertices.row(to.faces(f, 1)).transpose();
      const Eigen::Vector3d c = to.vertices.row(to.faces(f, 2)).transpose();
      if ((p - a).norm() - std::max((b - a).norm(), (c - a).norm()) > best) continue;
      best = std::min(best, point_triangle_distance(p, a, b, c));
    }
    worst = std::max(worst, best);
  }
  return worst;
}

TEST(MeshRepairTest, triangle_soup_with_duplicated_vertices_is_welded_and_closed) {
  const SurfaceMesh sphere = test::icosphere(2, 0.03);
  const SurfaceMesh soup = test::triangle_soup(sphere);
  ASSERT_EQ(soup.num_vertices(), 3 * sphere.num_faces());
  EXPECT_FALSE(check_mesh(soup).is_closed);
  // Through the weld (as mesh::read_mesh does for STL), then repair.
  const WeldResult welded = weld(soup);
  EXPECT_EQ(welded.mesh.num_vertices(), sphere.num_vertices());
  const RepairResult r = repair_mesh(welded.mesh);
  EXPECT_TRUE(r.report.check.is_ok()) << r.report.check.summary;
  EXPECT_EQ(r.mesh.num_vertices(), sphere.num_vertices());
  EXPECT_EQ(r.mesh.num_faces(), sphere.num_faces());
  EXPECT_NEAR(signed_volume(r.mesh), signed_volume(sphere), 1e-15);
  // The soup itself: coincident vertices are merged by the repair too.
  const RepairResult direct = repair_mesh(soup);
  EXPECT_EQ(direct.report.num_merged_vertices, soup.num_vertices() - sphere.num_vertices());
  EXPECT_TRUE(direct.report.check.is_ok()) << direct.report.check.summary;
  EXPECT_EQ(soup.num_vertices(), 3 * sphere.num_faces()); // input unchanged
}

TEST(MeshRepairTest, fills_a_hole_without_fairing_exactly_and_with_fairing_closed) {
  const SurfaceMesh box = test::open_box();
  RepairOptions o;
  o.fair_holes = false;
  const RepairResult flat = repair_mesh(box, o);
  EXPECT_EQ(flat.report.num_holes, 1);
  EXPECT_EQ(flat.report.num_holes_filled, 1);
  EXPECT_GE(flat.report.num_hole_faces_added, 2);
  EXPECT_TRUE(flat.report.check.is_ok()) << flat.report.check.summary;
  EXPECT_NEAR(signed_volume(flat.mesh), 1.0, 1e-12); // the planar lid closes the unit cube
  const RepairResult faired = repair_mesh(box);
  EXPECT_TRUE(faired.report.check.is_ok()) << faired.report.check.summary;
  // A sphere with a cap cut off: the faired patch restores the volume closely.
  SurfaceMesh sphere = test::icosphere(3, 1.0);
  std::vector<Eigen::Index> keep;
  for (Eigen::Index f = 0; f < sphere.num_faces(); ++f) {
    bool cap = true;
    for (int k = 0; k < 3; ++k) cap = cap && sphere.vertices(sphere.faces(f, k), 2) > 0.9;
    if (!cap) keep.push_back(f);
  }
  SurfaceMesh cut = sphere;
  cut.faces.resize(static_cast<Eigen::Index>(keep.size()), 3);
  for (std::size_t i = 0; i < keep.size(); ++i) cut.faces.row(Eigen::Index(i)) = sphere.faces.row(keep[i]);
  ASSERT_LT(cut.num_faces(), sphere.num_faces());
  const RepairResult closed = repair_mesh(cut);
  EXPECT_TRUE(closed.report.check.is_ok()) << closed.report.check.summary;
  EXPECT_NEAR(signed_volume(closed.mesh) / signed_volume(sphere), 1.0, 0.01);
  RepairOptions small;
  small.max_hole_edges = 3;
  small.require_valid = false;
  const RepairResult left = repair_mesh(cut, small);
  EXPECT_EQ(left.report.num_holes_filled, 0);
  EXPECT_FALSE(left.report.check.is_closed);
}

TEST(MeshRepairTest, orientation_is_fixed_outward) {
  const RepairResult r = repair_mesh(test::inverted_cube());
  EXPECT_TRUE(r.report.was_reoriented);
  EXPECT_NEAR(signed_volume(r.mesh), 1.0, 1e-12);
  SurfaceMesh mixed = test::icosphere(2);
  for (Eigen::Index f = 0; f < mixed.num_faces(); f += 3) std::swap(mixed.faces(f, 1), mixed.faces(f, 2));
  const RepairResult m = repair_mesh(mixed);
  EXPECT_TRUE(m.report.check.is_ok()) << m.report.check.summary;
  EXPECT_NEAR(signed_volume(m.mesh), signed_volume(test::icosphere(2)), 1e-12);
  // Two disjoint shells, one inverted: both end up outward.
  const SurfaceMesh two = test::concatenated(test::unit_cube(), test::transformed(test::inverted_cube(), 1.0, {3, 0, 0}));
  const RepairResult t = repair_mesh(two);
  EXPECT_NEAR(signed_volume(t.mesh), 2.0, 1e-12);
  EXPECT_EQ(t.report.check.num_components, 2);
}

TEST(MeshRepairTest, self_intersections_are_counted_and_removed_or_reported) {
  RepairOptions o;
  o.require_valid = false;
  const RepairResult r = repair_mesh(test::intersecting_cubes(), o);
  EXPECT_GT(r.report.num_self_intersecting_pairs_before, 0);
  EXPECT_EQ(r.report.self_intersections_removed, !r.report.check.has_self_intersections);
  try {
    repair_mesh(test::intersecting_cubes());
    EXPECT_TRUE(r.report.check.is_ok()); // only when CGAL could resolve them
  } catch (const TopologyError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot be repaired"), std::string::npos) << e.what();
  }
}

TEST(MeshRepairTest, a_surface_that_cannot_be_closed_is_a_topology_error_naming_it) {
  const SurfaceMesh tri = test::make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}, "flat.stl");
  try {
    repair_mesh(tri);
    FAIL();
  } catch (const TopologyError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("flat.stl: cannot be repaired", 0), 0u) << e.what();
  }
  const SurfaceMesh degenerate = test::make_mesh({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{0, 1, 2}}, "line");
  EXPECT_THROW(repair_mesh(degenerate), TopologyError);
}

TEST(MeshRepairTest, preconditions_throw_and_leave_input_unchanged) {
  SurfaceMesh bad = test::unit_cube();
  bad.faces(0, 0) = 99;
  const SurfaceMesh copy = bad;
  EXPECT_THROW(repair_mesh(bad), InputError);
  EXPECT_THROW(remesh_isotropic(bad, 0.1), InputError);
  EXPECT_EQ(bad.faces, copy.faces);
  SurfaceMesh empty;
  EXPECT_THROW(repair_mesh(empty), InputError);
  RepairOptions o;
  o.max_hole_edges = 2;
  EXPECT_THROW(repair_mesh(test::unit_cube(), o), InputError);
  EXPECT_THROW(remesh_isotropic(test::unit_cube(), 0.0), InputError);
  EXPECT_THROW(remesh_isotropic(test::unit_cube(), -1.0), InputError);
  EXPECT_THROW(remesh_isotropic(test::unit_cube(), 1e-6), InputError);
  RemeshOptions ro;
  ro.iterations = 0;
  EXPECT_THROW(remesh_isotropic(test::unit_cube(), 0.1, ro), InputError);
}

TEST(MeshRepairTest, remeshing_a_sphere_reaches_the_target_edge_length) {
  const SurfaceMesh sphere = test::icosphere(3, 0.02);
  const RemeshResult r = remesh_isotropic(sphere, 0.002);
  EXPECT_TRUE(r.check.is_ok()) << r.check.summary;
  EXPECT_NEAR(r.after.mean, 0.002, 0.0004);
  EXPECT_GT(r.after.min, 0.002 * 0.4);
  EXPECT_LT(r.after.max, 0.002 * 1.6);
  EXPECT_NEAR(signed_volume(r.mesh) / signed_volume(sphere), 1.0, 0.01);
  EXPECT_LT(sampled_distance(r.mesh, sphere), 1e-4);
}

TEST(MeshRepairTest, artisynth_tongue_remeshed_to_1mm_stays_within_half_a_millimetre_and_1_percent) {
  ARTIMATE_REQUIRE_SHARED_DATA(data);
  const ReadMeshResult in = read_mesh(data / "models/artisynth/badintongue.obj");
  ASSERT_EQ(in.mesh.num_vertices(), 370);
  const RepairResult repaired = repair_mesh(in.mesh);
  EXPECT_TRUE(repaired.report.check.is_ok()) << repaired.report.check.summary;
  const RemeshResult r = remesh_isotropic(repaired.mesh, 0.001);
  EXPECT_TRUE(r.check.is_ok()) << r.check.summary;
  EXPECT_NEAR(r.after.mean, 0.001, 0.0002);
  EXPECT_NEAR(signed_volume(r.mesh) / signed_volume(in.mesh), 1.0, 0.01);
  EXPECT_LT(sampled_distance(r.mesh, in.mesh), 0.0005);
  EXPECT_LT(sampled_distance(in.mesh, r.mesh), 0.0005);
  EXPECT_EQ(genus(r.mesh), genus(in.mesh));
}

} // namespace
} // namespace artimate::mesh
