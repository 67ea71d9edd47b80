// Volume audit benchmarks (issue 5): a 60 s, 200 Hz animation (12,000 frames) of the embedded
// default tongue tetrahedralised to about 50,000 tets, audited by compare::VolumeAuditor.
//   - BM_tetgen: TetGen on the tongue surface (reported separately, as the issue asks);
//   - BM_tet_weights: bone heat on the surface + harmonic interior weights (setup);
//   - BM_audit/<modes>/<threads>: the whole audit of the 12,000 frames, frames in parallel;
//   - BM_baseline_surface_volume: the BASELINE, measured in the same run: one thread, LBS
//     skinning of the surface and its divergence-theorem volume per frame (what the compile
//     pipeline already does), over the same frames;
//   - BM_volume_correction: one thread, LBS skinning of the surface plus
//     rig::VolumeCorrector::correct() per frame: the production-path cost of the correction.
// Counters: frames, tets, wall and CPU (all threads) microseconds per frame (per frame and
// mode for the audit). On a shared machine the CPU figure is the one to compare.
//
// The animation is SYNTHETIC: forward kinematics of the default armature with every bone
// bending in the midsagittal plane (±15°), twisting slightly (±5°) and stretching ±15 %, out
// of phase, at speech-like rates (1–4 Hz). It exercises the same code as IK output would.
#include "compare/audit.h"
#include "compare/volume.h"
#include "data/default_model.h"
#include "mesh/tetrahedralize.h"
#include "rig/armature.h"
#include "rig/skinning.h"
#include "rig/tet_weights.h"
#include "rig/volume_correction.h"
#include "rig/weights.h"

#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

namespace {

using namespace artimate;

constexpr double kPi = 3.14159265358979323846;
constexpr double kRateHz = 200.0;
constexpr std::size_t kFrames = 12000; // 60 s

// Target resolution: the surface vertex count and TetGen's volume bound. The default tongue
// (~80 cm³) with a 5,000-vertex surface and a 4e-9 m³ bound gives about 51,000 tets; the
// benchmark reports the exact count. ARTIMATE_BENCH_MAX_TET_VOLUME overrides the bound.
constexpr int kSurfaceVertices = 5000;
double max_tet_volume() {
  if (const char* s = std::getenv("ARTIMATE_BENCH_MAX_TET_VOLUME")) {
    return std::atof(s);
  }
  return 4e-9;
}

mesh::TetrahedralizeOptions tet_options() {
  mesh::TetrahedralizeOptions o;
  o.max_volume = max_tet_volume();
  return o;
}

rig::Animation make_animation(const rig::Armature& arm, std::size_t frames) {
  rig::Animation anim;
  anim.frame_rate_hz = kRateHz;
  anim.frames.reserve(frames);
  std::vector<Eigen::Matrix3d> delta(arm.bones.size());
  for (std::size_t f = 0; f < frames; ++f) {
    const double t = double(f) / kRateHz;
    rig::Pose pose = rig::rest_pose(arm);
    for (std::size_t b = 0; b < arm.bones.size(); ++b) {
      const rig::Bone& bone = arm.bones[b];
      const double phase = 1.3 * double(b);
      const Eigen::Matrix3d local =
          (Eigen::AngleAxisd(15 * kPi / 180 * std::sin(2 * kPi * 1.1 * t + phase),
                             Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(5 * kPi / 180 * std::sin(2 * kPi * 0.7 * t + 2 * phase),
                             bone.rest_rotation.col(1)))
              .matrix();
      const auto parent = static_cast<std::size_t>(bone.parent);
      delta[b] = bone.parent < 0 ? local : Eigen::Matrix3d(delta[parent] * local);
      rig::BoneState& s = pose.bones[b];
      s.head = bone.parent < 0 ? bone.head : rig::posed_tail(arm.bones[parent], pose.bones[parent]);
      s.rotation = Eigen::Quaterniond(delta[b] * bone.rest_rotation);
      s.stretch = 1.0 + 0.15 * std::sin(2 * kPi * (1.7 + 0.3 * double(b)) * t + 0.7 * phase);
    }
    anim.frames.push_back(std::move(pose));
  }
  return anim;
}

// Wall and process CPU time (all threads) of the timed loop, for per-frame figures that stay
// meaningful on a shared machine, where wall time includes waiting for a core.
class Clock {
public:
  Clock() : wall_(std::chrono::steady_clock::now()), cpu_(std::clock()) {}
  double wall_s() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_).count();
  }
  double cpu_s() const { return double(std::clock() - cpu_) / CLOCKS_PER_SEC; }

private:
  std::chrono::steady_clock::time_point wall_;
  std::clock_t cpu_;
};

