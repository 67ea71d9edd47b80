#include "pipeline/compile.h"

#include "core/error.h"
#include "core/file_io.h"
#include "core/sha256.h"
#include "compare/report.h"
#include "compare/trajectories.h"
#include "compare/volume.h"
#include "ema/channel_map.h"
#include "ema/filter.h"
#include "ema/head_correct.h"
#include "ema/read.h"
#include "ema/repair.h"
#include "ema/segmentation.h"
#include "ema/write.h"
#include "ik/solver.h"
#include "ik/targets.h"
#include "mesh/check.h"
#include "mesh/io.h"
#include "mesh/measures.h"
#include "pipeline/bundle.h"
#include "pipeline/example.h"
#include "rig/armature.h"
#include "rig/seeds.h"
#include "rig/skinning.h"
#include "rig/volume_correction.h"
#include "rig/weights.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <sstream>

namespace artimate::pipeline {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string where(const Config& c) {
  return c.source.empty() ? std::string("configuration") : c.source.string();
}

void require_file(const Config& c, const fs::path& p, const std::string& key) {
  if (p.empty()) {
    throw InputError(where(c) + ": '" + key + "' is not set");
  }
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) {
    throw IoError(p.string() + ": no such file (from '" + key + "' in " + where(c) + ")");
  }
}

/// Closest point on a triangle mesh to p, as (face, barycentric coordinates).
struct SurfacePoint {
  Eigen::Index face = -1;
  Eigen::Vector3d bary = Eigen::Vector3d::Zero();
};

Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  // Ericson, Real-Time Collision Detection, 5.1.5; returns barycentric (u, v, w).
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return {1 - v, v, 0};
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return {1 - w, 0, w};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - w, w};
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return {1 - v - w, v, w};
}

SurfacePoint closest_surface_point(const mesh::SurfaceMesh& m, const Eigen::Vector3d& p) {
  SurfacePoint best;
  double best_d = std::numeric_limits<double>::infinity();
  for (Eigen::Index f = 0; f < m.num_faces(); ++f) {
    const Eigen::Vector3d a = m.vertices.row(m.faces(f, 0));
    const Eigen::Vector3d b = m.vertices.row(m.faces(f, 1));
    const Eigen::Vector3d c = m.vertices.row(m.faces(f, 2));
    const Eigen::Vector3d w = closest_on_triangle(p, a, b, c);
    const double d = (w[0] * a + w[1] * b + w[2] * c - p).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best.face = f;
      best.bary = w;
    }
  }
  return best;
}

/// Frame-major recording of named point trajectories (metres), for validation/*.pos.
ema::Recording trajectories_recording(const std::vector<std::string>& names,
                                      const std::vector<std::vector<Eigen::Vector3d>>& frames,
                                      double rate, double t0, const std::string& what) {
  ema::Recording r(names, static_cast<std::int64_t>(frames.size()), rate);
  r.set_time_origin_s(t0);
  for (std::size_t f = 0; f < frames.size(); ++f) {
    for (std::size_t c = 0; c < names.size(); ++c) {
      const Eigen::Vector3d& p = frames[f][c];
      r.position(static_cast<std::int64_t>(f), static_cast<int>(c)) = p;
      r.set_valid(static_cast<std::int64_t>(f), static_cast<int>(c), p.allFinite());
    }
  }
  r.metadata()["header.Content"] = what;
  r.metadata()["header.Frame"] = "model (x forward, y left, z up), mm";
  r.metadata()["header.Software"] = "Artimate";
  return r;
}

std::string fmt(double v, int decimals) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(decimals);
  o << v;
  return o.str();
}


/// Zero-phase low-pass of the IK targets (and the jaw's translation) over the output frames.
/// It goes through ema::smooth on a recording with one channel per node, so a missing target
/// splits the signal into runs exactly as a missing coil sample does in [ema].smooth_hz.
nlohmann::json smooth_targets(ik::CoilTargets& targets, const std::vector<std::string>& nodes,
                              double rate, double cutoff_hz) {
  const auto F = static_cast<std::int64_t>(targets.frames.size());
  std::vector<std::string> names;
  for (const auto& n : nodes) {
    names.push_back("node:" + n);
  }
  const int jaw_channel = targets.has_jaw ? static_cast<int>(names.size()) : -1;
  if (targets.has_jaw) {
    names.push_back("jaw translation");
  }
  ema::Recording r(names, F, rate);
  for (std::int64_t f = 0; f < F; ++f) {
    for (const ik::Target& t : targets.frames[static_cast<std::size_t>(f)]) {
      const auto k = std::find(nodes.begin(), nodes.end(), t.node) - nodes.begin();
      if (k < static_cast<std::ptrdiff_t>(nodes.size()) && t.position.allFinite()) {
        r.position(f, static_cast<int>(k)) = t.position;
        r.set_valid(f, static_cast<int>(k), true);
      }
    }
    if (jaw_channel >= 0) {
      r.position(f, jaw_channel) = targets.jaw[static_cast<std::size_t>(f)].translation;
      r.set_valid(f, jaw_channel, true);
    }
  }
  const ema::SmoothResult smoothed = ema::smooth(std::move(r), cutoff_hz);
  for (std::int64_t f = 0; f < F; ++f) {
    for (ik::Target& t : targets.frames[static_cast<std::size_t>(f)]) {
      const auto k = std::find(nodes.begin(), nodes.end(), t.node) - nodes.begin();
      if (k < static_cast<std::ptrdiff_t>(nodes.size()) &&
          smoothed.recording.is_valid(f, static_cast<int>(k))) {
        t.position = smoothed.recording.position(f, static_cast<int>(k));
      }
    }
    if (jaw_channel >= 0) {
      targets.jaw[static_cast<std::size_t>(f)].translation =
          smoothed.recording.position(f, jaw_channel);
    }
  }
  return {{"cutoff_hz", cutoff_hz},
          {"filter", "zero-phase Butterworth, order " + std::to_string(smoothed.filter.order) +
                         " per pass (forward-backward)"},
          {"runs", smoothed.num_runs},
          {"short_runs", smoothed.short_runs.size()}};
}

/// Per-recording statistics of the volume correction.
struct VolumeCorrectionStats {
  double max_abs_alpha_mm = 0.0;
  double max_vertex_displacement_mm = 0.0;
  double max_coil_displacement_mm = 0.0;
  std::int64_t frames = 0;
  std::int64_t frames_not_converged = 0;
  double before_min = std::numeric_limits<double>::infinity();
  double before_max = -std::numeric_limits<double>::infinity();
  double after_min = std::numeric_limits<double>::infinity();
  double after_max = -std::numeric_limits<double>::infinity();

