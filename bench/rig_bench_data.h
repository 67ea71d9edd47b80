#pragma once
// The rig the rig benchmarks (bench/rig_bench.cpp) and the Blender comparison
// (bench/blender_rig_bench.py, through the JSON that rig_bench --export-blender writes) share:
// the embedded default tongue at a chosen resolution, the default 8-node armature, and IK
// targets from a SIMULATED session (synth/simulate.h: the built-in corpus sentences, no noise,
// no head motion, no dropouts; it is not speech data) turned into per-frame targets exactly
// as `artimate compile` does (ik::targets_from_coils, reference frame 0, jaw from its coil).

#include "core/rigid.h"
#include "data/default_model.h"
#include "ema/trajectories.h"
#include "synth/simulate.h"
#include "ik/solver.h"
#include "ik/targets.h"
#include "mesh/surface_mesh.h"
#include "rig/armature.h"

#include <string>
#include <vector>

namespace artimate::bench {

struct RigData {
  mesh::SurfaceMesh tongue;
  std::vector<mesh::Landmark> seeds;
  rig::Armature armature;
  std::vector<std::string> nodes;                ///< nodes with a coil (IK targets), then "Jaw"
  std::vector<std::vector<ik::Target>> targets;  ///< per frame
  std::vector<RigidTransform> jaw;               ///< per frame, jaw motion relative to rest
  double rate_hz = 200.0;
};

inline RigData make_rig_data(int tongue_vertices, double duration_s, double rate_hz) {
  RigData d;
  d.rate_hz = rate_hz;
  model::ModelOptions mo;
  mo.tongue_vertices = tongue_vertices;
  d.tongue = model::make_tongue(mo);
  const std::vector<model::Seed> seeds = model::default_seeds();
  d.seeds = model::seed_landmarks(seeds);
  const rig::ArmatureGraph graph =
      rig::parse_armature_dot(model::default_armature_dot(), "default_armature.dot");
  d.armature = rig::build_armature(graph, d.seeds);

  std::vector<std::string> names;
  std::vector<Eigen::Vector3d> rest;
  for (const model::Seed& s : seeds) {
    names.push_back(s.name);
    rest.push_back(s.position);
  }
  const synth::CoilLayout layout = synth::make_coil_layout(names, rest);
  synth::CorpusOptions co;
  co.duration_s = duration_s;
  synth::SimulateOptions so;
  so.sample_rate_hz = rate_hz;
  so.noise_sigma_m = 0.0;
  const ema::Recording rec = synth::simulate(synth::corpus_phones(co), layout, so);

  // As pipeline/compile.cpp: every armature node with a coil of its name, then the jaw coil.
  std::vector<std::string> channels;
  for (const rig::ArmatureNode& n : graph.nodes) {
    if (rec.find_channel(n.name) >= 0) {
      channels.push_back(n.name);
    }
  }
  channels.push_back("Jaw");
  ik::TargetOptions to;
  to.jaw_node = "Jaw";
  const ik::CoilTargets ct = ik::targets_from_coils(ema::to_trajectories(rec, channels), d.seeds, to);
  d.nodes = channels;
  d.targets.resize(static_cast<std::size_t>(rec.num_frames()));
  for (std::int64_t f = 0; f < rec.num_frames(); ++f) {
    for (int k = 0; k < ct.targets.num_points(); ++k) {
      if (ct.targets.is_valid(f, k)) {
        d.targets[static_cast<std::size_t>(f)].push_back(
            {ct.targets.names()[static_cast<std::size_t>(k)], ct.targets.position(f, k), ct.weight});
      }
    }
  }
  d.jaw = ct.jaw;
  return d;
}

} // namespace artimate::bench
