#include "pipeline/compile.h"

#include "compare/report.h"
#include "compare/trajectories.h"
#include "compare/volume.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/sha256.h"
#include "ema/channel_map.h"
#include "ema/read.h"
#include "ema/trajectories.h"
#include "ik/animation.h"
#include "ik/targets.h"
#include "mesh/check.h"
#include "mesh/io.h"
#include "pipeline/example.h"
#include "rig/armature.h"
#include "rig/poser.h"
#include "rig/seeds.h"
#include "rig/surface_points.h"
#include "rig/volume_correction.h"
#include "rig/weights.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

namespace artimate::pipeline {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string where(const Config& c) {
  return c.source.empty() ? std::string("configuration") : c.source.string();
}

std::string fmt(double v, int decimals) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(decimals);
  o << v;
  return o.str();
}

// ---- inputs -----------------------------------------------------------------------------

/// Everything produce() reads, checked.
struct Inputs {
  std::vector<mesh::SurfaceMesh> parts;
  int tongue = -1;
  std::vector<mesh::Landmark> seeds;
  rig::ArmatureGraph graph;
  rig::Armature armature;
  ema::Recording recording;
  std::optional<ema::Segmentation> segmentation;
  std::vector<SourceFile> sources;
  std::vector<std::string> warnings;
};

void require_file(const Config& c, const fs::path& p, const std::string& key) {
  if (p.empty()) {
    throw InputError(where(c) + ": '" + key + "' is not set");
  }
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) {
    throw IoError(p.string() + ": no such file (from '" + key + "' in " + where(c) + ")");
  }
}

/// Checks of the configuration itself, before any file is read.
void check_config(const Config& config) {
  const std::string cfg = where(config);
  if (config.output.vtk_every < 1) {
    throw InputError(cfg + ": output.vtk_every = " + std::to_string(config.output.vtk_every) +
                     " must be at least 1");
  }
  const double smooth = config.ik.targets.smooth_hz;
  if (smooth < 0.0 || !std::isfinite(smooth)) {
    throw InputError(cfg + ": ik.target_smooth_hz = " + fmt(smooth, 3) +
                     " must be 0 (off) or a cutoff in Hz");
  }
  if (config.model.parts.empty()) {
    throw InputError(cfg + ": no model parts ([[model.parts]])");
  }
  require_file(config, config.model.seeds, "model.seeds");
  require_file(config, config.model.armature, "model.armature");
  require_file(config, config.ema.file, "ema.file");
  for (const auto& p : config.model.parts) {
    require_file(config, p.file, "model.parts." + p.name);
  }
  if (!config.media.audio.empty()) {
    require_file(config, config.media.audio, "media.audio");
  }
  if (!config.media.segmentation.empty()) {
    require_file(config, config.media.segmentation, "media.segmentation");
  }
}

std::vector<SourceFile> source_files(const Config& config) {
  std::vector<SourceFile> out;
  auto add = [&](const std::string& role, const fs::path& p) {
    if (!p.empty()) {
      out.push_back({role, p.filename().string(), sha256_hex(read_file(p))});
    }
  };
  add("ema", config.ema.file);
  add("seeds", config.model.seeds);
  add("armature", config.model.armature);
  for (const auto& p : config.model.parts) {
    add("part:" + p.name, p.file);
  }
  add("audio", config.media.audio);
  add("segmentation", config.media.segmentation);
  return out;
}

