// The FEM reference on real, unclean geometry: the ArtiSynth tongue (370 vertices) against its
// mandible (closed, the tongue 1.8 mm inside it at rest), lower teeth and maxilla (open shells).
#include "physics/fem.h"

#include "helpers.h"
#include "mesh/io.h"
#include "mesh/tetrahedralize.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

using namespace artimate;
using namespace artimate::physics;

TEST(FemArtisynthTest, tongue_raised_against_the_palate_stays_out_of_the_rigid_parts) {
  ARTIMATE_REQUIRE_SHARED_DATA(data);
  const auto dir = data / "models/artisynth";
  const mesh::TetMesh tets = mesh::tetrahedralize(mesh::read_mesh(dir / "badintongue.obj").mesh);
  const TongueFem fem(tets, Material{});
  std::vector<std::unique_ptr<mesh::SignedDistance>> parts;
  FrameConstraints fc;
  for (const char* name : {"badinjaw", "lowerteeth", "badinmaxilla", "upperteeth"}) {
    const mesh::SurfaceMesh m = mesh::read_mesh(dir / (std::string(name) + ".obj")).mesh;
    parts.push_back(std::make_unique<mesh::SignedDistance>(m.vertices, m.faces));
    fc.obstacles.push_back(Obstacle{name, parts.back().get()});
  }
  // Glue the lowest 15 % of the tongue (its floor, towards the hyoid and the jaw) in place,
  // and raise a 5 mm patch around its highest surface point by 3 mm, towards the palate.
  const Eigen::MatrixX3d& X = tets.vertices;
  const double zmin = X.col(2).minCoeff(), zmax = X.col(2).maxCoeff();
  Eigen::Index top = 0;
  for (Eigen::Index i = 0; i < tets.num_surface_vertices; ++i)
    if (X(i, 2) > X(top, 2)) top = i;
  const auto patch = surface_patch(tets, X.row(top).transpose(), 5e-3);
  ASSERT_FALSE(patch.empty());
  std::vector<char> in_patch(std::size_t(X.rows()), 0);
  for (Eigen::Index i : patch) in_patch[std::size_t(i)] = 1;
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    if (in_patch[std::size_t(i)] || X(i, 2) < zmin + 0.15 * (zmax - zmin)) fc.fixed_nodes.push_back(i);
  fc.fixed_positions.resize(Eigen::Index(fc.fixed_nodes.size()), 3);
  for (std::size_t k = 0; k < fc.fixed_nodes.size(); ++k) {
    const Eigen::Index i = fc.fixed_nodes[k];
    fc.fixed_positions.row(Eigen::Index(k)) = X.row(i) + (in_patch[std::size_t(i)] ? 3e-3 : 0.0) * Eigen::RowVector3d::UnitZ();
  }
  const SolveResult r = fem.solve(fc, X);
  std::printf("artisynth: %ld nodes, %ld tets, converged %d (%s), %d Newton, %d load steps, %d rounds, "
              "max penetration %.3f mm (all %.3f mm), %zu exempt, energy %.3g J, node J %.5f..%.5f\n",
              long(X.rows()), long(tets.num_tets()), int(r.converged), r.failure.c_str(), r.newton_iterations,
              r.load_steps, r.contact_rounds, r.max_penetration_m * 1e3, r.max_penetration_all_m * 1e3,
              r.contact_exempt_nodes.size(), r.elastic_energy_j, r.node_j.minCoeff(), r.node_j.maxCoeff());
  ASSERT_TRUE(r.converged) << r.failure;
  EXPECT_LE(r.max_penetration_m, fc.contact_tolerance_m);
  EXPECT_FALSE(r.contact_exempt_nodes.empty()); // the rest-pose intersection with the mandible
  EXPECT_GT(r.elastic_energy_j, 0.0);
  EXPECT_LT((r.node_j.array() - 1.0).abs().maxCoeff(), 1e-2);
}