  void add(const rig::VolumeCorrectionFrame& f) {
    ++frames;
    frames_not_converged += f.converged ? 0 : 1;
    if (f.converged) {
      max_abs_alpha_mm = std::max(max_abs_alpha_mm, std::abs(f.alpha_m) * 1e3);
    }
    max_vertex_displacement_mm = std::max(max_vertex_displacement_mm, f.max_vertex_displacement_mm);
    max_coil_displacement_mm = std::max(max_coil_displacement_mm, f.max_coil_displacement_mm);
    before_min = std::min(before_min, f.ratio_before);
    before_max = std::max(before_max, f.ratio_before);
    after_min = std::min(after_min, f.ratio_after);
    after_max = std::max(after_max, f.ratio_after);
  }
  nlohmann::json to_json() const {
    return {{"max_abs_alpha_mm", max_abs_alpha_mm},
            {"max_vertex_displacement_mm", max_vertex_displacement_mm},
            {"max_coil_displacement_mm", max_coil_displacement_mm},
            {"frames", frames},
            {"frames_not_converged", frames_not_converged},
            {"ratio_before", {{"min", before_min}, {"max", before_max}}},
            {"ratio_after", {{"min", after_min}, {"max", after_max}}}};
  }
};

/// The columns `cols` of frame-major trajectories.
Trajectories select_columns(const Trajectories& t, const std::vector<std::size_t>& cols) {
  Trajectories out(t.size());
  for (std::size_t f = 0; f < t.size(); ++f) {
    for (const std::size_t c : cols) {
      out[f].push_back(t[f][c]);
    }
  }
  return out;
}

} // namespace

rig::SkinningMethod parse_skinning_method(const std::string& name, const std::string& where) {
  if (name == "lbs") {
    return rig::SkinningMethod::lbs;
  }
  if (name == "dqs") {
    return rig::SkinningMethod::dqs;
  }
  throw InputError(where + ": skinning method '" + name +
                   "' is not one of lbs (linear blend), dqs (dual quaternion)");
}