void per_frame(benchmark::State& state, const Clock& clock, double frames) {
  const double n = frames * double(state.iterations());
  state.counters["wall_us_per_frame"] = clock.wall_s() / n * 1e6;
  state.counters["cpu_us_per_frame"] = clock.cpu_s() / n * 1e6;
}

// Built once, on first use, outside every timed region.
struct Setup {
  mesh::SurfaceMesh tongue;
  rig::Armature armature;
  rig::SkinWeights surface_weights;
  mesh::TetMesh tets;
  rig::SkinWeights tet_weights;
  Eigen::MatrixX3d anchors; // the tongue seeds (virtual coils), rest
  rig::Animation animation;
};

const Setup& setup() {
  static const Setup s = [] {
    Setup r;
    model::ModelOptions mo;
    mo.tongue_vertices = kSurfaceVertices;
    const model::DefaultModel dm = model::make_default_model(mo);
    r.tongue = dm.part("tongue");
    std::vector<mesh::Landmark> seeds;
    for (const model::Seed& seed : dm.seeds) {
      if (seed.role == model::SeedRole::tongue) {
        seeds.push_back({seed.name, seed.position});
      }
    }
    r.armature = rig::build_armature(rig::parse_armature_dot(dm.armature_dot, "armature.dot"), seeds);
    r.surface_weights = rig::bone_heat_weights(r.tongue, r.armature).weights;
    r.tets = mesh::tetrahedralize(r.tongue, tet_options());
    r.tet_weights = rig::tet_weights(r.tets, r.surface_weights);
    r.anchors.resize(static_cast<Eigen::Index>(seeds.size()), 3);
    for (std::size_t k = 0; k < seeds.size(); ++k) {
      r.anchors.row(static_cast<Eigen::Index>(k)) = seeds[k].position.transpose();
    }
    r.animation = make_animation(r.armature, kFrames);
    return r;
  }();
  return s;
}

void BM_tetgen(benchmark::State& state) {
  const mesh::SurfaceMesh& tongue = setup().tongue;
  Eigen::Index tets = 0, vertices = 0;
  for (auto _ : state) {
    const mesh::TetMesh m = mesh::tetrahedralize(tongue, tet_options());
    tets = m.num_tets();
    vertices = m.num_vertices();
  }
  state.counters["tets"] = double(tets);
  state.counters["vertices"] = double(vertices);
  state.counters["surface_vertices"] = double(tongue.num_vertices());
  char label[64];
  std::snprintf(label, sizeof label, "max_volume %.3g m3", max_tet_volume());
  state.SetLabel(label);
}
BENCHMARK(BM_tetgen)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

void BM_tet_weights(benchmark::State& state) {
  const Setup& s = setup();
  for (auto _ : state) {
    const rig::SkinWeights w = rig::bone_heat_weights(s.tongue, s.armature).weights;
    const rig::SkinWeights tw = rig::tet_weights(s.tets, w);
    benchmark::DoNotOptimize(tw.vertices.data());
  }
  state.counters["tets"] = double(s.tets.num_tets());
  // The size of the interior Laplacian's LDLᵀ factor (AMD ordering), which the corrected
  // audit mode sweeps twice per frame to carry the interior with the surface correction.
  const Eigen::SparseMatrix<double> l = rig::tet_laplacian(s.tets);
  const Eigen::Index ni = s.tets.num_interior_vertices();
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(l.bottomRightCorner(ni, ni));
  state.counters["interior"] = double(ni);
  state.counters["factor_nnz"] = double(ldlt.matrixL().nestedExpression().nonZeros());
}
BENCHMARK(BM_tet_weights)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

