// Shape measures (compare/shape.h) per frame of the embedded default tongue at 5,000 vertices
// (issue 7): what `artimate compile --vtk` and `artimate render` pay per written frame.
//   - BM_shape_reference: ShapeReference (midsagittal plane fitted by mirror ICP), once;
//   - BM_shape_measures: all four measures of one posed frame (cycling over 32 poses);
//   - BM_asymmetry / BM_mean_curvature: the one-off functions, for the split.
// The poses are SYNTHETIC: the rest tongue bent upwards towards the tip, pushed sideways on
// one side and grooved along the midline by smooth, frame-dependent amounts (a few mm), so
// the asymmetry, groove and curvature code all see realistic, non-trivial input.
#include "compare/shape.h"
#include "data/default_model.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

namespace {

using namespace artimate;

constexpr int kPoses = 32;

const mesh::SurfaceMesh& tongue() {
  static const mesh::SurfaceMesh t = [] {
    model::ModelOptions o;
    o.tongue_vertices = 5000;
    return model::make_tongue(o);
  }();
  return t;
}

const std::vector<Eigen::MatrixX3d>& poses() {
  static const std::vector<Eigen::MatrixX3d> p = [] {
    const Eigen::MatrixX3d& rest = tongue().vertices;
    const double x0 = rest.col(0).minCoeff(), x1 = rest.col(0).maxCoeff();
    std::vector<Eigen::MatrixX3d> out;
    for (int k = 0; k < kPoses; ++k) {
      const double phase = 2.0 * 3.14159265358979 * k / kPoses;
      Eigen::MatrixX3d v = rest;
      for (Eigen::Index i = 0; i < v.rows(); ++i) {
        const double s = (rest(i, 0) - x0) / (x1 - x0); // 0 root .. 1 tip
        const double y = rest(i, 1);
        v(i, 2) += 0.004 * std::sin(phase) * s * s;                          // bend
        v(i, 1) += y > 0.0 ? 0.002 * std::cos(phase) * s : 0.0;              // one side pushed
        v(i, 2) -= 0.002 * (1.0 + std::sin(2.0 * phase)) * std::exp(-y * y / 1e-4) * s; // groove
      }
      out.push_back(std::move(v));
    }
    return out;
  }();
  return p;
}

compare::ShapeOptions shape_options() {
  compare::ShapeOptions o;
  o.long_axis = Eigen::Vector3d::UnitX();
  return o;
}

void BM_shape_reference(benchmark::State& state) {
  for (auto _ : state) {
    compare::ShapeReference ref(tongue(), shape_options());
    benchmark::DoNotOptimize(ref.plane().normal);
  }
  state.counters["vertices"] = double(tongue().num_vertices());
}
BENCHMARK(BM_shape_reference)->Unit(benchmark::kMillisecond);

void BM_shape_measures(benchmark::State& state) {
  const compare::ShapeReference ref(tongue(), shape_options());
  const auto& p = poses();
  std::size_t k = 0;
  for (auto _ : state) {
    compare::ShapeFrame f = compare::shape_measures(ref, p[k++ % p.size()]);
    benchmark::DoNotOptimize(f.summary.max_abs_asymmetry_mm);
  }
  state.counters["vertices"] = double(tongue().num_vertices());
}
BENCHMARK(BM_shape_measures)->Unit(benchmark::kMillisecond);

void BM_asymmetry(benchmark::State& state) {
  const compare::ShapeReference ref(tongue(), shape_options());
  const auto& p = poses();
  std::size_t k = 0;
  for (auto _ : state) {
    Eigen::VectorXd a = compare::asymmetry_mm(p[k++ % p.size()], tongue().faces, ref.plane());
    benchmark::DoNotOptimize(a.data());
  }
}
BENCHMARK(BM_asymmetry)->Unit(benchmark::kMillisecond);

void BM_mean_curvature(benchmark::State& state) {
  const auto& p = poses();
  std::size_t k = 0;
  for (auto _ : state) {
    Eigen::VectorXd h = compare::mean_curvature(p[k++ % p.size()], tongue().faces);
    benchmark::DoNotOptimize(h.data());
  }
}
BENCHMARK(BM_mean_curvature)->Unit(benchmark::kMillisecond);

} // namespace

BENCHMARK_MAIN();
