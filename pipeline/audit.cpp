#include "pipeline/audit.h"

#include "core/error.h"
#include "core/file_io.h"
#include "mesh/measures.h"
#include "mesh/tet_measures.h"
#include "pipeline/compile.h"
#include "pipeline/config.h"
#include "pipeline/contact.h"
#include "pipeline/output_folder.h"
#include "viz/audit_plots.h"
#include "viz/vtk_series.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>

namespace artimate::pipeline {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string fmt(double v, int decimals) {
  if (!std::isfinite(v)) {
    return "-";
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::vector<std::size_t> to_sizes(const std::vector<std::int64_t>& v) {
  return std::vector<std::size_t>(v.begin(), v.end());
}

/// What the audit runs on, checked before any work.
struct AuditPlan {
  std::vector<std::size_t> frames;
  std::vector<compare::AuditMode> vtk_modes;
  std::vector<std::size_t> vtk_frames;
};

AuditPlan plan_audit(const Bundle& b, const AuditJobOptions& options) {
  const std::string src = b.where();
  require_output_folder("audit", options.out_dir, options.replace);
  if (options.modes.empty()) {
    throw InputError("audit: no deformation mode given");
  }
  require_skinned_tongue(b);
  AuditPlan plan;
  plan.frames = to_sizes(options.frames.resolve(b.num_frames()));
  plan.vtk_modes = options.vtk_modes;
  if (plan.vtk_modes.empty()) {
    plan.vtk_modes.push_back(options.modes.front());
  }
  for (const auto& m : plan.vtk_modes) {
    if (std::none_of(options.modes.begin(), options.modes.end(), [&](const auto& a) { return a.name() == m.name(); })) {
      throw InputError("audit: VTK mode " + m.name() + " is not among the audited modes");
    }
  }
  if (options.vtk.mode == VtkFrameChoice::Mode::none) {
    plan.vtk_modes.clear();
  }
  const std::vector<std::int64_t> measured(plan.frames.begin(), plan.frames.end());
  plan.vtk_frames = to_sizes(resolve_vtk_frames(options.vtk, measured, b.num_frames(), options.frames.what));
  return plan;
}

json audit_report(const Bundle& b, const AuditJobOptions& options, const TongueTets& t,
                  const compare::VolumeAudit& a, const AuditPlan& plan) {
  const mesh::SurfaceMesh& tongue = b.tongue();
  const rig::Animation& animation = b.model.animation;
  return {{"format", "artimate-audit"},
          {"format_version", 1},
          {"source", b.where()},
          {"name", b.name},
          {"units", {{"volume", "mm3"}, {"length", "mm"}, {"time", "s"}}},
          {"tongue",
           {{"part", tongue.name},
            {"vertices", tongue.num_vertices()},
            {"faces", tongue.num_faces()},
            {"surface_volume_mm3", mesh::signed_volume(tongue) * 1e9}}},
          {"tet_mesh", to_json(t)},
          {"animation",
           {{"frames", animation.frames.size()},
            {"frame_rate_hz", animation.frame_rate_hz},
            {"start_time_s", animation.start_time_s},
            {"audited_frames", plan.frames.size()}}},
          {"volume_audit", compare::to_json(a)}};
}

/// vtk/: the chosen frames of each VTK mode as .vtu, a .pvd per mode and the worst frame.
json write_audit_vtk(const fs::path& dir, const Bundle& b, const TongueTets& t, const compare::VolumeAuditor& auditor,
                     const compare::VolumeAudit& a, const AuditPlan& plan, std::vector<std::string>& files) {
  json vtk_json = {{"unit", "mm"},
                   {"modes", json::array()},
                   {"frames", plan.vtk_frames},
                   {"cell_data", {"J", "dominant_bone", "inverted"}},
                   {"point_data", {"displacement"}},
                   {"worst", json::object()}};
  json bones = json::array();
  for (const rig::Bone& bone : b.model.armature.bones) {
    bones.push_back(bone.name);
  }
  bones.push_back("jaw");
  vtk_json["dominant_bone_names"] = bones;
  for (const auto& m : plan.vtk_modes) {
    vtk_json["modes"].push_back(m.name());
  }
  if (plan.vtk_modes.empty()) {
    return vtk_json;
  }
  fs::create_directories(dir / "vtk");
  viz::VtkWriteOptions vo;
  vo.scale = 1000.0;
  vo.unit = "mm";
  vo.write_time = true;
  std::vector<double> region_bone(static_cast<std::size_t>(a.tet_region.size()));
  for (Eigen::Index i = 0; i < a.tet_region.size(); ++i) {
    region_bone[static_cast<std::size_t>(i)] = a.regions[static_cast<std::size_t>(a.tet_region[i])].influence;
  }
  auto write_frame = [&](const fs::path& file, std::size_t f, const compare::AuditMode& mode) {
    const compare::PosedTets posed = auditor.pose(b.model.animation.frames[f], mode);
    viz::DataArray disp{"displacement", 3, {}, false};
    disp.values.resize(static_cast<std::size_t>(3 * posed.vertices.rows()));
    for (Eigen::Index v = 0; v < posed.vertices.rows(); ++v) {
      for (int k = 0; k < 3; ++k) {
        disp.values[static_cast<std::size_t>(3 * v + k)] = (posed.vertices(v, k) - t.tets.vertices(v, k)) * 1e3;
      }
    }
    viz::DataArray j{"J", 1, std::vector<double>(posed.j.data(), posed.j.data() + posed.j.size()), false};
    viz::DataArray bone{"dominant_bone", 1, region_bone, true};
    viz::DataArray inv{"inverted", 1, {}, true};
    inv.values.resize(static_cast<std::size_t>(posed.j.size()));
    for (Eigen::Index i = 0; i < posed.j.size(); ++i) {
      inv.values[static_cast<std::size_t>(i)] = posed.j[i] <= 0.0 ? 1.0 : 0.0;
    }
    viz::VtkWriteOptions fo = vo;
    fo.time_s = b.time_s(static_cast<std::int64_t>(f));
    viz::write_vtu(file, posed.vertices, t.tets.tets, {disp}, {j, bone, inv}, fo);
  };
  for (const compare::AuditMode& mode : plan.vtk_modes) {
    const std::string name = mode.name();
    fs::create_directories(dir / "vtk" / name);
    std::vector<viz::PvdEntry> entries;
    for (const std::size_t f : plan.vtk_frames) {
      const std::string rel = name + "/" + vtu_frame_file(static_cast<std::int64_t>(f));
      write_frame(dir / "vtk" / rel, f, mode);
      files.push_back("vtk/" + rel);
      entries.push_back({b.time_s(static_cast<std::int64_t>(f)), 0, b.tongue().name, rel});
    }
    viz::write_pvd(dir / "vtk" / (name + ".pvd"), entries);
    files.push_back("vtk/" + name + ".pvd");
    const auto it = std::find_if(a.modes.begin(), a.modes.end(),
                                 [&](const compare::ModeAudit& m) { return m.name == name; });
    const std::string worst = "worst_" + name + ".vtu";
    write_frame(dir / "vtk" / worst, it->min_j_frame, mode);
    files.push_back("vtk/" + worst);
    vtk_json["worst"][name] = {
        {"frame", it->min_j_frame}, {"min_j", it->min_j}, {"inverted", it->min_j <= 0.0}, {"file", "vtk/" + worst}};
  }
  return vtk_json;
}

/// volume_ratio.png and j_histogram.png (they need a display; without one the numbers stand).
json write_audit_plots(const fs::path& dir, const Bundle& b, const compare::VolumeAudit& a,
                       std::vector<std::string>& files, std::vector<std::string>& warnings) {
  json plots = json::array();
  try {
    // The plot wants non-decreasing times: frames in ascending order.
    std::vector<std::size_t> order(a.frames.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
      order[i] = i;
    }
    std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return a.frames[x] < a.frames[y]; });
    std::vector<double> times;
    for (const std::size_t i : order) {
      times.push_back(b.time_s(static_cast<std::int64_t>(a.frames[i])));
    }
    std::vector<viz::VolumeRatioSeries> series;
    for (const compare::ModeAudit& m : a.modes) {
      viz::VolumeRatioSeries s;
      s.name = m.name;
      for (const std::size_t i : order) {
        s.ratio.push_back(m.frames[i].ratio);
      }
      series.push_back(std::move(s));
    }
    viz::VolumeRatioPlotOptions po;
    po.title = "Tongue volume V/V0 (" + b.name + ")";
    po.segments = plot_segments(b);
    viz::plot_volume_ratio(times, series, dir / "volume_ratio.png", po);
    files.push_back("volume_ratio.png");
    plots.push_back("volume_ratio.png");
    const compare::JHistogram& h = a.modes.front().j_histogram;
    viz::JacobianHistogram bins;
    bins.lo = h.min;
    bins.width = (h.max - h.min) / double(h.counts.size());
    bins.counts.assign(h.counts.begin(), h.counts.end());
    viz::JacobianHistogramOptions ho;
    ho.title = "J per tet, all audited frames (" + a.modes.front().name + ")";
    viz::plot_jacobian_bins(bins, dir / "j_histogram.png", ho);
    files.push_back("j_histogram.png");
    plots.push_back("j_histogram.png");
  } catch (const IoError& e) {
    warnings.push_back(std::string("plots skipped: ") + e.what());
  }
  return plots;
}

std::string audit_summary(const Bundle& b, const AuditJobOptions& options, const TongueTets& t,
                          const compare::VolumeAudit& a, const compare::ContactSeries& contact, const AuditPlan& plan,
                          const std::vector<std::string>& files) {
  const mesh::SurfaceMesh& tongue = b.tongue();
  std::ostringstream s;
  s << "audited " << b.name << ": " << plan.frames.size() << " of " << b.num_frames() << " frames at "
    << fmt(b.frame_rate_hz(), 1) << " Hz; tongue " << tongue.num_vertices() << " vertices, V0 = "
    << fmt(a.rest_volume_m3 * 1e9, 1) << " mm^3, " << t.stats.num_tets << " tets (" << t.stats.num_interior_vertices
    << " interior vertices, TetGen " << fmt(t.tetgen_s, 2) << " s)\n";
  s << compare::comparison_table(a);
  for (const compare::ModeAudit& m : a.modes) {
    if (m.min_j <= 0.0 && !m.worst_inverted.empty()) {
      const auto& w = m.worst_inverted.front();
      s << "  worst inversion (" << m.name << "): frame " << m.min_j_frame << ", J = " << fmt(w.j, 3) << ", "
        << m.frames_with_inversion << " frames with inverted tets; worst in region "
        << a.regions[static_cast<std::size_t>(w.region)].name << " at (" << fmt(w.rest_centroid.x() * 1e3, 1)
        << ", " << fmt(w.rest_centroid.y() * 1e3, 1) << ", " << fmt(w.rest_centroid.z() * 1e3, 1) << ") mm (rest)\n";
      break;
    }
  }
  double d = 0.0;
  for (const auto& m : a.modes) {
    d = std::max(d, m.max_surface_discrepancy);
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1e", d);
  s << "  tet and surface volumes agree to " << buf << " (relative)\n";
  if (!contact.parts.empty()) {
    s << "  penetration of the skinned tongue (beyond rest): deepest " << fmt(contact.max_depth_m * 1e3, 2)
      << " mm, " << contact.frames_with_contact << " of " << contact.frames.size() << " frames with contact";
    for (std::size_t i = 0; i < contact.parts.size(); ++i) {
      const auto& p = contact.summary[i];
      s << (i == 0 ? "; " : ", ") << contact.parts[i] << " " << fmt(p.max_depth_m * 1e3, 2) << " mm";
      if (p.max_depth_frame >= 0 && p.max_depth_m > 0.0) {
        s << " (frame " << p.max_depth_frame << ")";
      }
    }
    s << "\n";
  }
  s << "  wrote " << options.out_dir.string() << "/: report.json, frames.csv";
  if (!contact.parts.empty()) {
    s << ", contact.csv";
  }
  std::size_t vtu = 0, png = 0;
  for (const auto& f : files) {
    vtu += f.size() > 4 && f.compare(f.size() - 4, 4, ".vtu") == 0 ? 1 : 0;
    png += f.size() > 4 && f.compare(f.size() - 4, 4, ".png") == 0 ? 1 : 0;
  }
  if (vtu > 0) {
    s << ", vtk/ (" << vtu << " .vtu, " << plan.vtk_modes.size() << " .pvd)";
  }
  for (const auto& f : files) {
    if (f.size() > 4 && f.compare(f.size() - 4, 4, ".png") == 0) {
      s << ", " << f;
    }
  }
  s << "\n";
  return s.str();
}

} // namespace

Bundle load_bundle_or_config(const fs::path& path, const ProgressCallback& progress,
                             const LoadBundleOptions& options) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw IoError(path.string() + ": no such bundle folder or configuration file");
  }
  if (!fs::is_directory(path, ec)) {
    // The production path reports its own stages (reading, ik, ...).
    return produce(read_config(path), progress);
  }
  report(progress, "loading bundle", 0.0);
  return load_bundle(path, options);
}

