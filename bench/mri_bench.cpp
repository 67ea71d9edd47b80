// mri-import benchmark: a 256³ label volume (1 mm voxels) with one tongue-sized label
// (≈ 64 × 46 × 34 mm, bumped so it is not a plain ellipsoid) → closed model remeshed to 1 mm
// edges. Each stage's wall time is reported as a counter (seconds per run):
//
//   bench/mri_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include "pipeline/mri_import.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <string>

namespace {

using artimate::mesh::Volume;

Volume tongue_volume() {
  Volume v;
  v.name = "synthetic-256";
  v.dimensions = {256, 256, 256};
  v.spacing = Eigen::Vector3d::Constant(1e-3);
  v.values.assign(static_cast<std::size_t>(v.num_voxels()), 0.0f);
  const Eigen::Vector3d c(128, 120, 110);
  const Eigen::Vector3d axes(32, 23, 17); // voxels = mm
  for (int k = 0; k < 256; ++k) {
    for (int j = 0; j < 256; ++j) {
      for (int i = 0; i < 256; ++i) {
        const Eigen::Vector3d d = (Eigen::Vector3d(i, j, k) - c).array() / axes.array();
        // A wider, flatter back and a midline groove on top: tongue-like, genus 0.
        const double bump = 0.12 * std::sin(3.0 * d.x()) + 0.1 * std::exp(-8.0 * d.y() * d.y()) * (d.z() > 0);
        if (d.squaredNorm() <= 1.0 - bump) {
          v.values[static_cast<std::size_t>(v.index(i, j, k))] = 3.0f;
        }
      }
    }
  }
  return v;
}

const Volume& volume() {
  static const Volume v = tongue_volume();
  return v;
}

void BM_mri_import_256_label_to_1mm(benchmark::State& state) {
  artimate::pipeline::MriImportOptions o;
  o.labels = {3};
  o.edge_length_m = 1e-3;
  o.compute_hausdorff = state.range(0) != 0;
  std::map<std::string, double> stages;
  long faces = 0;
  for (auto _ : state) {
    const auto r = artimate::pipeline::mri_import_volume(volume(), o);
    for (const auto& t : r.timings) {
      const std::string key = t.stage.substr(t.stage.find(": ") + 2);
      stages[key] += t.seconds;
    }
    faces = static_cast<long>(r.parts[0].mesh.num_faces());
    benchmark::DoNotOptimize(r.parts[0].mesh.vertices.data());
  }
  for (const auto& [stage, seconds] : stages) {
    state.counters[stage + "_s"] = benchmark::Counter(seconds / double(state.iterations()));
  }
  state.counters["faces"] = double(faces);
}
BENCHMARK(BM_mri_import_256_label_to_1mm)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

} // namespace

BENCHMARK_MAIN();