Inputs read_inputs(const Config& config) {
  check_config(config);
  const std::string cfg = where(config);
  Inputs in;
  for (const auto& p : config.model.parts) {
    mesh::ReadMeshOptions ro;
    ro.unit = config.model.unit;
    mesh::ReadMeshResult r = mesh::read_mesh(p.file, ro);
    for (auto& w : r.warnings) {
      in.warnings.push_back(std::move(w));
    }
    r.mesh.name = p.name;
    if (p.binding == PartBinding::skinned) {
      if (in.tongue >= 0) {
        throw InputError(cfg + ": parts '" + config.model.parts[static_cast<std::size_t>(in.tongue)].name +
                         "' and '" + p.name + "' are both skinned; one skinned part (the tongue) is supported");
      }
      in.tongue = static_cast<int>(in.parts.size());
      mesh::require_closed_oriented(r.mesh, p.file.string());
    }
    in.parts.push_back(std::move(r.mesh));
  }
  if (in.tongue < 0) {
    throw InputError(cfg + ": no part has binding = \"skinned\" (the tongue)");
  }
  rig::ReadSeedsOptions so;
  so.unit = config.model.unit;
  in.seeds = rig::seed_landmarks(rig::read_seeds_csv(config.model.seeds, so));
  in.graph = rig::read_armature_dot(config.model.armature);
  in.armature = rig::build_armature(in.graph, in.seeds);
  ema::ReadOptions read_options;
  read_options.format = config.ema.format;
  in.recording = ema::read_recording(config.ema.file, read_options);
  if (in.recording.num_frames() == 0) {
    throw InputError(config.ema.file.string() + ": the recording has no frames");
  }
  if (!config.ema.channel_names.empty()) {
    in.recording = ema::apply_channel_map(std::move(in.recording),
                                          ema::read_channel_map(config.ema.channel_names));
  }
  if (!config.media.segmentation.empty()) {
    in.segmentation = ema::read_segmentation(config.media.segmentation);
  }
  in.sources = source_files(config);
  return in;
}

// ---- coils ------------------------------------------------------------------------------

/// Which coil each node tracks. Column order of every trajectory: the IK (tongue) nodes, the
/// fixed nodes that have a coil, then the jaw seed.
struct CoilPlan {
  std::vector<std::string> nodes;    ///< tongue nodes, then fixed nodes
  std::vector<std::string> channels; ///< their coils
  std::size_t num_tongue = 0;
  std::optional<std::string> jaw_node;    ///< the jaw coil's seed
  std::optional<std::string> jaw_channel; ///< the jaw coil
  Eigen::Vector3d jaw_seed = Eigen::Vector3d::Zero();

  std::vector<std::string> point_names() const {
    std::vector<std::string> n = nodes;
    if (jaw_node) {
      n.push_back(*jaw_node);
    }
    return n;
  }
  std::vector<std::string> point_channels() const {
    std::vector<std::string> c = channels;
    if (jaw_channel) {
      c.push_back(*jaw_channel);
    }
    return c;
  }
};

std::string channel_list(const ema::Recording& rec) {
  std::string list;
  for (const auto& n : rec.channel_names()) {
    list += (list.empty() ? "" : ", ") + n;
  }
  return list;
}

/// The jaw coil's seed: a seed mapped to the coil in [ema.node_coils], else the seed of the
/// coil's name — the rule every other node follows.
std::string jaw_seed_name(const Config& config, const std::vector<mesh::Landmark>& seeds,
                          const std::string& coil) {
  auto has_seed = [&](const std::string& name) {
    return std::any_of(seeds.begin(), seeds.end(), [&](const mesh::Landmark& s) { return s.name == name; });
  };
  for (const auto& [node, mapped] : config.ema.node_coils) {
    if (mapped == coil && has_seed(node)) {
      return node;
    }
  }
  if (has_seed(coil)) {
    return coil;
  }
  throw InputError(config.model.seeds.string() + ": no seed for the jaw coil '" + coil +
                   "' (ema.jaw_coil in " + where(config) + "): map one to it under [ema.node_coils] " +
                   "(e.g. Jaw = \"" + coil + "\") or name a seed '" + coil + "'");
}

