#include "pipeline/reports.h"

#include "core/error.h"

#include <algorithm>
#include <cmath>

namespace artimate::pipeline {

using nlohmann::json;

namespace {

json vec_json(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }
json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(); }

/// The tongue's morph targets, as a phrase for the manifest ("" without any).
std::string tongue_morphs(const Bundle& b) {
  std::vector<std::string> names;
  for (const auto& m : b.model.morph_targets) {
    if (m.part == b.tongue_part) {
      names.push_back(m.name);
    }
  }
  if (names.empty()) {
    return {};
  }
  const bool volume = std::all_of(names.begin(), names.end(), [](const std::string& n) {
    return n.rfind("volume_correction_", 0) == 0;
  });
  if (volume) {
    return "volume-corrected (morph targets volume_correction_inflate/deflate)";
  }
  std::string list;
  for (const auto& n : names) {
    list += (list.empty() ? "" : ", ") + n;
  }
  return std::to_string(names.size()) + " morph targets (" + list + ")";
}

json volume_correction_json(const Bundle& b) {
  const ProductionRecord& r = *b.production;
  if (!r.volume_correction) {
    return {{"enabled", false}};
  }
  const VolumeCorrectionRecord& v = *r.volume_correction;
  const rig::VolumeCorrectionSummary& s = v.solved;
  json anchors = json::array();
  for (const CoilInfo& c : b.coils_info) {
    if (c.role == CoilRole::tongue || c.role == CoilRole::fixed) {
      anchors.push_back(c.node);
    }
  }
  const compare::VolumeSeriesStats& after = *r.validation.tongue_volume;
  return {{"enabled", true},
          {"method", "per-frame offset along the skinned rest morph target (vertex normals "
                     "masked near the virtual coils), solved under LBS; rig/volume_correction.h"},
          {"anchors", anchors},
          {"inner_radius_mm", v.options.inner_radius_m * 1e3},
          {"outer_radius_mm", v.options.outer_radius_m * 1e3},
          {"solved",
           {{"skinning", "lbs"},
            {"max_abs_alpha_mm", s.max_abs_alpha_mm},
            {"max_vertex_displacement_mm", s.max_vertex_displacement_mm},
            {"max_coil_displacement_mm", s.max_coil_displacement_mm},
            {"frames", s.frames},
            {"frames_not_converged", s.frames_not_converged},
            {"ratio_before", {{"min", s.ratio_before_min}, {"max", s.ratio_before_max}}},
            {"ratio_after", {{"min", s.ratio_after_min}, {"max", s.ratio_after_max}}}}},
          {"analysis",
           {{"skinning", rig::to_string(b.skinning)},
            // The analysis surface carries the LBS-solved α: its frames are the solve's.
            {"frames_not_converged", s.frames_not_converged},
            {"ratio_before", {{"min", v.analysis_before.min_ratio}, {"max", v.analysis_before.max_ratio}}},
            {"ratio_after", {{"min", after.min_ratio}, {"max", after.max_ratio}}}}},
          {"virtual_vs_targets_rmse_mm",
           {{"uncorrected", v.rmse_uncorrected_mm},
            {"corrected", v.rmse_corrected_mm},
            {"growth", v.rmse_corrected_mm - v.rmse_uncorrected_mm}}},
          {"outputs", {{"virtual_coils", true}, {"tongue_volume", true}, {"model.glb", true}, {"model.dae", false}}}};
}

json ik_json(const ProductionRecord& r) {
  json j = {{"unreached_targets", r.unreached_targets},
            {"frames_not_converged", r.frames_not_converged},
            {"mean_iterations", r.mean_iterations},
            {"max_iterations", r.max_iterations},
            {"missing_coil_samples", r.missing_coil_samples}};
  json orientation = json::array();
  for (std::size_t k = 0; k < r.ik_oriented.size() && k < r.ik_nodes.size(); ++k) {
    if (!r.ik_oriented[k]) {
      continue;
    }
    double sum = 0.0, mx = 0.0;
    std::int64_t n = 0;
    for (const auto& frame : r.ik_angle_error_rad) {
      if (k < frame.size() && std::isfinite(frame[k])) {
        sum += frame[k];
        mx = std::max(mx, frame[k]);
        ++n;
      }
    }
    orientation.push_back({{"coil", r.ik_nodes[k]},
                           {"frames", n},
                           {"mean_angle_error_deg", n > 0 ? sum / double(n) * 180.0 / M_PI : 0.0},
                           {"max_angle_error_deg", mx * 180.0 / M_PI}});
  }
  j["orientation_weight_mm"] = r.config.ik.orientation_weight_m * 1e3;
  j["orientation_targets"] = orientation;
  if (r.layout_fit) {
    j["layout_fit_rms_mm"] = r.layout_fit->rms * 1e3;
    j["layout_fit_max_mm"] = r.layout_fit->max * 1e3;
  }
  if (r.target_smoothing) {
    const ik::TargetSmoothing& s = *r.target_smoothing;
    j["target_smoothing"] = {{"cutoff_hz", s.cutoff_hz},
                             {"filter", "zero-phase Butterworth, order " + std::to_string(s.order) +
                                            " per pass (forward-backward)"},
                             {"runs", s.runs},
                             {"short_runs", s.short_runs}};
  }
  return j;
}

json options_json(const Config& c) {
  const ema::PreprocessOptions& p = c.ema.preprocess;
  return {{"repair", p.repair && p.repair->interpolate},
          {"max_gap_ms", (p.repair ? p.repair->max_gap_s : 0.0) * 1e3},
          {"smooth_hz", p.smooth_hz},
          {"target_smooth_hz", c.ik.targets.smooth_hz},
          {"reference_frame", c.ik.targets.reference_frame},
          {"fit_layout", c.ik.targets.fit_layout},
          {"jaw_model", c.ik.targets.jaw_model == ik::JawModel::hinge ? "hinge" : "translation"},
          {"volume_preserving", c.ik.solve.preserve_volume},
          {"volume_correction", c.output.volume_correction},
          {"skinning", rig::to_string(c.output.skinning)},
          {"vtk", c.output.vtk},
          {"vtk_every", c.output.vtk_every},
          {"vtk_frames", c.output.vtk_frames}};
}

} // namespace