Production produce(const Config& config, const ProgressCallback& progress) {
  Production result;
  const std::string cfg = where(config);

  // ---- inputs, all checked before anything is written -------------------------------
  report(progress, "reading", 0.0);
  const rig::SkinningMethod analysis_skinning = parse_skinning_method(config.skinning, cfg);
  if (config.vtk_every < 1) {
    throw InputError(cfg + ": output.vtk_every = " + std::to_string(config.vtk_every) +
                     " must be at least 1");
  }
  if (config.target_smooth_hz < 0.0 || !std::isfinite(config.target_smooth_hz)) {
    throw InputError(cfg + ": ik.target_smooth_hz = " + fmt(config.target_smooth_hz, 3) +
                     " must be 0 (off) or a cutoff in Hz");
  }
  if (config.parts.empty()) {
    throw InputError(cfg + ": no model parts ([[model.parts]])");
  }
  require_file(config, config.seeds, "model.seeds");
  require_file(config, config.armature, "model.armature");
  require_file(config, config.ema_file, "ema.file");
  for (const auto& p : config.parts) {
    require_file(config, p.file, "model.parts." + p.name);
  }
  if (!config.audio.empty()) {
    require_file(config, config.audio, "media.audio");
  }
  if (!config.segmentation.empty()) {
    require_file(config, config.segmentation, "media.segmentation");
  }

  std::vector<mesh::SurfaceMesh> parts;
  int skinned_part = -1;
  for (const auto& p : config.parts) {
    mesh::ReadMeshOptions ro;
    ro.unit = config.model_unit;
    mesh::ReadMeshResult r = mesh::read_mesh(p.file, ro);
    for (auto& w : r.warnings) {
      result.warnings.push_back(std::move(w));
    }
    r.mesh.name = p.name;
    if (p.binding == PartBinding::skinned) {
      if (skinned_part >= 0) {
        throw InputError(cfg + ": parts '" + config.parts[skinned_part].name + "' and '" + p.name +
                         "' are both skinned; one skinned part (the tongue) is supported");
      }
      skinned_part = static_cast<int>(parts.size());
      mesh::require_closed_oriented(r.mesh, p.file.string());
    }
    parts.push_back(std::move(r.mesh));
  }
  if (skinned_part < 0) {
    throw InputError(cfg + ": no part has binding = \"skinned\" (the tongue)");
  }
  const mesh::SurfaceMesh& tongue = parts[static_cast<std::size_t>(skinned_part)];

  rig::ReadSeedsOptions so;
  so.unit = config.model_unit;
  const std::vector<rig::SeedFileEntry> seed_entries = rig::read_seeds_csv(config.seeds, so);
  const std::vector<mesh::Landmark> seeds = rig::seed_landmarks(seed_entries);
  const rig::ArmatureGraph graph = rig::read_armature_dot(config.armature);
  const rig::Armature armature = rig::build_armature(graph, seeds);

  ema::ReadOptions read_options;
  if (config.ema_format != "auto") {
    read_options.format = ema::parse_format(config.ema_format);
  }
  ema::Recording recording = ema::read_recording(config.ema_file, read_options);
  if (recording.num_frames() == 0) {
    throw InputError(config.ema_file.string() + ": the recording has no frames");
  }
  if (!config.channel_names.empty()) {
    recording = ema::apply_channel_map(std::move(recording),
                                       ema::read_channel_map(config.channel_names));
  }

  // Coil for each armature node (same name unless mapped), and the jaw coil.
  // Fixed nodes that have a coil cannot move, so their coil is no IK target: it is kept as
  // a "fixed" column whose virtual coil is compared with the measured coil.
  std::vector<std::string> nodes, coils, fixed_nodes, fixed_coils;
  for (const auto& node : graph.nodes) {
    const auto it = config.node_coils.find(node.name);
    const std::string coil = it == config.node_coils.end() ? node.name : it->second;
    if (recording.find_channel(coil) < 0) {
      if (node.is_fixed || it == config.node_coils.end()) {
        // A fixed node (the root) needs no coil; an unmapped node without a coil of its
        // name is an error unless it is fixed.
        if (node.is_fixed) {
          continue;
        }
      }
      std::string list;
      for (const auto& n : recording.channel_names()) {
        list += (list.empty() ? "" : ", ") + n;
      }
      throw InputError(config.ema_file.string() + ": no coil '" + coil + "' for armature node " +
                       node.name + " (" + config.armature.string() + "); channels: " + list +
                       " — map it under [ema.node_coils] in " + cfg);
    }
    (node.is_fixed ? fixed_nodes : nodes).push_back(node.name);
    (node.is_fixed ? fixed_coils : coils).push_back(coil);
  }
  // Column order of every trajectory: the IK nodes, then the fixed nodes, then the jaw.
  std::vector<std::string> col_nodes = nodes, col_coils = coils;
  col_nodes.insert(col_nodes.end(), fixed_nodes.begin(), fixed_nodes.end());
  col_coils.insert(col_coils.end(), fixed_coils.begin(), fixed_coils.end());
  std::string jaw_seed_name;
  if (!config.jaw_coil.empty()) {
    recording.channel_index(config.jaw_coil); // throws naming the channels
    for (const auto& s : seeds) {
      if (s.name == config.jaw_coil) {
        jaw_seed_name = s.name;
      }
    }
    if (jaw_seed_name.empty()) {
      throw InputError(config.seeds.string() + ": no seed named '" + config.jaw_coil +
                       "' for the jaw coil (ema.jaw_coil in " + cfg + ")");
    }
  }
  ema::CoilRoles roles;
  roles.reference = config.reference_coils;
  roles.jaw = config.jaw_coil;
  roles.tongue = col_coils;
  roles.validate(recording);

  // ---- preprocessing ----------------------------------------------------------------
  report(progress, "preprocessing", 0.1);
  ema::BadSampleOptions bad;
  if (config.max_rms > 0.0) {
    bad.max_rms = config.max_rms;
  }
  ema::BadSampleReport marked = ema::mark_bad_samples(std::move(recording), bad);
  ema::RepairOptions repair;
  repair.interpolate = config.repair;
  repair.max_gap_s = config.max_gap_s;
  ema::RepairResult repaired = ema::repair_gaps(marked.recording, repair);
  nlohmann::json preprocessing;
  preprocessing["bad_samples"] = marked.total.invalid;
  {
    nlohmann::json gaps = nlohmann::json::array();
    std::int64_t n_repaired = 0, n_left = 0;
    for (const ema::Gap& g : repaired.gaps) {
      const bool ok = g.status == ema::GapStatus::repaired;
      (ok ? n_repaired : n_left) += 1;
      if (!ok) {
        gaps.push_back({{"channel", repaired.recording.channel_names()[g.channel]},
                        {"start_s", g.start_s},
                        {"end_s", g.end_s},
                        {"status", ema::to_string(g.status)}});
      }
    }
    preprocessing["gaps_repaired"] = n_repaired;
    preprocessing["gaps_left"] = n_left;
    preprocessing["unrepaired_gaps"] = gaps;
    if (n_left > 0) {
      result.warnings.push_back(std::to_string(n_left) +
                                " gap(s) were too long or at an end to repair; those frames "
                                "have no target (see validation/report.json)");
    }
  }
  ema::Recording processed = std::move(repaired.recording);
  ema::Recording measured = marked.recording; // unrepaired, for validation/coils.pos
  if (!config.reference_coils.empty()) {
    ema::HeadCorrectOptions hc;
    hc.reference = ema::HeadReference::frame;
    hc.reference_frame = config.reference_frame;
    ema::HeadCorrection corrected =
        ema::head_correct(std::move(processed), config.reference_coils, hc);
    double rms_max = 0.0;
    for (double r : corrected.residual_rms_m) {
      if (std::isfinite(r)) {
        rms_max = std::max(rms_max, r);
      }
    }
    preprocessing["head_correction"] = {{"reference_coils", config.reference_coils},
                                        {"max_residual_mm", corrected.max_residual_m * 1e3},
                                        {"max_rms_residual_mm", rms_max * 1e3},
                                        {"frames_without_fit", corrected.num_too_few_reference +
                                                                   corrected.num_degenerate}};
    processed = std::move(corrected.recording);
    measured = ema::head_correct(std::move(measured), config.reference_coils, hc).recording;
  }
  if (config.smooth_hz > 0.0) {
    processed = ema::smooth(std::move(processed), config.smooth_hz).recording;
    preprocessing["smoothing_hz"] = config.smooth_hz;
  }
  if (config.frame_rate_hz > 0.0 && config.frame_rate_hz != processed.sample_rate_hz()) {
    processed = ema::resample(std::move(processed), config.frame_rate_hz).recording;
    measured = ema::resample(std::move(measured), config.frame_rate_hz).recording;
    preprocessing["resampled_hz"] = config.frame_rate_hz;
  }
  const std::int64_t F = processed.num_frames();
  const double rate = processed.sample_rate_hz();
  if (config.reference_frame >= F) {
    throw InputError(cfg + ": ema.reference_frame = " + std::to_string(config.reference_frame) +
                     " but the recording has " + std::to_string(F) + " frames");
  }
  for (const std::int64_t f : config.vtk_frames) {
    if (f < 0 || f >= F) {
      throw InputError(cfg + ": output.vtk_frames lists frame " + std::to_string(f) +
                       " but the output has frames 0 to " + std::to_string(F - 1) + " (" +
                       fmt(rate, 1) + " Hz)");
    }
  }
  if (config.target_smooth_hz > 0.0 && !(config.target_smooth_hz < rate / 2)) {
    throw InputError(cfg + ": ik.target_smooth_hz = " + fmt(config.target_smooth_hz, 3) +
                     " Hz must be below half the output rate (" + fmt(rate / 2, 3) + " Hz)");
  }

  // ---- targets ----------------------------------------------------------------------
  report(progress, "targets", 0.2);
  auto coil_trajectories = [&](const ema::Recording& rec) {
    ik::CoilTrajectories t;
    t.nodes = col_nodes;
    std::vector<int> idx;
    for (const auto& c : col_coils) {
      idx.push_back(rec.channel_index(c));
    }
    if (!jaw_seed_name.empty()) {
      t.nodes.push_back(jaw_seed_name);
      idx.push_back(rec.channel_index(config.jaw_coil));
    }
    t.positions.assign(static_cast<std::size_t>(rec.num_frames()), {});
    for (std::int64_t f = 0; f < rec.num_frames(); ++f) {
      auto& row = t.positions[static_cast<std::size_t>(f)];
      row.reserve(idx.size());
      for (int c : idx) {
        row.push_back(rec.is_valid(f, c) ? rec.position(f, c)
                                         : Eigen::Vector3d::Constant(kNaN));
      }
    }
    return t;
  };
  ik::TargetOptions to;
  to.reference_frame = config.reference_frame;
  to.fit_layout = config.fit_layout;
  to.jaw_node = jaw_seed_name.empty() ? std::string("\x01none") : jaw_seed_name;
  ik::CoilTargets targets = ik::targets_from_coils(coil_trajectories(processed), seeds, to);
  nlohmann::json target_smoothing;
  if (config.target_smooth_hz > 0.0) {
    target_smoothing = smooth_targets(targets, col_nodes, rate, config.target_smooth_hz);
  }
  // The IK sees the targets of the nodes it can move only.
  std::vector<std::vector<ik::Target>> ik_frames = targets.frames;
  for (auto& frame : ik_frames) {
    frame.erase(std::remove_if(frame.begin(), frame.end(),
                               [&](const ik::Target& t) {
                                 return std::find(fixed_nodes.begin(), fixed_nodes.end(),
                                                  t.node) != fixed_nodes.end();
                               }),
                frame.end());
  }
  const ik::CoilTargets measured_targets =
      ik::targets_from_coils(coil_trajectories(measured), seeds, to);

  // ---- rig: weights -----------------------------------------------------------------
  report(progress, "weights", 0.3);
  const rig::BoneHeatResult heat = rig::bone_heat_weights(tongue, armature);
  if (heat.used_fallback) {
    result.warnings.push_back(tongue.name + ": " + std::to_string(heat.num_fallback_components) +
                              " component(s) saw no bone; they took heat from the nearest bone");
  }
  std::vector<rig::SkinWeights> part_weights;
  std::vector<std::string> part_binding;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const PartBinding b = config.parts[i].binding;
    if (b == PartBinding::skinned) {
      part_weights.push_back(heat.weights);
    } else if (b == PartBinding::jaw) {
      part_weights.push_back(rig::jaw_weights(parts[i].num_vertices(), armature));
    } else {
      part_weights.push_back({});
    }
    part_binding.push_back(to_string(b));
  }

  // ---- IK, skinning, validation ------------------------------------------------------
  report(progress, "ik", 0.4);
  ik::SolveOptions solve_options;
  solve_options.preserve_volume = config.volume_preserving;
  ik::Solver solver(armature, solve_options);
  rig::Animation animation;
  animation.frame_rate_hz = rate;
  animation.start_time_s = processed.time_origin_s();
  animation.frames.reserve(static_cast<std::size_t>(F));

  // The exports carry LBS (the only method COLLADA and glTF define); the analysis outputs
  // computed here (tongue volume, virtual coils) use the configured method.
  rig::SkinningOptions skin_options;
  skin_options.method = analysis_skinning;
  rig::Skinner skinner(armature, heat.weights, tongue.vertices, skin_options);
  Eigen::MatrixX3d posed(tongue.num_vertices(), 3);

  // Virtual coils: the seeds carried by the skinning. Each seed takes the weights of the
  // nearest tongue surface point (interpolated from its triangle's vertices), so a seed just
  // below the surface moves with the surface around it and sits exactly on its seed at rest.
  Eigen::MatrixX3d seed_rest(static_cast<Eigen::Index>(col_nodes.size()), 3);
  rig::SkinWeights seed_weights;
  seed_weights.num_bones = heat.weights.num_bones;
  for (std::size_t k = 0; k < col_nodes.size(); ++k) {
    const auto it = std::find_if(seeds.begin(), seeds.end(),
                                 [&](const mesh::Landmark& l) { return l.name == col_nodes[k]; });
    seed_rest.row(static_cast<Eigen::Index>(k)) = it->position.transpose();
    const SurfacePoint sp = closest_surface_point(tongue, it->position);
    std::map<int, double> blend;
    for (int corner = 0; corner < 3; ++corner) {
      const auto& vi = heat.weights.vertices[static_cast<std::size_t>(tongue.faces(sp.face, corner))];
      for (int slot = 0; slot < rig::kMaxInfluences; ++slot) {
        if (vi.weight[slot] > 0.0) {
          blend[vi.index[slot]] += sp.bary[corner] * vi.weight[slot];
        }
      }
    }
    std::vector<std::pair<double, int>> ranked;
    for (const auto& [bone, w] : blend) {
      ranked.emplace_back(w, bone);
    }
    std::sort(ranked.begin(), ranked.end(), std::greater<>());
    rig::VertexInfluences vi;
    double total = 0.0;
    for (std::size_t slot = 0; slot < ranked.size() && slot < rig::kMaxInfluences; ++slot) {
      total += ranked[slot].first;
    }
    for (std::size_t slot = 0; slot < ranked.size() && slot < rig::kMaxInfluences; ++slot) {
      vi.index[slot] = ranked[slot].second;
      vi.weight[slot] = ranked[slot].first / total;
    }
    seed_weights.vertices.push_back(vi);
  }
  rig::Skinner seed_skinner(armature, seed_weights, seed_rest, skin_options);
  Eigen::MatrixX3d seed_posed(seed_rest.rows(), 3);
  std::vector<std::string> vc_names = col_nodes;
  if (!jaw_seed_name.empty()) {
    vc_names.push_back(jaw_seed_name);
  }
  Eigen::Vector3d jaw_seed = Eigen::Vector3d::Zero();
  for (const auto& s : seeds) {
    if (s.name == jaw_seed_name) {
      jaw_seed = s.position;
    }
  }

  const compare::VolumeMeter volume_of(tongue);
  const double v0 = volume_of(tongue.vertices);

  // Volume correction (rig/volume_correction.h), anchored at the virtual coils at rest. The
  // offset runs along the skinned rest morph target, skin(rest + D) − skin(rest): under LBS
  // that is exactly what a glTF morph target D with weight α gives, so model.glb replays the
  // corrected tongue. With DQS analysis the exported α is solved again under LBS.
  std::optional<rig::VolumeCorrector> corrector;
  std::optional<rig::Skinner> morph_skinner, lbs_skinner, lbs_morph_skinner;
  std::vector<double> analysis_alpha, export_alpha;
  VolumeCorrectionStats vcs_analysis, vcs_export;
  std::vector<std::vector<Eigen::Vector3d>> uncorrected_virtual_coils;
  if (config.volume_correction) {
    corrector.emplace(tongue, seed_rest);
    const Eigen::MatrixX3d morphed_rest = tongue.vertices + corrector->rest_morph_target();
    morph_skinner.emplace(armature, heat.weights, morphed_rest, skin_options);
    if (analysis_skinning != rig::SkinningMethod::lbs) {
      rig::SkinningOptions lbs_options;
      lbs_options.method = rig::SkinningMethod::lbs;
      lbs_skinner.emplace(armature, heat.weights, tongue.vertices, lbs_options);
      lbs_morph_skinner.emplace(armature, heat.weights, morphed_rest, lbs_options);
    }
    analysis_alpha.assign(static_cast<std::size_t>(F), 0.0);
    export_alpha.assign(static_cast<std::size_t>(F), 0.0);
    uncorrected_virtual_coils.resize(static_cast<std::size_t>(F));
  }
  Eigen::MatrixX3d posed_morph, directions, anchor_shift, lbs_posed, lbs_posed_morph, lbs_shift;
  std::vector<double> volumes(static_cast<std::size_t>(F));
  std::vector<std::vector<Eigen::Vector3d>> virtual_coils(static_cast<std::size_t>(F));
  std::vector<std::vector<Eigen::Vector3d>> target_positions(static_cast<std::size_t>(F));
  std::vector<std::vector<Eigen::Vector3d>> measured_positions(static_cast<std::size_t>(F));
  std::vector<std::vector<double>> residuals(static_cast<std::size_t>(F),
                                            std::vector<double>(nodes.size(), kNaN));
  std::vector<std::vector<bool>> reached(static_cast<std::size_t>(F),
                                         std::vector<bool>(nodes.size(), false));
  std::int64_t unreached = 0, frames_not_converged = 0;
  int max_iterations = 0;
  double iterations_sum = 0.0;
  for (std::int64_t f = 0; f < F; ++f) {
    const auto fi = static_cast<std::size_t>(f);
    const RigidTransform jaw = targets.has_jaw ? targets.jaw[fi] : RigidTransform::identity();
    const ik::SolveResult solved = solver.solve(ik_frames[fi], jaw);
    iterations_sum += solved.iterations;
    max_iterations = std::max(max_iterations, solved.iterations);
    frames_not_converged += solved.converged ? 0 : 1;
    rig::Pose pose = solved.pose;
    pose.jaw = jaw;
    skinner.skin(pose, posed);
    if (corrector) {
      morph_skinner->skin(pose, posed_morph);
      directions = posed_morph - posed;
      const rig::VolumeCorrectionFrame fr = corrector->correct_along(posed, directions, anchor_shift);
      vcs_analysis.add(fr);
      analysis_alpha[fi] = fr.converged ? fr.alpha_m : 0.0;
      if (lbs_skinner) {
        lbs_skinner->skin(pose, lbs_posed);
        lbs_morph_skinner->skin(pose, lbs_posed_morph);
        directions = lbs_posed_morph - lbs_posed;
        const rig::VolumeCorrectionFrame fe = corrector->correct_along(lbs_posed, directions, lbs_shift);
        vcs_export.add(fe);
        export_alpha[fi] = fe.converged ? fe.alpha_m : 0.0;
      } else {
        export_alpha[fi] = analysis_alpha[fi];
      }
    }
    volumes[fi] = volume_of(posed);

    auto& vc = virtual_coils[fi];
    auto& tp = target_positions[fi];
    auto& mp = measured_positions[fi];
    vc.reserve(vc_names.size());
    tp.assign(vc_names.size(), Eigen::Vector3d::Constant(kNaN));
    mp.assign(vc_names.size(), Eigen::Vector3d::Constant(kNaN));
    seed_skinner.skin(pose, seed_posed);
    if (corrector) {
      // The virtual coils ride the corrected surface (their closest points' displacement).
      auto& uc = uncorrected_virtual_coils[fi];
      for (Eigen::Index k = 0; k < seed_posed.rows(); ++k) {
        uc.push_back(seed_posed.row(k).transpose());
      }
      seed_posed += anchor_shift;
    }
    for (Eigen::Index k = 0; k < seed_posed.rows(); ++k) {
      vc.push_back(seed_posed.row(k).transpose());
    }
    if (!jaw_seed_name.empty()) {
      if (corrector) {
        uncorrected_virtual_coils[fi].push_back(jaw.apply(jaw_seed));
      }
      vc.push_back(jaw.apply(jaw_seed));
      tp.back() = jaw.apply(jaw_seed);
      if (measured_targets.has_jaw) {
        mp.back() = measured_targets.jaw[fi].apply(jaw_seed);
      }
    }
    for (const ik::Target& t : targets.frames[fi]) {
      const auto k = std::find(col_nodes.begin(), col_nodes.end(), t.node) - col_nodes.begin();
      if (k < static_cast<std::ptrdiff_t>(col_nodes.size())) {
        tp[static_cast<std::size_t>(k)] = t.position;
      }
    }
    for (const ik::Target& t : measured_targets.frames[fi]) {
      const auto k = std::find(col_nodes.begin(), col_nodes.end(), t.node) - col_nodes.begin();
      if (k < static_cast<std::ptrdiff_t>(col_nodes.size())) {
        mp[static_cast<std::size_t>(k)] = t.position;
      }
    }
    for (const ik::TargetResult& tr : solved.targets) {
      const auto k = std::find(nodes.begin(), nodes.end(), tr.node) - nodes.begin();
      if (k < static_cast<std::ptrdiff_t>(nodes.size()) && !tr.is_jaw_implied) {
        residuals[fi][static_cast<std::size_t>(k)] = tr.residual;
        reached[fi][static_cast<std::size_t>(k)] = tr.reached;
        unreached += tr.reached ? 0 : 1;
      }
    }
    animation.frames.push_back(std::move(pose));
    if ((f & 255) == 0) {
      report(progress, "ik", 0.4 + 0.4 * double(f) / double(F));
    }
  }

  // ---- fidelity ---------------------------------------------------------------------
  report(progress, "report", 0.8);
  std::optional<ema::Segmentation> segmentation;
  if (!config.segmentation.empty()) {
    segmentation = ema::read_segmentation(config.segmentation);
  }
  const compare::FrameTiming timing{rate, animation.start_time_s};
  // Driven columns (IK nodes and the jaw) and fixed columns are compared separately: a
  // fixed node's coil is no target, its virtual coil is only compared with the coil.
  std::vector<std::size_t> driven_cols, fixed_cols;
  std::vector<std::string> driven_names, fixed_names;
  for (std::size_t c = 0; c < vc_names.size(); ++c) {
    const bool is_fixed = c >= nodes.size() && c < col_nodes.size();
    (is_fixed ? fixed_cols : driven_cols).push_back(c);
    (is_fixed ? fixed_names : driven_names).push_back(vc_names[c]);
  }
  auto fidelity = [&](const std::vector<std::string>& names, const Trajectories& ref,
                      const Trajectories& virt) {
    if (segmentation && !segmentation->tiers.empty()) {
      return compare::compare_trajectories(names, ref, virt, timing, segmentation->tiers[0]);
    }
    return compare::compare_trajectories(names, ref, virt, timing);
  };
  const Trajectories driven_virtual = select_columns(virtual_coils, driven_cols);
  compare::ValidationReport validation;
  validation.virtual_vs_targets =
      fidelity(driven_names, select_columns(target_positions, driven_cols), driven_virtual);
  validation.virtual_vs_coils =
      fidelity(driven_names, select_columns(measured_positions, driven_cols), driven_virtual);
  std::optional<compare::TrajectoryComparison> fixed_vs_coils;
  if (!fixed_cols.empty()) {
    fixed_vs_coils = fidelity(fixed_names, select_columns(measured_positions, fixed_cols),
                              select_columns(virtual_coils, fixed_cols));
  }
  std::optional<compare::TrajectoryComparison> uncorrected_vs_targets;
  if (corrector) {
    uncorrected_vs_targets =
        fidelity(driven_names, select_columns(target_positions, driven_cols),
                 select_columns(uncorrected_virtual_coils, driven_cols));
  }
  validation.ik_residuals = compare::ik_residual_stats(nodes, residuals, reached);
  validation.tongue_volume = compare::volume_series_stats(v0, volumes);

  nlohmann::json ik_json = {{"unreached_targets", unreached},
                            {"frames_not_converged", frames_not_converged},
                            {"mean_iterations", iterations_sum / double(std::max<std::int64_t>(F, 1))},
                            {"max_iterations", max_iterations},
                            {"missing_coil_samples", targets.missing_samples}};
  if (targets.layout_fit) {
    ik_json["layout_fit_rms_mm"] = targets.layout_fit->rms * 1e3;
    ik_json["layout_fit_max_mm"] = targets.layout_fit->max * 1e3;
  }
  if (!target_smoothing.is_null()) {
    ik_json["target_smoothing"] = target_smoothing;
  }

  // ---- the production -----------------------------------------------------------------
  const std::string method = std::string(rig::to_string(analysis_skinning));
  result.name = config.name;
  result.model.name = config.name;
  result.model.parts = std::move(parts);
  for (std::size_t i = 0; i < config.parts.size(); ++i) {
    result.part_bindings.push_back(config.parts[i].binding);
    if (config.parts[i].binding == PartBinding::fixed) {
      result.model.weights.emplace_back(std::nullopt);
    } else {
      result.model.weights.emplace_back(std::move(part_weights[i]));
    }
  }
  result.model.armature = armature;
  result.model.animation = std::move(animation);
  result.model.jaw_joint_head = jaw_seed;
  result.tongue_part = skinned_part;
  result.skinning = analysis_skinning;
  result.coil_names = vc_names;
  result.coil_channels = col_coils;
  if (!jaw_seed_name.empty()) {
    result.coil_channels.push_back(config.jaw_coil);
  }
  result.num_tongue_coils = nodes.size();
  result.num_fixed_coils = fixed_nodes.size();
  for (std::size_t k = 0; k < fixed_coils.size(); ++k) {
    result.coil_channels[nodes.size() + k] = fixed_coils[k];
  }
  if (corrector) {
    result.volume_corrected = true;
    result.volume_correction_alpha_m = analysis_alpha;
    result.volume_correction_morph = corrector->rest_morph_target();
    // Two targets, ±s·D, with weights in [0, 1] (α⁺/s and α⁻/s, s the largest |α|): engines
    // and Blender's importer clamp shape-key weights to [0, 1], so one target with weight α
    // would lose every deflating frame. Their sum is α·D, linear between keyframes as α.
    double scale = 0.0;
    for (const double a : export_alpha) {
      scale = std::max(scale, std::abs(a));
    }
    scale = scale > 0.0 ? scale : 1e-3;
    for (const double sign : {1.0, -1.0}) {
      rig::SkinnedModel::MorphTarget mt;
      mt.name = sign > 0 ? "volume_correction_inflate" : "volume_correction_deflate";
      mt.part = skinned_part;
      mt.displacements = (sign * scale) * corrector->rest_morph_target();
      for (const double a : export_alpha) {
        mt.weights.push_back(std::max(0.0, sign * a) / scale);
      }
      result.model.morph_targets.push_back(std::move(mt));
    }
  }
  result.coils = std::move(measured_positions);
  result.targets = std::move(target_positions);
  result.virtual_coils = std::move(virtual_coils);
  result.virtual_coil_weights = std::move(seed_weights);
  result.virtual_coil_rest = std::move(seed_rest);
  result.ik_residuals_m = std::move(residuals);
  result.ik_reached = std::move(reached);
  result.frame_times_s.resize(static_cast<std::size_t>(F));
  for (std::int64_t f = 0; f < F; ++f) {
    result.frame_times_s[static_cast<std::size_t>(f)] =
        result.model.animation.start_time_s + result.model.animation.time_s(static_cast<std::size_t>(f));
  }
  result.tongue_rest_volume_m3 = v0;
  result.tongue_volumes_m3 = std::move(volumes);
  result.segmentation = std::move(segmentation);
  result.audio = config.audio;
  result.validation = validation;

  nlohmann::json sources = nlohmann::json::array();
  auto add_source = [&](const std::string& role, const fs::path& p) {
    if (!p.empty()) {
      sources.push_back({{"role", role}, {"file", p.filename().string()},
                         {"sha256", sha256_hex(read_file(p))}});
    }
  };
  add_source("ema", config.ema_file);
  add_source("seeds", config.seeds);
  add_source("armature", config.armature);
  for (const auto& p : config.parts) {
    add_source("part:" + p.name, p.file);
  }
  add_source("audio", config.audio);
  add_source("segmentation", config.segmentation);
  nlohmann::json coils_json = nlohmann::json::array();
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    coils_json.push_back({{"coil", coils[k]}, {"node", nodes[k]}, {"role", "tongue"}});
  }
  for (std::size_t k = 0; k < fixed_nodes.size(); ++k) {
    coils_json.push_back({{"coil", fixed_coils[k]}, {"node", fixed_nodes[k]},
                          {"role", "fixed (not driven)"}});
  }
  if (!jaw_seed_name.empty()) {
    coils_json.push_back({{"coil", config.jaw_coil}, {"node", jaw_seed_name}, {"role", "jaw"}});
  }
  for (const auto& r : config.reference_coils) {
    coils_json.push_back({{"coil", r}, {"role", "reference"}});
  }
  nlohmann::json parts_json = nlohmann::json::array();
  for (std::size_t i = 0; i < result.model.parts.size(); ++i) {
    parts_json.push_back({{"name", result.model.parts[i].name},
                          {"binding", to_string(result.part_bindings[i])},
                          {"vertices", result.model.parts[i].num_vertices()},
                          {"faces", result.model.parts[i].num_faces()}});
  }
  // Which skinning each output used: COLLADA and glTF define LBS only, so the exports are
  // LBS whatever the configuration says; the analysis outputs follow output.skinning.
  // With the volume correction, the analysis outputs and model.glb (a morph target) carry
  // it; model.dae does not (no morph controller is written).
  const std::string analysis = corrector ? method + ", volume-corrected" : method;
  const nlohmann::json skinning_json = {
      {"exports", "lbs"},
      {"model.dae", corrector ? "lbs, uncorrected" : "lbs"},
      {"model.glb", corrector ? "lbs, volume-corrected (morph targets volume_correction_inflate/deflate)" : "lbs"},
      {"virtual_coils", analysis},
      {"tongue_volume", analysis},
      {"vtk", config.vtk ? nlohmann::json(analysis) : nlohmann::json()}};
  result.manifest = {{"format", "artimate-bundle"},
                     {"format_version", 1},
                     {"name", config.name},
                     {"units", {{"length", "m"}, {"time", "s"}}},
                     {"frame", "x forward, y left, z up (model frame)"},
                     {"frame_rate_hz", rate},
                     {"num_frames", F},
                     {"start_time_s", result.model.animation.start_time_s},
                     {"animation",
                      {{"frame_rate_hz", rate},
                       {"num_frames", F},
                       {"start_time_s", result.model.animation.start_time_s},
                       {"duration_s", double(F) / rate},
                       {"time_note", "exported keyframe times start at 0; add start_time_s for "
                                     "the recording's clock (segmentation.lab, validation/*.pos)"}}},
                     {"skinning_exported", "lbs"},
                     {"skinning", skinning_json},
                     {"parts", parts_json},
                     {"coils", coils_json},
                     {"sources", sources},
                     {"options",
                      {{"repair", config.repair},
                       {"max_gap_ms", config.max_gap_s * 1e3},
                       {"smooth_hz", config.smooth_hz},
                       {"target_smooth_hz", config.target_smooth_hz},
                       {"reference_frame", config.reference_frame},
                       {"fit_layout", config.fit_layout},
                       {"volume_preserving", config.volume_preserving},
                       {"volume_correction", config.volume_correction},
                       {"skinning", method},
                       {"vtk", config.vtk},
                       {"vtk_every", config.vtk_every},
                       {"vtk_frames", config.vtk_frames}}}};
  result.report = compare::to_json(validation);
  result.report["frames"] = F;
  result.report["frame_rate_hz"] = rate;
  result.report["duration_s"] = double(F) / rate;
  result.report["start_time_s"] = result.model.animation.start_time_s;
  result.report["skinning"] = skinning_json;
  result.report["tongue_volume"]["method"] = "surface (divergence theorem), " + method;
  result.report["preprocessing"] = preprocessing;
  result.report["ik"] = ik_json;
  result.report["weights"] = {
      {"vertices_without_visible_bone", heat.num_vertices_without_visible_bone},
      {"fallback_components", heat.num_fallback_components}};
  if (fixed_vs_coils) {
    result.report["fixed"] = {
        {"note", "fixed armature nodes with a coil: not IK targets (a fixed node cannot move); "
                 "their virtual coil compared with the measured coil"},
        {"nodes", fixed_nodes},
        {"coils", fixed_coils},
        {"virtual_vs_coils", compare::to_json(*fixed_vs_coils)}};
  }
  if (corrector) {
    const double rmse_before = uncorrected_vs_targets->overall.rmse_mm;
    const double rmse_after = validation.virtual_vs_targets->overall.rmse_mm;
    const rig::VolumeCorrectionOptions& vo = corrector->options();
    nlohmann::json vc_json = {
        {"enabled", true},
        {"method", "per-frame offset along the skinned rest morph target (vertex normals "
                   "masked near the virtual coils), rig/volume_correction.h"},
        {"anchors", col_nodes},
        {"inner_radius_mm", vo.inner_radius_m * 1e3},
        {"outer_radius_mm", vo.outer_radius_m * 1e3},
        {"analysis", vcs_analysis.to_json()},
        {"virtual_vs_targets_rmse_mm",
         {{"uncorrected", rmse_before}, {"corrected", rmse_after},
          {"growth", rmse_after - rmse_before}}},
        {"outputs", {{"virtual_coils", true}, {"tongue_volume", true}, {"vtk", config.vtk},
                     {"model.glb", true}, {"model.dae", false}}}};
    vc_json["analysis"]["skinning"] = method;
    if (lbs_skinner) {
      vc_json["model.glb"] = vcs_export.to_json();
      vc_json["model.glb"]["skinning"] = "lbs";
    }
    result.report["volume_correction"] = vc_json;
  } else {
    result.report["volume_correction"] = {{"enabled", false}};
  }
  result.report["warnings"] = result.warnings;
  report(progress, "produced", 0.85);
  return result;
}