CoilPlan plan_coils(const Config& config, const Inputs& in) {
  CoilPlan plan;
  std::vector<std::string> fixed_nodes, fixed_channels;
  for (const auto& node : in.graph.nodes) {
    const auto it = config.ema.node_coils.find(node.name);
    const std::string coil = it == config.ema.node_coils.end() ? node.name : it->second;
    if (in.recording.find_channel(coil) < 0) {
      if (node.is_fixed) {
        continue; // a fixed node (the root) needs no coil
      }
      throw InputError(config.ema.file.string() + ": no coil '" + coil + "' for armature node " +
                       node.name + " (" + config.model.armature.string() + "); channels: " +
                       channel_list(in.recording) + " — map it under [ema.node_coils] in " + where(config));
    }
    (node.is_fixed ? fixed_nodes : plan.nodes).push_back(node.name);
    (node.is_fixed ? fixed_channels : plan.channels).push_back(coil);
  }
  plan.num_tongue = plan.nodes.size();
  plan.nodes.insert(plan.nodes.end(), fixed_nodes.begin(), fixed_nodes.end());
  plan.channels.insert(plan.channels.end(), fixed_channels.begin(), fixed_channels.end());
  if (config.ema.jaw_coil) {
    in.recording.channel_index(*config.ema.jaw_coil); // throws naming the channels
    plan.jaw_channel = config.ema.jaw_coil;
    plan.jaw_node = jaw_seed_name(config, in.seeds, *config.ema.jaw_coil);
    for (const auto& s : in.seeds) {
      if (s.name == *plan.jaw_node) {
        plan.jaw_seed = s.position;
      }
    }
  }
  ema::CoilRoles roles;
  roles.reference = config.ema.preprocess.reference_coils;
  roles.jaw = config.ema.jaw_coil.value_or("");
  roles.tongue = plan.channels;
  roles.validate(in.recording);
  return plan;
}

std::vector<CoilInfo> coil_infos(const Config& config, const CoilPlan& plan,
                                 const std::vector<mesh::Landmark>& seeds) {
  auto seed_of = [&](const std::string& node) {
    for (const auto& s : seeds) {
      if (s.name == node) {
        return s.position;
      }
    }
    return Eigen::Vector3d::Constant(kNaN).eval();
  };
  std::vector<CoilInfo> out;
  for (std::size_t k = 0; k < plan.nodes.size(); ++k) {
    out.push_back({plan.channels[k], plan.nodes[k], k < plan.num_tongue ? CoilRole::tongue : CoilRole::fixed,
                   seed_of(plan.nodes[k])});
  }
  if (plan.jaw_node) {
    out.push_back({*plan.jaw_channel, *plan.jaw_node, CoilRole::jaw, plan.jaw_seed});
  }
  for (const auto& r : config.ema.preprocess.reference_coils) {
    out.push_back({r, "", CoilRole::reference, Eigen::Vector3d::Constant(kNaN)});
  }
  return out;
}

// ---- stages -----------------------------------------------------------------------------

/// The stage options produce() derives from the configuration.
ema::PreprocessOptions preprocess_options(const Config& config) {
  ema::PreprocessOptions o = config.ema.preprocess;
  o.resample_hz = config.output.frame_rate_hz;
  o.head.reference_frame = config.ik.targets.reference_frame;
  o.keep_measured = true;
  return o;
}

std::vector<std::string> preprocess_warnings(const ema::PreprocessReport& r) {
  std::vector<std::string> w;
  if (r.repair && !r.repair->unrepaired.empty()) {
    w.push_back(std::to_string(r.repair->unrepaired.size()) +
                " gap(s) were too long or at an end to repair; those frames have no target "
                "(see validation/report.json)");
  }
  return w;
}

/// Checks that need the preprocessed frame count and rate.
void check_frames(const Config& config, std::int64_t num_frames, double rate) {
  const std::string cfg = where(config);
  if (config.ik.targets.reference_frame >= num_frames) {
    throw InputError(cfg + ": ema.reference_frame = " + std::to_string(config.ik.targets.reference_frame) +
                     " but the recording has " + std::to_string(num_frames) + " frames");
  }
  for (const std::int64_t f : config.output.vtk_frames) {
    if (f < 0 || f >= num_frames) {
      throw InputError(cfg + ": output.vtk_frames lists frame " + std::to_string(f) +
                       " but the output has frames 0 to " + std::to_string(num_frames - 1) + " (" +
                       fmt(rate, 1) + " Hz)");
    }
  }
  const double smooth = config.ik.targets.smooth_hz;
  if (smooth > 0.0 && !(smooth < rate / 2)) {
    throw InputError(cfg + ": ik.target_smooth_hz = " + fmt(smooth, 3) +
                     " Hz must be below half the output rate (" + fmt(rate / 2, 3) + " Hz)");
  }
}