// Arg 0: modes (0 = lbs-vp, 1 = the four standard modes, 2 = lbs-vp-corrected);
// arg 1: worker threads.
void BM_audit(benchmark::State& state) {
  const Setup& s = setup();
  compare::AuditOptions o;
  const char* names[] = {"lbs-vp", "lbs-vp,lbs-novp,dqs-vp,dqs-novp", "lbs-vp-corrected"};
  o.modes = compare::parse_modes(names[state.range(0)]);
  o.num_threads = static_cast<int>(state.range(1));
  o.correction_anchors = s.anchors;
  const compare::VolumeAuditor auditor(s.tets, s.armature, s.tet_weights, o);
  double worst = 0.0;
  const Clock clock;
  for (auto _ : state) {
    const compare::VolumeAudit a = auditor.audit(s.animation);
    benchmark::DoNotOptimize(a.modes.data());
    worst = a.modes.front().max_abs_change;
  }
  per_frame(state, clock, double(kFrames) * double(o.modes.size())); // per frame and mode
  state.counters["frames"] = double(kFrames);
  state.counters["tets"] = double(s.tets.num_tets());
  state.counters["max_abs_dV"] = worst;
  state.SetLabel(std::string(names[state.range(0)]) + ", " + std::to_string(state.range(1)) +
                 " threads");
}
BENCHMARK(BM_audit)
    ->Args({0, 1})
    ->Args({0, 2})
    ->Args({1, 2})
    ->Args({2, 1})
    ->Args({2, 2})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();

void BM_baseline_surface_volume(benchmark::State& state) {
  const Setup& s = setup();
  rig::Skinner skinner(s.armature, s.surface_weights, s.tongue.vertices);
  const mesh::VolumeMeter meter(s.tongue);
  Eigen::MatrixX3d posed(s.tongue.num_vertices(), 3);
  double sum = 0.0;
  const Clock clock;
  for (auto _ : state) {
    for (const rig::Pose& p : s.animation.frames) {
      skinner.skin(p, posed);
      sum += meter(posed);
    }
    benchmark::DoNotOptimize(&sum);
  }
  per_frame(state, clock, double(kFrames));
  state.counters["frames"] = double(kFrames);
  state.counters["surface_vertices"] = double(s.tongue.num_vertices());
  state.SetLabel("1 thread, LBS surface + divergence volume");
}
BENCHMARK(BM_baseline_surface_volume)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

void BM_volume_correction(benchmark::State& state) {
  const Setup& s = setup();
  rig::Skinner skinner(s.armature, s.surface_weights, s.tongue.vertices);
  const rig::VolumeCorrector corrector(s.tongue, s.anchors);
  Eigen::MatrixX3d posed(s.tongue.num_vertices(), 3), moves;
  double worst_after = 0.0, worst_before = 0.0, worst_coil_mm = 0.0;
  std::size_t failures = 0;
  const Clock clock;
  for (auto _ : state) {
    for (const rig::Pose& p : s.animation.frames) {
      skinner.skin(p, posed);
      const rig::VolumeCorrectionFrame f = corrector.correct(posed, moves);
      worst_before = std::max(worst_before, std::abs(f.ratio_before - 1.0));
      worst_after = std::max(worst_after, std::abs(f.ratio_after - 1.0));
      worst_coil_mm = std::max(worst_coil_mm, f.max_coil_displacement_mm);
      failures += f.converged ? 0 : 1;
    }
  }
  per_frame(state, clock, double(kFrames));
  state.counters["frames"] = double(kFrames);
  state.counters["max_abs_dV_before"] = worst_before;
  state.counters["max_abs_dV_after"] = worst_after;
  state.counters["max_coil_mm"] = worst_coil_mm;
  state.counters["failures"] = double(failures);
  state.SetLabel("1 thread, LBS surface + VolumeCorrector");
}
BENCHMARK(BM_volume_correction)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

} // namespace

BENCHMARK_MAIN();
