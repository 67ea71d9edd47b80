// Known answers of the FEM reference: uniaxial stretch against the analytic incompressible
// curve, volume under compression, contact with a rigid plane, locking under refinement.
#include "physics/fem.h"

#include "core/error.h"
#include "mesh/tet_measures.h"
#include "physics_helpers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <thread>

using namespace artimate;
using namespace artimate::physics;
using artimate::test::make_box;
using artimate::test::make_floor;
using artimate::test::nodes_at;

namespace {

// Bar [0, L] × [0, a]²: rollers on x = 0, y = 0, z = 0 and the end x = L held at λ L.
FrameConstraints uniaxial(const mesh::TetMesh& bar, double length, double stretch) {
  FrameConstraints fc;
  for (int axis = 0; axis < 3; ++axis) {
    for (Eigen::Index i : nodes_at(bar, axis, 0.0)) {
      fc.roller_dofs.push_back(3 * i + axis);
      fc.roller_values_m.push_back(0.0);
    }
  }
  for (Eigen::Index i : nodes_at(bar, 0, length)) {
    fc.roller_dofs.push_back(3 * i);
    fc.roller_values_m.push_back(stretch * length);
  }
  return fc;
}

// Analytic nominal (first Piola) stress of the incompressible material in uniaxial tension:
// P = 2 (λ − λ⁻²) ∂W/∂Ī1, Ī1 = λ² + 2/λ.
double analytic_nominal_stress(const Material& m, double lambda) {
  const double i1 = lambda * lambda + 2.0 / lambda;
  const double dw = m.c10_pa + (m.model == MaterialModel::mooney_rivlin ? 2.0 * m.c20_pa * (i1 - 3.0) : 0.0);
  return 2.0 * (lambda - 1.0 / (lambda * lambda)) * dw;
}

double volume(const mesh::TetMesh& m, const Eigen::MatrixX3d& x) { return mesh::tet_volumes(x, m.tets).sum(); }

} // namespace

TEST(FemSolveTest, uniaxial_stretch_matches_the_incompressible_curve) {
  const double L = 0.04, a = 0.01;
  const mesh::TetMesh bar = make_box(Eigen::Vector3d(L, a, a), 4, 1, 1);
  for (MaterialModel mm : {MaterialModel::mooney_rivlin, MaterialModel::neo_hookean}) {
    Material mat;
    mat.model = mm;
    const TongueFem fem(bar, mat);
    for (double lambda : {0.8, 1.3, 1.6}) {
      // Nominal stress = dE/d(end displacement) / A0, by central differences of solved energies.
      const double h = 1e-4;
      double e[2];
      for (int s = 0; s < 2; ++s) {
        const SolveResult r = fem.solve(uniaxial(bar, L, lambda + (s ? h : -h)), bar.vertices);
        ASSERT_TRUE(r.converged) << r.failure;
        e[s] = r.elastic_energy_j;
      }
      const double nominal = (e[1] - e[0]) / (2 * h * L) / (a * a);
      const double expected = analytic_nominal_stress(mat, lambda);
      EXPECT_NEAR(nominal, expected, 0.01 * std::abs(expected)) << to_string(mm) << " λ " << lambda;
      std::printf("uniaxial %s λ %.2f: nominal stress %.2f Pa, analytic %.2f Pa (%.3f %%)\n",
                  to_string(mm).c_str(), lambda, nominal, expected, 100 * (nominal / expected - 1));
      const SolveResult r = fem.solve(uniaxial(bar, L, lambda), bar.vertices);
      ASSERT_TRUE(r.converged) << r.failure;
      // Cauchy stress σ = λ P; von Mises = |σ| in uniaxial stress; lateral stretch λ^(−1/2).
      EXPECT_NEAR(r.von_mises_pa.mean(), lambda * std::abs(expected), 0.01 * lambda * std::abs(expected));
      const Eigen::Index corner = nodes_at(bar, 0, L).back();
      EXPECT_NEAR(r.positions.row(corner).y() / a, 1.0 / std::sqrt(lambda), 1e-3);
      EXPECT_LT((r.tet_j.array() - 1.0).abs().maxCoeff(), 1e-3);
    }
  }
}

TEST(FemSolveTest, compressed_block_keeps_its_volume) {
  const double s = 0.01;
  const mesh::TetMesh block = make_box(Eigen::Vector3d(s, s, s), 4, 4, 4);
  const TongueFem fem(block, Material{});
  FrameConstraints fc;
  for (Eigen::Index i : nodes_at(block, 2, 0.0)) fc.fixed_nodes.push_back(i);
  const auto top = nodes_at(block, 2, s);
  fc.fixed_nodes.insert(fc.fixed_nodes.end(), top.begin(), top.end());
  fc.fixed_positions.resize(Eigen::Index(fc.fixed_nodes.size()), 3);
  for (std::size_t k = 0; k < fc.fixed_nodes.size(); ++k) {
    Eigen::RowVector3d p = block.vertices.row(fc.fixed_nodes[k]);
    p.z() *= 0.8; // 20 % compression, clamped faces
    fc.fixed_positions.row(Eigen::Index(k)) = p;
  }
  const SolveResult r = fem.solve(fc, block.vertices);
  ASSERT_TRUE(r.converged) << r.failure;
  const double ratio = volume(block, r.positions) / volume(block, block.vertices);
  EXPECT_NEAR(ratio, 1.0, 1e-3);
  EXPECT_LT((r.node_j.array() - 1.0).abs().maxCoeff(), 1e-3);
  // It bulges: the mid-height side nodes move outwards.
  const Eigen::Index mid = nodes_at(block, 0, s).at(12); // a node on the face x = s
  EXPECT_GT(r.positions(mid, 0), s);
  std::printf("compression: V/V0 %.6f, max |J_n - 1| %.2e, max |J_t - 1| %.2e, %d Newton, %d load steps\n",
              ratio, (r.node_j.array() - 1.0).abs().maxCoeff(), (r.tet_j.array() - 1.0).abs().maxCoeff(),
              r.newton_iterations, r.load_steps);
}

