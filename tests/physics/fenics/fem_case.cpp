// Writes small FEM cases solved by physics::TongueFem for the independent FEniCSx check
// (compare_fenicsx.py beside this file; issue 12, "Verification").
//
// Usage: fem_case OUT_DIR [NX NY NZ [LOAD]]
// Each case is a bar [0, 40] × [0, 10] × [0, 10] mm meshed by NX × NY × NZ cubes of 6 tets
// (default 16 × 4 × 4: 1536 tets), clamped at x = 0, its end x = L moved rigidly by a
// prescribed vector: LOAD `stretch` (default) 6 mm along x (15 %), `shear` 6 mm along x and
// 5 mm along z (S-bending); Mooney–Rivlin (default material) and neo-Hookean. One file
// OUT_DIR/<material>_<load>.txt per case (format below); exit 1 on failure, 2 on usage.
//
// File format (whitespace text, SI units):
//   artimate_fem_case 1
//   case <name>
//   material <mooney_rivlin|neo_hookean> <c10 Pa> <c20 Pa> <bulk modulus Pa>
//   formulation <nodal_incompressibility|linear_tet>
//   nodes <N>            then N lines: x y z (m, rest)
//   tets <T>             then T lines: a b c d (0-based node rows, positively oriented)
//   fixed <M>            then M lines: node ux uy uz (m, prescribed displacement)
//   displacement <N>     then N lines: ux uy uz (m, the solution)
//   end
#include "core/error.h"
#include "core/file_io.h"
#include "physics/fem.h"
#include "physics/material.h"
#include "physics_helpers.h"

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <sstream>
#include <string>

using namespace artimate;

namespace {

constexpr double kLength = 0.04, kWidth = 0.01;

struct Case {
  std::string name;
  physics::Material material;
  Eigen::RowVector3d end_displacement; // m, of the face x = L
};

std::string solve_case(const Case& c, const mesh::TetMesh& bar) {
  const physics::TongueFem fem(bar, c.material);
  physics::FrameConstraints fc;
  std::vector<Eigen::Index> clamped = test::nodes_at(bar, 0, 0.0);
  std::vector<Eigen::Index> moved = test::nodes_at(bar, 0, kLength);
  fc.fixed_nodes = clamped;
  fc.fixed_nodes.insert(fc.fixed_nodes.end(), moved.begin(), moved.end());
  fc.fixed_positions.resize(Eigen::Index(fc.fixed_nodes.size()), 3);
  Eigen::MatrixX3d prescribed(fc.fixed_nodes.size(), 3);
  for (std::size_t k = 0; k < fc.fixed_nodes.size(); ++k) {
    const Eigen::Index i = fc.fixed_nodes[k];
    if (k < clamped.size()) {
      prescribed.row(Eigen::Index(k)).setZero();
    } else {
      prescribed.row(Eigen::Index(k)) = c.end_displacement;
    }
    fc.fixed_positions.row(Eigen::Index(k)) = bar.vertices.row(i) + prescribed.row(Eigen::Index(k));
  }
  physics::SolveOptions so;
  so.residual_tolerance = 1e-9; // tighter than the default 1e-6: the comparison is at 1 %
  so.max_newton_iterations = 200;
  so.max_load_steps = 16;
  const physics::SolveResult r = fem.solve(fc, bar.vertices, so);
  if (!r.converged) throw SolverError("case " + c.name + ": not converged: " + r.failure);
  std::fprintf(stderr, "fem_case: %s: %lld nodes, %lld tets, %d load steps, %d Newton iterations, "
               "residual %.2e, energy %.6e J\n", c.name.c_str(), (long long)bar.num_vertices(),
               (long long)bar.num_tets(), r.load_steps, r.newton_iterations, r.residual_norm,
               r.elastic_energy_j);

  std::ostringstream out;
  out.precision(17);
  out << "artimate_fem_case 1\ncase " << c.name << "\nmaterial " << physics::to_string(c.material.model)
      << ' ' << c.material.c10_pa << ' ' << c.material.c20_pa << ' ' << c.material.bulk_modulus_pa
      << "\nformulation " << physics::to_string(fem.options().formulation) << "\nnodes "
      << bar.num_vertices() << '\n';
  for (Eigen::Index i = 0; i < bar.num_vertices(); ++i)
    out << bar.vertices(i, 0) << ' ' << bar.vertices(i, 1) << ' ' << bar.vertices(i, 2) << '\n';
  out << "tets " << bar.num_tets() << '\n';
  for (Eigen::Index t = 0; t < bar.num_tets(); ++t)
    out << bar.tets(t, 0) << ' ' << bar.tets(t, 1) << ' ' << bar.tets(t, 2) << ' ' << bar.tets(t, 3) << '\n';
  out << "fixed " << fc.fixed_nodes.size() << '\n';
  for (std::size_t k = 0; k < fc.fixed_nodes.size(); ++k)
    out << fc.fixed_nodes[k] << ' ' << prescribed(Eigen::Index(k), 0) << ' '
        << prescribed(Eigen::Index(k), 1) << ' ' << prescribed(Eigen::Index(k), 2) << '\n';
  const Eigen::MatrixX3d u = r.positions - bar.vertices;
  out << "displacement " << u.rows() << '\n';
  for (Eigen::Index i = 0; i < u.rows(); ++i) out << u(i, 0) << ' ' << u(i, 1) << ' ' << u(i, 2) << '\n';
  out << "end\n";
  return out.str();
}

} // namespace

int main(int argc, char** argv) {
  const std::string load = argc == 6 ? argv[5] : "stretch";
  if ((argc != 2 && argc != 5 && argc != 6) || (load != "stretch" && load != "shear")) {
    std::fprintf(stderr, "usage: fem_case OUT_DIR [NX NY NZ [stretch|shear]]\n");
    return 2;
  }
  try {
    const std::filesystem::path dir = argv[1];
    int n[3] = {16, 4, 4};
    for (int k = 0; k < 3 && argc >= 5; ++k) {
      n[k] = std::atoi(argv[2 + k]);
      if (n[k] < 1 || n[k] > 64) throw InputError(std::string("cube count '") + argv[2 + k] + "': expected 1..64");
    }
    std::filesystem::create_directories(dir);
    const mesh::TetMesh bar = test::make_box(Eigen::Vector3d(kLength, kWidth, kWidth), n[0], n[1], n[2]);
    physics::Material neo;
    neo.model = physics::MaterialModel::neo_hookean;
    // 15 % stretch, with (shear) a sideways move of the end by half the width: S-bending.
    const Eigen::RowVector3d end(0.15 * kLength, 0.0, load == "shear" ? 0.5 * kWidth : 0.0);
    const Case cases[] = {{"mooney_rivlin_" + load, physics::Material{}, end},
                          {"neo_hookean_" + load, neo, end}};
    for (const Case& c : cases) write_file_atomic(dir / (c.name + ".txt"), solve_case(c, bar));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fem_case: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