/// Targets (smoothed as configured) and the measured coils carried the same way, as the
/// bundle's trajectories: the plan's nodes, then the jaw seed moved by the jaw.
struct TargetStage {
  ik::CoilTargets targets;       ///< from the preprocessed recording
  PointTrajectories target_points; ///< bundle.targets
  PointTrajectories coil_points;   ///< bundle.coils (as measured, unsmoothed)
};

PointTrajectories with_jaw_point(const PointTrajectories& nodes, const CoilPlan& plan,
                                 const ik::CoilTargets& t) {
  PointTrajectories out(plan.point_names(), nodes.num_frames(), nodes.rate_hz(), nodes.start_time_s());
  for (std::int64_t f = 0; f < nodes.num_frames(); ++f) {
    for (int k = 0; k < nodes.num_points(); ++k) {
      out.position(f, k) = nodes.position(f, k);
    }
    if (plan.jaw_node && t.has_jaw) {
      out.position(f, nodes.num_points()) = t.jaw[static_cast<std::size_t>(f)].apply(plan.jaw_seed);
    }
  }
  return out;
}

TargetStage make_targets(const Config& config, const CoilPlan& plan, const ema::PreprocessResult& pre,
                         const std::vector<mesh::Landmark>& seeds) {
  ik::TargetOptions to = config.ik.targets;
  to.jaw_node = plan.jaw_node;
  TargetStage s;
  s.targets = ik::targets_from_coils(
      ema::to_trajectories(pre.recording, plan.point_channels(), plan.point_names()), seeds, to);
  to.smooth_hz = 0.0; // the measured coils stay as measured
  const ik::CoilTargets measured = ik::targets_from_coils(
      ema::to_trajectories(*pre.measured, plan.point_channels(), plan.point_names()), seeds, to);
  s.target_points = with_jaw_point(s.targets.targets, plan, s.targets);
  s.coil_points = with_jaw_point(measured.targets, plan, measured);
  return s;
}

std::vector<int> first_points(std::size_t n) {
  std::vector<int> idx(n);
  for (std::size_t i = 0; i < n; ++i) {
    idx[i] = static_cast<int>(i);
  }
  return idx;
}

/// The exported model: parts at rest, their weights, the armature, the animation, the jaw.
rig::SkinnedModel assemble_model(const Config& config, Inputs& in, const rig::SkinWeights& heat,
                                 ik::AnimationSolution& ik, const CoilPlan& plan) {
  rig::SkinnedModel model;
  model.name = config.name;
  for (std::size_t i = 0; i < in.parts.size(); ++i) {
    const PartBinding b = config.model.parts[i].binding;
    if (b == PartBinding::skinned) {
      model.weights.emplace_back(heat);
    } else if (b == PartBinding::jaw) {
      model.weights.emplace_back(rig::jaw_weights(in.parts[i].num_vertices(), in.armature));
    } else {
      model.weights.emplace_back(std::nullopt);
    }
  }
  model.parts = std::move(in.parts);
  model.armature = in.armature;
  model.animation = std::move(ik.animation);
  model.jaw_joint_head = plan.jaw_seed;
  return model;
}

