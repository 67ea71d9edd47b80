// Rig benchmarks, single thread, on the embedded default tongue at 20,000 vertices (the
// issue's benchmark size) with the default 8-node armature (7 bones):
//   - BM_frame_ik_lbs: one output frame of the production path, IK (warm start) + LBS of the
//     20k-vertex tongue, over 2,000 frames (10 s at 200 Hz) of SIMULATED coil motion;
//     reported per frame (the "frame" counter is seconds per frame);
//   - BM_frame_ik and BM_frame_lbs: the two halves alone;
//   - BM_bone_heat: automatic weights by bone heat for the same mesh and armature.
// `rig_bench --export-blender FILE.json [--frames N]` writes the same mesh, armature and
// per-frame targets for bench/blender_rig_bench.py and exits (bench/run_rig_bench.sh runs
// both and prints the ratios).
#include "rig_bench_data.h"

#include "rig/skinning.h"
#include "rig/weights.h"

#include <benchmark/benchmark.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

namespace {

using namespace artimate;

constexpr int kVertices = 20000;
constexpr double kDurationS = 10.0;
constexpr double kRateHz = 200.0;

const bench::RigData& data() {
  static const bench::RigData d = bench::make_rig_data(kVertices, kDurationS, kRateHz);
  return d;
}

const rig::SkinWeights& weights() {
  static const rig::SkinWeights w = rig::bone_heat_weights(data().tongue, data().armature).weights;
  return w;
}

/// The IK poses of every frame (warm-started), as BM_frame_lbs's input.
const std::vector<rig::Pose>& poses() {
  static const std::vector<rig::Pose> p = [] {
    std::vector<rig::Pose> out;
    ik::Solver solver(data().armature);
    for (std::size_t f = 0; f < data().targets.size(); ++f) {
      rig::Pose pose = solver.solve(data().targets[f], data().jaw[f]).pose;
      pose.jaw = data().jaw[f];
      out.push_back(std::move(pose));
    }
    return out;
  }();
  return p;
}

void per_frame(benchmark::State& state, std::size_t frames) {
  state.counters["frame"] = benchmark::Counter(double(frames), benchmark::Counter::kIsIterationInvariantRate |
                                                                   benchmark::Counter::kInvert);
  state.counters["vertices"] = double(data().tongue.num_vertices());
}

void BM_frame_ik_lbs(benchmark::State& state) {
  const bench::RigData& d = data();
  rig::Skinner skinner(d.armature, weights(), d.tongue.vertices);
  Eigen::MatrixX3d posed(d.tongue.num_vertices(), 3);
  for (auto _ : state) {
    ik::Solver solver(d.armature); // each pass starts cold at frame 0, as compile does
    for (std::size_t f = 0; f < d.targets.size(); ++f) {
      rig::Pose pose = solver.solve(d.targets[f], d.jaw[f]).pose;
      pose.jaw = d.jaw[f];
      skinner.skin(pose, posed);
      benchmark::DoNotOptimize(posed.data());
    }
    benchmark::ClobberMemory();
  }
  per_frame(state, d.targets.size());
}
BENCHMARK(BM_frame_ik_lbs)->Unit(benchmark::kMillisecond);

void BM_frame_ik(benchmark::State& state) {
  const bench::RigData& d = data();
  for (auto _ : state) {
    ik::Solver solver(d.armature);
    for (std::size_t f = 0; f < d.targets.size(); ++f) {
      ik::SolveResult r = solver.solve(d.targets[f], d.jaw[f]);
      benchmark::DoNotOptimize(r.pose.bones.data());
    }
  }
  per_frame(state, d.targets.size());
}
BENCHMARK(BM_frame_ik)->Unit(benchmark::kMillisecond);

void BM_frame_lbs(benchmark::State& state) {
  const bench::RigData& d = data();
  const std::vector<rig::Pose>& p = poses();
  rig::Skinner skinner(d.armature, weights(), d.tongue.vertices);
  Eigen::MatrixX3d posed(d.tongue.num_vertices(), 3);
  {
    // Guard: the vectorised position-only kernel gives the same bits as the scalar kernel
    // of the path with normals.
    rig::Skinner with_normals(d.armature, weights(), d.tongue.vertices,
                              Eigen::MatrixX3d::Zero(d.tongue.num_vertices(), 3));
    Eigen::MatrixX3d v2, n2;
    for (std::size_t f = 0; f < p.size(); f += 97) {
      skinner.skin(p[f], posed);
      with_normals.skin(p[f], v2, n2);
      if (std::memcmp(posed.data(), v2.data(), sizeof(double) * std::size_t(posed.size())) != 0) {
        state.SkipWithError("LBS kernels disagree");
        return;
      }
    }
  }
  for (auto _ : state) {
    for (const rig::Pose& pose : p) {
      skinner.skin(pose, posed);
      benchmark::DoNotOptimize(posed.data());
    }
    benchmark::ClobberMemory();
  }
  per_frame(state, p.size());
  double slots = 0.0;
  for (const rig::VertexInfluences& vi : weights().vertices) {
    slots += vi.count();
  }
  state.counters["influences"] = slots / double(weights().vertices.size());
}
BENCHMARK(BM_frame_lbs)->Unit(benchmark::kMillisecond);

void BM_bone_heat(benchmark::State& state) {
  const bench::RigData& d = data();
  for (auto _ : state) {
    rig::BoneHeatResult r = rig::bone_heat_weights(d.tongue, d.armature);
    benchmark::DoNotOptimize(r.weights.vertices.data());
  }
  state.counters["vertices"] = double(d.tongue.num_vertices());
}
BENCHMARK(BM_bone_heat)->Unit(benchmark::kMillisecond)->Iterations(1);

std::vector<double> flat(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

/// The rig and the targets, for the Blender script (metres, model frame = Blender's frame:
/// x forward, y left, z up).
int export_blender(const std::string& file, std::size_t max_frames) {
  const bench::RigData& d = data();
  nlohmann::json j;
  j["simulated"] = true;
  j["rate_hz"] = d.rate_hz;
  std::vector<double> v;
  for (Eigen::Index i = 0; i < d.tongue.num_vertices(); ++i) {
    for (int c = 0; c < 3; ++c) {
      v.push_back(d.tongue.vertices(i, c));
    }
  }
  std::vector<int> f;
  for (Eigen::Index i = 0; i < d.tongue.num_faces(); ++i) {
    for (int c = 0; c < 3; ++c) {
      f.push_back(d.tongue.faces(i, c));
    }
  }
  j["vertices"] = v;
  j["faces"] = f;
  j["root"] = {{"name", d.armature.root_node}, {"position", flat(d.armature.root_position)}};
  nlohmann::json bones = nlohmann::json::array();
  for (const rig::Bone& b : d.armature.bones) {
    bones.push_back({{"name", b.name},
                     {"parent", b.parent < 0 ? std::string() : d.armature.bones[std::size_t(b.parent)].name},
                     {"head", flat(b.head)},
                     {"tail", flat(b.tail)},
                     {"is_fixed", b.is_fixed}});
  }
  j["bones"] = bones;
  nlohmann::json frames = nlohmann::json::array();
  const std::size_t n = std::min(max_frames, d.targets.size());
  for (std::size_t k = 0; k < n; ++k) {
    nlohmann::json targets = nlohmann::json::object();
    for (const ik::Target& t : d.targets[k]) {
      targets[t.node] = flat(t.position);
    }
    const Eigen::Matrix4d m = d.jaw[k].matrix();
    std::vector<double> jaw;
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) {
        jaw.push_back(m(r, c));
      }
    }
    frames.push_back({{"targets", targets}, {"jaw", jaw}});
  }
  j["frames"] = frames;
  std::ofstream out(file);
  out << j.dump();
  if (!out) {
    std::cerr << "rig_bench: cannot write " << file << "\n";
    return 1;
  }
  std::cerr << "rig_bench: wrote " << file << " (" << d.tongue.num_vertices() << " vertices, "
            << d.armature.bones.size() << " bones, " << n << " frames)\n";
  return 0;
}

} // namespace

int main(int argc, char** argv) {
  std::string blender_file;
  std::size_t frames = 2000;
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--export-blender") == 0 && i + 1 < argc) {
      blender_file = argv[++i];
    } else if (std::strcmp(argv[i], "--frames") == 0 && i + 1 < argc) {
      frames = std::stoul(argv[++i]);
    } else {
      rest.push_back(argv[i]);
    }
  }
  if (!blender_file.empty()) {
    return export_blender(blender_file, frames);
  }
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  if (benchmark::ReportUnrecognizedArguments(n, rest.data())) {
    return 2;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