TEST(FemSolveTest, block_pushed_into_a_rigid_plane_stays_within_tolerance) {
  const double s = 0.01, gap = 0.5e-3;
  const mesh::TetMesh block = make_box(Eigen::Vector3d(s, s, s), 4, 4, 4, Eigen::Vector3d(0, 0, gap));
  const TongueFem fem(block, Material{});
  const auto floor = make_floor(0.0);
  FrameConstraints fc;
  fc.obstacles.push_back(Obstacle{"floor", floor.get()});
  const auto top = nodes_at(block, 2, s + gap);
  fc.fixed_nodes = top;
  fc.fixed_positions.resize(Eigen::Index(top.size()), 3);
  for (std::size_t k = 0; k < top.size(); ++k) {
    fc.fixed_positions.row(Eigen::Index(k)) = block.vertices.row(top[k]) - Eigen::RowVector3d(0, 0, 3e-3);
  }
  const SolveResult r = fem.solve(fc, block.vertices);
  ASSERT_TRUE(r.converged) << r.failure;
  EXPECT_LE(r.max_penetration_m, fc.contact_tolerance_m);
  double lowest = 1.0;
  for (Eigen::Index i = 0; i < block.num_surface_vertices; ++i) lowest = std::min(lowest, r.positions(i, 2));
  EXPECT_GT(lowest, -fc.contact_tolerance_m);
  EXPECT_LT(lowest, fc.contact_tolerance_m); // in contact (the plane pushes back)
  // Free fall without the plane would go 2.5 mm below it.
  EXPECT_NEAR(volume(block, r.positions) / volume(block, block.vertices), 1.0, 1e-3);
  std::printf("contact: max penetration %.2e m, lowest node %.2e m, %d Newton, %d rounds, k %.3g N/m\n",
              r.max_penetration_m, lowest, r.newton_iterations, r.contact_rounds, r.contact_stiffness_n_per_m);
}

TEST(FemSolveTest, nodes_deep_inside_at_the_start_are_exempt_not_pushed) {
  const double s = 0.01;
  // The block starts 2 mm through the plane: its bottom layer (z = −2 mm) is exempt (deeper
  // than max_resolved_depth_m = 1 mm), nodes between are resolved.
  const mesh::TetMesh block = make_box(Eigen::Vector3d(s, s, s), 2, 2, 4, Eigen::Vector3d(0, 0, -2e-3));
  const TongueFem fem(block, Material{});
  const auto floor = make_floor(0.0);
  FrameConstraints fc;
  fc.obstacles.push_back(Obstacle{"floor", floor.get()});
  fc.fixed_nodes = nodes_at(block, 2, s - 2e-3);
  fc.fixed_positions.resize(Eigen::Index(fc.fixed_nodes.size()), 3);
  for (std::size_t k = 0; k < fc.fixed_nodes.size(); ++k)
    fc.fixed_positions.row(Eigen::Index(k)) = block.vertices.row(fc.fixed_nodes[k]);
  const SolveResult r = fem.solve(fc, block.vertices);
  ASSERT_TRUE(r.converged) << r.failure;
  EXPECT_EQ(r.contact_exempt_nodes, nodes_at(block, 2, -2e-3));
  EXPECT_LE(r.max_penetration_m, fc.contact_tolerance_m);
  EXPECT_NEAR(r.max_penetration_all_m, 2e-3, 5e-4);
}