/// Virtual coils: the bound seeds posed like the tongue (its morph targets carried to the
/// points), then the jaw seed moved by the jaw. With `morphs` false, without morph targets.
PointTrajectories virtual_coils(const rig::SkinnedModel& model, int tongue,
                                const rig::SurfacePointBinding& binding, const CoilPlan& plan,
                                rig::SkinningMethod method, bool morphs, const PointTrajectories& like) {
  rig::SkinnedModel points;
  mesh::SurfaceMesh cloud;
  cloud.vertices = binding.rest;
  points.parts.push_back(std::move(cloud));
  points.weights.emplace_back(binding.weights);
  points.armature = model.armature;
  points.animation = model.animation;
  for (const auto& m : model.morph_targets) {
    if (m.part != tongue || !morphs) {
      continue;
    }
    rig::SkinnedModel::MorphTarget pm{m.name, 0, Eigen::MatrixX3d::Zero(binding.rest.rows(), 3), m.weights};
    for (std::size_t k = 0; k < binding.anchors.size(); ++k) {
      const mesh::SurfacePoint& a = binding.anchors[k];
      for (int c = 0; c < 3; ++c) {
        pm.displacements.row(static_cast<Eigen::Index>(k)) +=
            a.bary[c] * m.displacements.row(model.parts[static_cast<std::size_t>(tongue)].faces(a.face, c));
      }
    }
    points.morph_targets.push_back(std::move(pm));
  }
  rig::SkinningOptions so;
  so.method = method;
  rig::Poser poser(points, so);
  PointTrajectories out(like.names(), like.num_frames(), like.rate_hz(), like.start_time_s());
  Eigen::MatrixX3d posed;
  for (std::int64_t f = 0; f < out.num_frames(); ++f) {
    poser.pose(0, static_cast<std::size_t>(f), posed);
    for (Eigen::Index k = 0; k < posed.rows(); ++k) {
      out.position(f, static_cast<int>(k)) = posed.row(k).transpose();
    }
    if (plan.jaw_node) {
      out.position(f, static_cast<int>(posed.rows())) =
          model.animation.frames[static_cast<std::size_t>(f)].jaw.apply(plan.jaw_seed);
    }
  }
  return out;
}

/// The analysis surface's volume per frame (the tongue posed with its morph targets).
std::vector<double> tongue_volumes(const rig::SkinnedModel& model, int tongue, rig::SkinningMethod method) {
  rig::SkinningOptions so;
  so.method = method;
  rig::Poser poser(model, so);
  const mesh::VolumeMeter volume_of(model.parts[static_cast<std::size_t>(tongue)]);
  std::vector<double> v(model.animation.frames.size());
  Eigen::MatrixX3d posed;
  for (std::size_t f = 0; f < v.size(); ++f) {
    poser.pose(static_cast<std::size_t>(tongue), f, posed);
    v[f] = volume_of(posed);
  }
  return v;
}

compare::TrajectoryComparison fidelity(const PointTrajectories& reference, const PointTrajectories& model,
                                       const std::optional<ema::Segmentation>& segmentation) {
  if (segmentation && !segmentation->tiers.empty()) {
    return compare::compare_trajectories(reference, model, segmentation->tiers[0]);
  }
  return compare::compare_trajectories(reference, model);
}

/// The driven points (tongue nodes and the jaw) and the fixed ones.
struct PointGroups {
  std::vector<int> driven, fixed;
};
PointGroups point_groups(const CoilPlan& plan) {
  PointGroups g;
  for (std::size_t k = 0; k < plan.nodes.size(); ++k) {
    (k < plan.num_tongue ? g.driven : g.fixed).push_back(static_cast<int>(k));
  }
  if (plan.jaw_node) {
    g.driven.push_back(static_cast<int>(plan.nodes.size()));
  }
  return g;
}

void measure_fidelity(Bundle& b, const CoilPlan& plan, const ik::AnimationSolution& ik,
                      const std::optional<PointTrajectories>& uncorrected) {
  ProductionRecord& r = *b.production;
  const PointGroups g = point_groups(plan);
  const PointTrajectories driven = b.virtual_coils.select(g.driven);
  r.validation.virtual_vs_targets = fidelity(b.targets.select(g.driven), driven, b.segmentation);
  r.validation.virtual_vs_coils = fidelity(b.coils.select(g.driven), driven, b.segmentation);
  if (!g.fixed.empty()) {
    r.fixed_vs_coils = fidelity(b.coils.select(g.fixed), b.virtual_coils.select(g.fixed), b.segmentation);
  }
  r.validation.ik_residuals = compare::ik_residual_stats(ik.nodes, ik.residual_m, ik.reached);
  const mesh::SurfaceMesh& tongue = b.tongue();
  r.validation.tongue_volume =
      compare::volume_series_stats(mesh::VolumeMeter(tongue)(tongue.vertices), r.tongue_volumes_m3);
  if (r.volume_correction && uncorrected) {
    r.volume_correction->rmse_corrected_mm = r.validation.virtual_vs_targets->overall.rmse_mm;
    r.volume_correction->rmse_uncorrected_mm =
        fidelity(b.targets.select(g.driven), uncorrected->select(g.driven), b.segmentation).overall.rmse_mm;
  }
}