namespace {
/// The output frames written to vtk/: output.vtk_frames (sorted, once each), or every
/// output.vtk_every-th frame from 0.
std::vector<std::int64_t> vtk_output_frames(const Config& config, std::int64_t num_frames) {
  std::vector<std::int64_t> frames;
  if (!config.vtk_frames.empty()) {
    frames = config.vtk_frames;
    std::sort(frames.begin(), frames.end());
    frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
    frames.erase(std::remove_if(frames.begin(), frames.end(),
                                [&](std::int64_t f) { return f < 0 || f >= num_frames; }),
                 frames.end());
    return frames;
  }
  const std::int64_t every = std::max(1, config.vtk_every);
  for (std::int64_t f = 0; f < num_frames; f += every) {
    frames.push_back(f);
  }
  return frames;
}
} // namespace

CompileResult compile(const Config& config, const CompileOptions& options,
                      const ProgressCallback& progress) {
  const fs::path out_dir = config.out_dir.empty() ? fs::path("out") : config.out_dir;
  CompileResult result;
  result.bundle = out_dir / config.name;
  // Refuse an existing bundle before the (possibly long) work, not after it.
  {
    std::error_code ec;
    if (!options.replace && fs::exists(result.bundle, ec)) {
      throw IoError(result.bundle.string() + ": already exists (use --force to replace it)");
    }
  }
  Production p = produce(config, progress);

  report(progress, "writing", 0.85);
  const auto F = static_cast<std::int64_t>(p.model.animation.frames.size());
  const double rate = p.model.animation.frame_rate_hz;
  const double t0 = p.model.animation.start_time_s;
  BundleContent bundle;
  bundle.name = p.name;
  bundle.model = p.model;
  for (const PartBinding b : p.part_bindings) {
    bundle.part_bindings.push_back(to_string(b));
  }
  bundle.coils = trajectories_recording(p.coil_names, p.coils, rate, t0,
                                        "measured coils (model frame)");
  bundle.targets = trajectories_recording(p.coil_names, p.targets, rate, t0,
                                          "IK targets (model frame)");
  bundle.virtual_coils = trajectories_recording(
      p.coil_names, p.virtual_coils, rate, t0,
      "virtual coils (seeds carried by the skinning, " +
          std::string(rig::to_string(p.skinning)) + ")");
  bundle.audio = p.audio;
  bundle.segmentation = p.segmentation;
  bundle.manifest = p.manifest;
  bundle.report = p.report;
  if (config.vtk) {
    VtkSeriesOptions vtk;
    vtk.frames = vtk_output_frames(config, F);
    vtk.frame_times_s = p.frame_times_s;
    vtk.skinning = p.skinning;
    vtk.tongue_part = p.tongue_part;
    if (p.volume_corrected) {
      // The VTK tongue is the corrected analysis surface (see Production).
      struct Correction {
        rig::SkinnedModel model;
        Eigen::MatrixX3d morphed_rest;
        std::vector<double> alpha;
        rig::SkinningOptions options;
        std::size_t part;
      };
      auto c = std::make_shared<Correction>();
      c->model.armature = p.model.armature;
      c->model.animation = p.model.animation;
      c->morphed_rest = p.model.parts[static_cast<std::size_t>(p.tongue_part)].vertices +
                        p.volume_correction_morph;
      c->model.weights.emplace_back(p.model.weights[static_cast<std::size_t>(p.tongue_part)]);
      c->alpha = p.volume_correction_alpha_m;
      c->options.method = p.skinning;
      c->part = static_cast<std::size_t>(p.tongue_part);
      vtk.adjust_posed = [c](std::size_t part, std::int64_t frame, Eigen::MatrixX3d& posed) {
        const auto f = static_cast<std::size_t>(frame);
        if (part != c->part || c->alpha[f] == 0.0) {
          return;
        }
        const Eigen::MatrixX3d morphed = rig::skin_vertices(
            c->morphed_rest, *c->model.weights[0], c->model.armature, c->model.animation.frames[f],
            c->options);
        posed += c->alpha[f] * (morphed - posed);
      };
    }
    bundle.vtk = std::move(vtk);
  }
  result.report = p.report;
  result.warnings = p.warnings;
  result.files = write_bundle(bundle, result.bundle, options.replace);

  // ---- summary ----------------------------------------------------------------------
  const nlohmann::json& ik_json = p.report["ik"];
  std::ostringstream s;
  s << "compiled " << config.name << ": " << F << " frames at " << fmt(rate, 1) << " Hz ("
    << fmt(double(F) / rate, 2) << " s), " << p.model.armature.bones.size() << " bones, "
    << p.model.parts[static_cast<std::size_t>(p.tongue_part)].num_vertices()
    << " tongue vertices\n";
  s << compare::summary(p.validation);
  s << "  IK: mean " << fmt(ik_json["mean_iterations"].get<double>(), 1)
    << " iterations/frame, " << ik_json["unreached_targets"].get<std::int64_t>()
    << " unreached target samples\n";
  if (p.report.contains("fixed")) {
    const nlohmann::json& fx = p.report["fixed"]["virtual_vs_coils"];
    s << "  fixed (not driven):";
    const auto& names = p.report["fixed"]["nodes"];
    for (std::size_t k = 0; k < names.size(); ++k) {
      const nlohmann::json& c = fx["coils"][k];
      s << (k ? "," : "") << " " << names[k].get<std::string>() << " virtual coil vs coil RMSE "
        << fmt(c.value("rmse_mm", kNaN), 3) << " / max " << fmt(c.value("max_mm", kNaN), 3)
        << " mm";
    }
    s << "\n";
  }
  if (p.volume_corrected) {
    const nlohmann::json& v = p.report["volume_correction"];
    const nlohmann::json& a = v["analysis"];
    s << "  volume correction: V/V0 " << fmt(a["ratio_before"]["min"].get<double>(), 4) << ".."
      << fmt(a["ratio_before"]["max"].get<double>(), 4) << " -> "
      << fmt(a["ratio_after"]["min"].get<double>(), 4) << ".."
      << fmt(a["ratio_after"]["max"].get<double>(), 4) << ", max |alpha| "
      << fmt(a["max_abs_alpha_mm"].get<double>(), 3) << " mm, virtual coil RMSE vs targets +"
      << fmt(v["virtual_vs_targets_rmse_mm"]["growth"].get<double>(), 4) << " mm, "
      << a["frames_not_converged"].get<std::int64_t>() << " frames not converged\n";
  }
  s << "  skinning: exports lbs" << (p.volume_corrected ? " (model.glb volume-corrected, model.dae uncorrected)" : "")
    << ", virtual coils and volume " << rig::to_string(p.skinning)
    << (p.volume_corrected ? ", volume-corrected" : "") << "\n";
  s << "  wrote " << result.bundle.string() << "/: ";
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
  result.summary = s.str();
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
      throw IoError(bundle.string() + ": already exists (use --force to replace it)");
    }
  }
  report(progress, "embedded default", 0.0);
  write_example(tmp, {});
  Config config = read_config(tmp / "artimate.toml");
  if (options.adjust_default) {
    options.adjust_default(config);
  }
  config.out_dir = out_dir;
  return compile(config, options, progress);
}

} // namespace artimate::pipeline