TEST(FemSolveTest, nodal_incompressibility_converges_where_linear_tets_lock) {
  // Cantilever 40 × 10 × 10 mm clamped at x = 0, its end pulled down by springs to targets
  // 1 m below (a total force of 1 mN, constant to 0.5 %), refined 4n × n × n cubes of 6 tets.
  // Timoshenko's small-deflection answer: F L³ / (3 E I) + F L / (5/6 G A), E = 3 G, G = 2 C10.
  const double L = 0.04, a = 0.01, force = 1e-3;
  const Material mat;
  const double G = shear_modulus(mat), E = 3 * G, I = a * a * a * a / 12;
  const double timoshenko = force * L * L * L / (3 * E * I) + force * L / (5.0 / 6.0 * G * a * a);
  const int levels[3] = {1, 2, 4};
  double tip[2][3];
  for (int f = 0; f < 2; ++f) {
    for (int l = 0; l < 3; ++l) {
      const int level = levels[l];
      const mesh::TetMesh beam = make_box(Eigen::Vector3d(L, a, a), 4 * level, level, level);
      FemOptions fo;
      fo.formulation = f == 0 ? Formulation::nodal_incompressibility : Formulation::linear_tet;
      const TongueFem fem(beam, mat, fo);
      FrameConstraints fc;
      fc.fixed_nodes = nodes_at(beam, 0, 0.0);
      fc.fixed_positions.resize(Eigen::Index(fc.fixed_nodes.size()), 3);
      for (std::size_t k = 0; k < fc.fixed_nodes.size(); ++k)
        fc.fixed_positions.row(Eigen::Index(k)) = beam.vertices.row(fc.fixed_nodes[k]);
      fc.pull_nodes = nodes_at(beam, 0, L);
      fc.pull_targets.resize(Eigen::Index(fc.pull_nodes.size()), 3);
      for (std::size_t k = 0; k < fc.pull_nodes.size(); ++k)
        fc.pull_targets.row(Eigen::Index(k)) = beam.vertices.row(fc.pull_nodes[k]) - Eigen::RowVector3d(0, 0, 1.0);
      fc.pull_stiffness_n_per_m = force / double(fc.pull_nodes.size());
      const SolveResult r = fem.solve(fc, beam.vertices);
      ASSERT_TRUE(r.converged) << r.failure;
      double d = 0;
      for (Eigen::Index i : fc.pull_nodes) d += beam.vertices(i, 2) - r.positions(i, 2);
      tip[f][l] = d / double(fc.pull_nodes.size());
    }
    std::printf("%s tip deflection, levels 1, 2, 4: %.3f %.3f %.3f mm (Timoshenko %.3f mm)\n",
                f == 0 ? "nodal" : "linear_tet", tip[f][0] * 1e3, tip[f][1] * 1e3, tip[f][2] * 1e3,
                timoshenko * 1e3);
  }
  // Nodal: the error to the beam answer falls with the element size (about halves per halving).
  const double e1 = timoshenko - tip[0][0], e2 = timoshenko - tip[0][1], e4 = timoshenko - tip[0][2];
  EXPECT_LT(e2, 0.8 * e1);
  EXPECT_LT(e4, 0.6 * e2);
  EXPECT_LT(std::abs(e4), 0.3 * timoshenko);
  // Linear tets lock: below 10 % of the answer at every level, and refinement hardly helps.
  for (int l = 0; l < 3; ++l) EXPECT_LT(tip[1][l], 0.1 * timoshenko);
  EXPECT_LT(tip[1][2] - tip[1][0], 0.05 * timoshenko);
}

TEST(FemSolveTest, non_convergence_is_reported_not_thrown) {
  const double L = 0.04, a = 0.01;
  const mesh::TetMesh bar = make_box(Eigen::Vector3d(L, a, a), 4, 1, 1);
  const TongueFem fem(bar, Material{});
  SolveOptions so;
  so.max_newton_iterations = 1;
  so.max_load_steps = 1;
  const SolveResult r = fem.solve(uniaxial(bar, L, 1.8), bar.vertices, so);
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.failure.find("Newton iterations"), std::string::npos) << r.failure;
  EXPECT_EQ(r.positions.rows(), bar.num_vertices());
  EXPECT_TRUE(r.positions.allFinite());
}

TEST(FemSolveTest, warm_start_from_a_solution_needs_no_iteration) {
  const double L = 0.04, a = 0.01;
  const mesh::TetMesh bar = make_box(Eigen::Vector3d(L, a, a), 4, 1, 1);
  const TongueFem fem(bar, Material{});
  const FrameConstraints fc = uniaxial(bar, L, 1.4);
  const SolveResult cold = fem.solve(fc, bar.vertices);
  ASSERT_TRUE(cold.converged) << cold.failure;
  const SolveResult warm = fem.solve(fc, cold.positions);
  ASSERT_TRUE(warm.converged) << warm.failure;
  EXPECT_LE(warm.newton_iterations, 1);
  EXPECT_GT(cold.newton_iterations, 2);
}

TEST(FemSolveTest, concurrent_solves_match_a_serial_one) {
  const double L = 0.04, a = 0.01;
  const mesh::TetMesh bar = make_box(Eigen::Vector3d(L, a, a), 4, 1, 1);
  const TongueFem fem(bar, Material{});
  const FrameConstraints f1 = uniaxial(bar, L, 1.3), f2 = uniaxial(bar, L, 0.9);
  const SolveResult s1 = fem.solve(f1, bar.vertices), s2 = fem.solve(f2, bar.vertices);
  SolveResult c1, c2;
  std::thread t([&] { c1 = fem.solve(f1, bar.vertices); });
  c2 = fem.solve(f2, bar.vertices);
  t.join();
  ASSERT_TRUE(c1.converged && c2.converged);
  EXPECT_LT((c1.positions - s1.positions).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((c2.positions - s2.positions).cwiseAbs().maxCoeff(), 1e-12);
}