TongueFrame tongue_frame(const mesh::SurfaceMesh& tongue, const rig::Armature& armature) {
  compare::ShapeOptions so;
  so.long_axis = rig::long_axis(armature);
  const compare::ShapeReference ref(tongue, so);
  TongueFrame t;
  t.plane = ref.plane();
  t.plane_fit_rms_m = ref.plane_fit_rms_m();
  t.long_axis = so.long_axis;
  return t;
}

} // namespace

VtkOutput vtk_output(const Config& config, std::int64_t num_frames) {
  VtkOutput out;
  if (!config.output.vtk_frames.empty()) {
    for (const std::int64_t f : config.output.vtk_frames) {
      if (f < 0 || f >= num_frames) {
        throw InputError(where(config) + ": output.vtk_frames lists frame " + std::to_string(f) +
                         " but the output has frames 0 to " + std::to_string(num_frames - 1));
      }
    }
    out.frames = config.output.vtk_frames;
    std::sort(out.frames.begin(), out.frames.end());
    out.frames.erase(std::unique(out.frames.begin(), out.frames.end()), out.frames.end());
    return out;
  }
  if (config.output.vtk_every < 1) {
    throw InputError(where(config) + ": output.vtk_every = " + std::to_string(config.output.vtk_every) +
                     " must be at least 1");
  }
  for (std::int64_t f = 0; f < num_frames; f += config.output.vtk_every) {
    out.frames.push_back(f);
  }
  return out;
}

