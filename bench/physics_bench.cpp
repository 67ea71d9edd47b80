// FEM reference benchmarks (issue 12) on the embedded default tongue tetrahedralised as the
// audit does (data::make_tongue(), mesh::tetrahedralize() with default options):
//   - BM_warm_frame: one TongueFem::solve() of a frame warm-started from the previous frame's
//     solution (the root region glued, a 2.5 mm coil patch near the tip moved 0.5 mm further
//     after a 3 mm frame solved once in set-up);
//   - BM_factorize_solve: one numeric factorisation + solve of the same Newton matrix (the
//     projected Hessian at that solution, Dirichlet rows as identity), CHOLMOD supernodal when
//     the library has it (as TongueFem), symbolic analysis done once outside the loop;
//   - BM_back_substitution: one solve with that factorisation;
//   - BM_assembly: energy, gradient and projected Hessian at that solution (elastic_hessian()).
// Counters: nodes, unknowns, non-zeros of the lower triangle, Newton iterations per frame.
#include "data/default_model.h"
#include "mesh/tetrahedralize.h"
#include "physics/fem.h"

#include <benchmark/benchmark.h>

#include <Eigen/CholmodSupport>

#include <memory>

namespace {

using namespace artimate;

struct Setup {
  mesh::TetMesh tets;
  std::unique_ptr<physics::TongueFem> fem;
  physics::FrameConstraints first, second;
  Eigen::MatrixX3d previous; // solution of `first`
  int cold_iterations = 0;
  Eigen::SparseMatrix<double> matrix; // lower triangle, Newton matrix at `previous`
};

Setup& setup() {
  static Setup s = [] {
    Setup s;
    s.tets = mesh::tetrahedralize(model::make_tongue());
    s.fem = std::make_unique<physics::TongueFem>(s.tets, physics::Material{});
    const Eigen::MatrixX3d& X = s.tets.vertices;
    // Root region: rest vertices within 8 mm of the root end (smallest x), glued in place.
    const double xmin = X.col(0).minCoeff(), xmax = X.col(0).maxCoeff();
    for (Eigen::Index i = 0; i < X.rows(); ++i) {
      if (X(i, 0) < xmin + 0.008) s.first.fixed_nodes.push_back(i);
    }
    // Coil patch: surface nodes within 2.5 mm of the surface vertex nearest the tip's top.
    Eigen::Index anchor = 0;
    double best = -1e9;
    for (Eigen::Index i = 0; i < s.tets.num_surface_vertices; ++i) {
      const double score = X(i, 2); // the highest surface point of the last 15 mm
      if (X(i, 0) > xmax - 0.015 && score > best) { best = score; anchor = i; }
    }
    const auto patch = physics::surface_patch(s.tets, X.row(anchor).transpose(), 2.5e-3);
    const std::size_t nroot = s.first.fixed_nodes.size();
    s.first.fixed_nodes.insert(s.first.fixed_nodes.end(), patch.begin(), patch.end());
    s.second = s.first;
    s.first.fixed_positions.resize(Eigen::Index(s.first.fixed_nodes.size()), 3);
    s.second.fixed_positions = s.first.fixed_positions;
    for (std::size_t k = 0; k < s.first.fixed_nodes.size(); ++k) {
      const Eigen::RowVector3d p = X.row(s.first.fixed_nodes[k]);
      const double lift = k < nroot ? 0.0 : 1.0;
      s.first.fixed_positions.row(Eigen::Index(k)) = p + lift * Eigen::RowVector3d(0, 0, 3e-3);
      s.second.fixed_positions.row(Eigen::Index(k)) = p + lift * Eigen::RowVector3d(0, 0, 3.5e-3);
    }
    const physics::SolveResult r = s.fem->solve(s.first, X);
    if (!r.converged) throw std::runtime_error("set-up frame did not converge: " + r.failure);
    s.previous = r.positions;
    s.cold_iterations = r.newton_iterations;
    // The Newton matrix at the solution: Dirichlet rows and columns replaced by identity.
    Eigen::SparseMatrix<double> K = s.fem->elastic_hessian(s.previous, true);
    std::vector<char> fixed(std::size_t(K.rows()), 0);
    for (Eigen::Index n : s.first.fixed_nodes)
      for (int a = 0; a < 3; ++a) fixed[std::size_t(3 * n + a)] = 1;
    const double scale = K.diagonal().maxCoeff();
    K.prune([&](Eigen::Index r, Eigen::Index c, double) { return !(fixed[std::size_t(r)] || fixed[std::size_t(c)]); });
    for (Eigen::Index d = 0; d < K.rows(); ++d)
      if (fixed[std::size_t(d)]) K.coeffRef(d, d) = scale;
    s.matrix = K.triangularView<Eigen::Lower>();
    s.matrix.makeCompressed();
    return s;
  }();
  return s;
}

void counters(benchmark::State& state, const Setup& s) {
  state.counters["nodes"] = double(s.tets.num_vertices());
  state.counters["tets"] = double(s.tets.num_tets());
  state.counters["unknowns"] = double(3 * s.tets.num_vertices());
  state.counters["nnz_lower"] = double(s.matrix.nonZeros());
}

void BM_warm_frame(benchmark::State& state) {
  Setup& s = setup();
  int iterations = 0;
  for (auto _ : state) {
    const physics::SolveResult r = s.fem->solve(s.second, s.previous);
    if (!r.converged) state.SkipWithError(r.failure.c_str());
    iterations = r.newton_iterations;
    benchmark::DoNotOptimize(r.positions.data());
  }
  counters(state, s);
  state.counters["newton_iterations"] = iterations;
  state.counters["cold_iterations_3mm"] = s.cold_iterations;
}

void BM_factorize_solve(benchmark::State& state) {
  Setup& s = setup();
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> llt;
  llt.cholmod().print = 0;
  llt.analyzePattern(s.matrix);
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(s.matrix.rows());
  for (auto _ : state) {
    llt.factorize(s.matrix);
    Eigen::VectorXd x = llt.solve(b);
    benchmark::DoNotOptimize(x.data());
  }
  if (llt.info() != Eigen::Success) state.SkipWithError("factorisation failed");
  counters(state, s);
}

void BM_back_substitution(benchmark::State& state) {
  Setup& s = setup();
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> llt;
  llt.cholmod().print = 0;
  llt.compute(s.matrix);
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(s.matrix.rows());
  for (auto _ : state) {
    Eigen::VectorXd x = llt.solve(b);
    benchmark::DoNotOptimize(x.data());
  }
  counters(state, s);
}

void BM_assembly(benchmark::State& state) {
  Setup& s = setup();
  for (auto _ : state) {
    Eigen::SparseMatrix<double> K = s.fem->elastic_hessian(s.previous, true);
    benchmark::DoNotOptimize(K.valuePtr());
  }
  counters(state, s);
}

} // namespace

BENCHMARK(BM_assembly)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_warm_frame)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_factorize_solve)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_back_substitution)->Unit(benchmark::kMillisecond)->Iterations(20);
BENCHMARK_MAIN();