AuditJobResult audit(const Bundle& b, const AuditJobOptions& options, const ProgressCallback& progress) {
  const AuditPlan plan = plan_audit(b, options);
  report(progress, "tetrahedralize", 0.05);
  const TongueTets t = tetrahedralize_tongue(b, options.tetrahedralize, options.weights);

  report(progress, "audit", 0.15);
  compare::AuditOptions ao;
  ao.modes = options.modes;
  ao.frames = plan.frames;
  ao.num_threads = options.num_threads;
  ao.correction_anchors = b.virtual_coil_binding.rest;
  ao.correction = options.correction;
  const compare::VolumeAuditor auditor(t.tets, b.model.armature, t.weights, ao);
  AuditJobResult result;
  result.audit = auditor.audit(b.model.animation, [&](std::string_view stage, double f) {
    report(progress, stage, 0.2 + 0.65 * f);
  });
  const compare::VolumeAudit& a = result.audit;

  std::optional<compare::ContactMeter> meter;
  if (options.contact) {
    report(progress, "contact", 0.85);
    meter.emplace(bundle_contact_meter(b, options.contact_options));
    const std::vector<std::int64_t> frames(plan.frames.begin(), plan.frames.end());
    result.contact = skinned_contact(b, *meter, frames, options.num_threads);
  }

  report(progress, "writing", 0.9);
  result.report = audit_report(b, options, t, a, plan);
  if (meter) {
    result.report["contact"] = compare::to_json(*meter, result.contact);
    result.report["contact"]["surface"] = std::string("skinned (") + rig::to_string(b.skinning) + ", as exported)";
  }
  std::vector<std::string> files;
  std::vector<std::string> warnings = b.warnings;
  write_directory_atomic(
      options.out_dir,
      [&](const fs::path& dir) {
        write_file_atomic(dir / "frames.csv", compare::frames_csv(a));
        files.push_back("frames.csv");
        if (meter) {
          write_file_atomic(dir / "contact.csv", compare::contact_csv(result.contact));
          files.push_back("contact.csv");
        }
        result.report["vtk"] = write_audit_vtk(dir, b, t, auditor, a, plan, files);
        result.report["plots"] = options.plots ? write_audit_plots(dir, b, a, files, warnings) : json::array();
        if (meter && options.plots && !result.contact.parts.empty()) {
          try {
            plot_penetration(result.contact, b, dir / "penetration.png",
                             "Skinned tongue: penetration into the rigid parts (" + b.name + ")");
            files.push_back("penetration.png");
            result.report["plots"].push_back("penetration.png");
          } catch (const IoError& e) {
            warnings.push_back(std::string("penetration plot skipped: ") + e.what());
          }
        }
        result.report["warnings"] = warnings;
        files.push_back("report.json");
        write_file_atomic(dir / "report.json", result.report.dump(2) + "\n");
      },
      options.replace);
  result.out_dir = options.out_dir;
  result.files = files;
  result.warnings = warnings;
  result.summary = audit_summary(b, options, t, a, result.contact, plan, files);
  report(progress, "done", 1.0);
  return result;
}

AuditJobResult audit(const fs::path& bundle_or_config, const AuditJobOptions& options,
                     const ProgressCallback& progress) {
  require_output_folder("audit", options.out_dir, options.replace);
  return audit(load_bundle_or_config(bundle_or_config, progress), options, progress);
}

} // namespace artimate::pipeline