Bundle produce(const Config& config, const ProgressCallback& progress) {
  report(progress, "reading", 0.0);
  Inputs in = read_inputs(config);
  const CoilPlan plan = plan_coils(config, in);
  // An MVIEW session carries its audio: it becomes audio.wav unless media.audio is given.
  const bool has_mview_audio = in.recording.metadata().count("mview.audio_samples") > 0;

  report(progress, "preprocessing", 0.1);
  ema::PreprocessResult pre = ema::preprocess(std::move(in.recording), preprocess_options(config));
  check_frames(config, pre.recording.num_frames(), pre.recording.sample_rate_hz());

  report(progress, "targets", 0.2);
  TargetStage targets = make_targets(config, plan, pre, in.seeds);

  report(progress, "weights", 0.3);
  const mesh::SurfaceMesh& tongue = in.parts[static_cast<std::size_t>(in.tongue)];
  const rig::BoneHeatResult heat = rig::bone_heat_weights(tongue, in.armature, config.model.bone_heat);

  report(progress, "ik", 0.4);
  ik::AnimationOptions ao;
  ao.solve = config.ik.solve;
  ao.weight = targets.targets.weight;
  ao.orientation_weight_m = config.ik.orientation_weight_m;
  ik::AnimationSolution ik = ik::solve_animation(
      in.armature, targets.targets.targets.select(first_points(plan.num_tongue)), targets.targets.jaw, ao,
      [&](std::string_view stage, double f) { report(progress, stage, 0.4 + 0.3 * f); });

  Bundle b;
  b.name = config.name;
  b.tongue_part = in.tongue;
  b.tongue_frame = tongue_frame(tongue, in.armature);
  b.virtual_coil_binding = rig::bind_surface_points(tongue, heat.weights, [&] {
    Eigen::MatrixX3d rest(static_cast<Eigen::Index>(plan.nodes.size()), 3);
    for (std::size_t k = 0; k < plan.nodes.size(); ++k) {
      rest.row(static_cast<Eigen::Index>(k)) =
          std::find_if(in.seeds.begin(), in.seeds.end(), [&](const mesh::Landmark& s) {
            return s.name == plan.nodes[k];
          })->position.transpose();
    }
    return rest;
  }());
  b.model = assemble_model(config, in, heat.weights, ik, plan);
  for (const auto& p : config.model.parts) {
    b.bindings.push_back(p.binding);
  }
  b.skinning = config.output.skinning;
  b.coils_info = coil_infos(config, plan, in.seeds);
  b.targets = std::move(targets.target_points);
  b.coils = std::move(targets.coil_points);
  b.segmentation = std::move(in.segmentation);
  b.audio = config.media.audio;
  if (b.audio.empty() && has_mview_audio) {
    b.audio = config.ema.file;
  }

  ProductionRecord& r = b.production.emplace();
  r.config = config;
  r.sources = std::move(in.sources);
  r.preprocessing = pre.report;
  r.missing_coil_samples = targets.targets.missing_samples;
  r.layout_fit = targets.targets.layout_fit;
  r.target_smoothing = targets.targets.smoothing;
  r.ik_residual_m = ik.residual_m;
  r.ik_angle_error_rad = ik.angle_error_rad;
  r.ik_oriented = ik.oriented;
  r.ik_nodes = ik.nodes;
  r.unreached_targets = ik.unreached_samples;
  r.frames_not_converged = ik.frames_not_converged;
  r.mean_iterations = ik.mean_iterations;
  r.max_iterations = ik.max_iterations;
  r.vertices_without_visible_bone = heat.num_vertices_without_visible_bone;
  r.fallback_components = heat.num_fallback_components;

  report(progress, "posing", 0.7);
  std::optional<PointTrajectories> uncorrected;
  if (config.output.volume_correction) {
    // Solved under LBS, the method the exports carry, so model.glb replays it exactly.
    const rig::AnimationVolumeCorrection corr = rig::correct_animation_volume(
        b.model, b.tongue_part, b.virtual_coil_binding.rest, rig::SkinningMethod::lbs,
        config.output.correction);
    b.model.morph_targets = corr.morph_targets(b.tongue_part);
    VolumeCorrectionRecord vc;
    vc.options = config.output.correction;
    vc.solved = corr.summary;
    rig::SkinnedModel plain = b.model;
    plain.morph_targets.clear();
    vc.analysis_before = compare::volume_series_stats(mesh::VolumeMeter(b.tongue())(b.tongue().vertices),
                                                      tongue_volumes(plain, b.tongue_part, b.skinning));
    r.volume_correction = vc;
    uncorrected = virtual_coils(b.model, b.tongue_part, b.virtual_coil_binding, plan, b.skinning, false, b.targets);
  }
  b.virtual_coils = virtual_coils(b.model, b.tongue_part, b.virtual_coil_binding, plan, b.skinning, true, b.targets);
  r.tongue_volumes_m3 = tongue_volumes(b.model, b.tongue_part, b.skinning);

  report(progress, "fidelity", 0.8);
  measure_fidelity(b, plan, ik, uncorrected);
  b.warnings = std::move(in.warnings);
  for (auto& w : preprocess_warnings(pre.report)) {
    b.warnings.push_back(std::move(w));
  }
  if (heat.used_fallback) {
    b.warnings.push_back(b.tongue().name + ": " + std::to_string(heat.num_fallback_components) +
                         " component(s) saw no bone; they took heat from the nearest bone");
  }
  report(progress, "produced", 0.85);
  return b;
}

CompileResult compile(const Config& config, const CompileOptions& options,
                      const ProgressCallback& progress) {
  const fs::path out_dir = config.output.dir.empty() ? fs::path("out") : config.output.dir;
  CompileResult result;
  result.bundle_dir = out_dir / config.name;
  // Refuse an existing bundle before the (possibly long) work, not after it.
  {
    std::error_code ec;
    if (!options.replace && fs::exists(result.bundle_dir, ec)) {
      throw OutputExistsError(result.bundle_dir);
    }
  }
  result.bundle = produce(config, progress);
  BundleWriteOptions wo;
  wo.replace = options.replace;
  if (config.output.vtk) {
    wo.vtk = vtk_output(config, result.bundle.num_frames());
  }
  report(progress, "writing", 0.85);
  result.files = write_bundle(result.bundle, result.bundle_dir, wo,
                              [&](std::string_view stage, double f) { report(progress, stage, 0.85 + 0.15 * f); });
  report(progress, "done", 1.0);
  return result;
}