json to_json(const ema::PreprocessReport& r) {
  json j = {{"frames_in", r.num_frames_in}, {"rate_hz_in", r.rate_hz_in}};
  if (r.bad_samples) {
    j["bad_samples"] = r.bad_samples->invalid;
    j["rms_checked"] = r.bad_samples->rms_checked;
  }
  if (r.repair) {
    const auto& p = *r.repair;
    json gaps = json::array();
    for (const ema::Gap& g : p.unrepaired) {
      gaps.push_back({{"channel", r.channel_names.at(static_cast<std::size_t>(g.channel))},
                      {"start_s", g.start_s},
                      {"end_s", g.end_s},
                      {"status", ema::to_string(g.status)}});
    }
    j["repair"] = {{"interpolate", p.interpolate},
                   {"max_gap_ms", p.max_gap_s * 1e3},
                   {"max_gap_frames", p.max_gap_frames},
                   {"gaps", p.total.gaps},
                   {"gaps_repaired", p.total.repaired_gaps},
                   {"samples_repaired", p.total.repaired_samples},
                   {"gaps_left", p.total.gaps - p.total.repaired_gaps},
                   {"samples_unrepaired", p.total.unrepaired_samples},
                   {"unrepaired_gaps", gaps}};
  }
  if (r.head_correction) {
    const auto& h = *r.head_correction;
    j["head_correction"] = {
        {"reference_coils", h.reference_coils},
        {"reference", h.reference == ema::HeadReference::frame ? "frame " + std::to_string(h.reference_frame)
                                                                : std::string("mean")},
        {"max_residual_mm", h.max_residual_m * 1e3},
        {"max_rms_residual_mm", h.max_rms_residual_m * 1e3},
        {"frames_without_fit", h.frames_without_fit()},
        {"frames_too_few_reference", h.frames_too_few_reference},
        {"frames_degenerate", h.frames_degenerate}};
  }
  if (r.smoothing) {
    const auto& s = *r.smoothing;
    j["smoothing"] = {{"cutoff_hz", s.cutoff_hz},
                      {"filter", "zero-phase Butterworth, order " + std::to_string(s.order) +
                                     " per pass (forward-backward)"},
                      {"order", s.order},
                      {"runs", s.runs},
                      {"short_runs", s.short_runs},
                      {"invalidated_samples", s.invalidated_samples}};
  }
  if (r.resampling) {
    const auto& s = *r.resampling;
    j["resampling"] = {{"from_hz", s.from_hz},
                       {"to_hz", s.to_hz},
                       {"anti_alias_cutoff_hz", s.anti_alias_cutoff_hz},
                       {"num_frames", s.num_frames}};
  }
  return j;
}

json skinning_json(const Bundle& b, bool with_vtk) {
  const std::string method = rig::to_string(b.skinning);
  const std::string morphs = tongue_morphs(b);
  const bool volume = morphs.rfind("volume-corrected", 0) == 0;
  const std::string analysis = morphs.empty() ? method : method + (volume ? ", volume-corrected" : ", " + morphs);
  return {{"exports", "lbs"},
          {"model.dae", morphs.empty() ? "lbs" : "lbs, uncorrected"},
          {"model.glb", morphs.empty() ? "lbs" : "lbs, " + morphs},
          {"virtual_coils", analysis},
          {"tongue_volume", analysis},
          {"vtk", with_vtk ? json(analysis) : json()}};
}