CompileResult compile_default(const fs::path& out_dir, const CompileOptions& options,
                              const ProgressCallback& progress) {
  std::random_device rd;
  const fs::path tmp = fs::temp_directory_path() /
                       ("artimate-default-" + std::to_string(rd()) + std::to_string(rd()));
  struct Cleanup {
    fs::path p;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(p, ec);
    }
  } cleanup{tmp};
  {
    // Refuse an existing bundle before generating the example (espeak-ng, simulation).
    Config probe = example_config(tmp);
    if (options.adjust_default) {
      options.adjust_default(probe);
    }
    std::error_code ec;
    const fs::path bundle = out_dir / probe.name;
    if (!options.replace && fs::exists(bundle, ec)) {
      throw OutputExistsError(bundle);
    }
  }
  report(progress, "embedded default", 0.0);
  write_example(tmp, {});
  Config config = read_config(tmp / "artimate.toml");
  if (options.adjust_default) {
    options.adjust_default(config);
  }
  config.output.dir = out_dir;
  return compile(config, options, progress);
}

std::string compile_summary(const CompileResult& result) {
  const Bundle& b = result.bundle;
  const ProductionRecord& r = *b.production;
  const std::int64_t nf = b.num_frames();
  const double rate = b.frame_rate_hz();
  std::ostringstream s;
  s << "compiled " << b.name << ": " << nf << " frames at " << fmt(rate, 1) << " Hz ("
    << fmt(double(nf) / rate, 2) << " s), " << b.model.armature.bones.size() << " bones, "
    << b.tongue().num_vertices() << " tongue vertices\n";
  s << compare::summary(r.validation);
  s << "  IK: mean " << fmt(r.mean_iterations, 1) << " iterations/frame, " << r.unreached_targets
    << " unreached target samples\n";
  if (r.fixed_vs_coils) {
    s << "  fixed (not driven):";
    for (std::size_t k = 0; k < r.fixed_vs_coils->coils.size(); ++k) {
      const compare::ErrorStats& e = r.fixed_vs_coils->per_coil[k];
      s << (k ? "," : "") << " " << r.fixed_vs_coils->coils[k] << " virtual coil vs coil RMSE "
        << fmt(e.rmse_mm, 3) << " / max " << fmt(e.max_mm, 3) << " mm";
    }
    s << "\n";
  }
  if (r.volume_correction) {
    const VolumeCorrectionRecord& v = *r.volume_correction;
    const compare::VolumeSeriesStats& after = *r.validation.tongue_volume;
    s << "  volume correction: V/V0 " << fmt(v.analysis_before.min_ratio, 4) << ".."
      << fmt(v.analysis_before.max_ratio, 4) << " -> " << fmt(after.min_ratio, 4) << ".."
      << fmt(after.max_ratio, 4) << ", max |alpha| " << fmt(v.solved.max_abs_alpha_mm, 3)
      << " mm, virtual coil RMSE vs targets +" << fmt(v.rmse_corrected_mm - v.rmse_uncorrected_mm, 4)
      << " mm, " << v.solved.frames_not_converged << " frames not converged\n";
  }
  const bool corrected = !b.model.morph_targets.empty();
  s << "  skinning: exports lbs" << (corrected ? " (model.glb with morph targets, model.dae without)" : "")
    << ", virtual coils and volume " << rig::to_string(b.skinning) << (corrected ? ", corrected" : "") << "\n";
  s << "  wrote " << result.bundle_dir.string() << "/: ";
  std::size_t vtk_files = 0;
  bool first = true;
  for (const auto& f : result.files) {
    if (f.rfind("vtk/", 0) == 0 && f != "vtk/model.pvd") {
      ++vtk_files;
      continue;
    }
    s << (first ? "" : ", ") << f;
    first = false;
  }
  if (vtk_files > 0) {
    s << " and " << vtk_files << " vtk/*.vtp files";
  }
  s << "\n";
  return s.str();
}

} // namespace artimate::pipeline