json report_json(const Bundle& b, bool with_vtk) {
  if (!b.production) {
    throw InputError(b.where() + ": the bundle has no production record to report (it was loaded, not produced)");
  }
  const ProductionRecord& r = *b.production;
  const std::int64_t nf = b.num_frames();
  const double rate = b.frame_rate_hz();
  json j = compare::to_json(r.validation);
  j["frames"] = nf;
  j["frame_rate_hz"] = rate;
  j["duration_s"] = double(nf) / rate;
  j["start_time_s"] = b.model.animation.start_time_s;
  j["skinning"] = skinning_json(b, with_vtk);
  j["tongue_volume"]["method"] = "surface (divergence theorem), " + rig::to_string(b.skinning);
  j["preprocessing"] = to_json(r.preprocessing);
  j["ik"] = ik_json(r);
  j["weights"] = {{"vertices_without_visible_bone", r.vertices_without_visible_bone},
                  {"fallback_components", r.fallback_components}};
  if (r.fixed_vs_coils) {
    json nodes = json::array(), coils = json::array();
    for (const CoilInfo& c : b.coils_info) {
      if (c.role == CoilRole::fixed) {
        nodes.push_back(c.node);
        coils.push_back(c.channel);
      }
    }
    j["fixed"] = {{"note", "fixed armature nodes with a coil: not IK targets (a fixed node cannot move); "
                           "their virtual coil compared with the measured coil"},
                  {"nodes", nodes},
                  {"coils", coils},
                  {"virtual_vs_coils", compare::to_json(*r.fixed_vs_coils)}};
  }
  j["volume_correction"] = volume_correction_json(b);
  j["warnings"] = b.warnings;
  return j;
}

json manifest_json(const Bundle& b, const std::vector<std::string>& files, bool with_vtk) {
  const std::int64_t nf = b.num_frames();
  const double rate = b.frame_rate_hz();
  const double t0 = b.model.animation.start_time_s;
  json parts = json::array();
  for (std::size_t i = 0; i < b.model.parts.size(); ++i) {
    json p = {{"name", b.model.parts[i].name},
              {"binding", to_string(b.bindings.at(i))},
              {"vertices", b.model.parts[i].num_vertices()},
              {"faces", b.model.parts[i].num_faces()}};
    if (static_cast<int>(i) == b.tongue_part) {
      p["tongue"] = true;
    }
    parts.push_back(std::move(p));
  }
  json coils = json::array();
  for (const CoilInfo& c : b.coils_info) {
    json e = {{"coil", c.channel}, {"role", to_string(c.role)}};
    if (!c.node.empty()) {
      e["node"] = c.node;
    }
    if (c.seed.allFinite()) {
      e["seed_m"] = vec_json(c.seed);
    }
    coils.push_back(std::move(e));
  }
  json m = {{"format", "artimate-bundle"},
            {"format_version", 2},
            {"name", b.name},
            {"units", {{"length", "m"}, {"time", "s"}}},
            {"frame", "x forward, y left, z up (model frame)"},
            {"frame_rate_hz", rate},
            {"num_frames", nf},
            {"start_time_s", t0},
            {"animation",
             {{"frame_rate_hz", rate},
              {"num_frames", nf},
              {"start_time_s", t0},
              {"duration_s", double(nf) / rate},
              {"time_note", "exported keyframe times start at 0; add start_time_s for the recording's "
                            "clock (segmentation.lab, validation/*.pos)"}}},
            {"skinning_exported", "lbs"},
            {"skinning", skinning_json(b, with_vtk)},
            {"parts", parts},
            {"coils", coils},
            {"files", files}};
  if (b.tongue_part >= 0) {
    const TongueFrame& t = b.tongue_frame;
    m["tongue"] = {{"part", b.tongue().name},
                   {"midsagittal_plane", {{"point_m", vec_json(t.plane.point)}, {"normal", vec_json(t.plane.normal)}}},
                   {"plane_fit_rms_mm", finite_or_null(t.plane_fit_rms_m * 1e3)},
                   {"long_axis", vec_json(t.long_axis)}};
  }
  if (b.production) {
    json sources = json::array();
    for (const SourceFile& s : b.production->sources) {
      sources.push_back({{"role", s.role}, {"file", s.file}, {"sha256", s.sha256}});
    }
    m["sources"] = sources;
    m["options"] = options_json(b.production->config);
  }
  return m;
}

} // namespace artimate::pipeline
