#include "pipeline/audit.h"

#include "core/error.h"
#include "core/file_io.h"
#include "core/text.h"
#include "mesh/measures.h"
#include "mesh/tet_measures.h"
#include "pipeline/bundle_read.h"
#include "pipeline/config.h"
#include "viz/audit_plots.h"
#include "viz/vtk_series.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <set>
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

std::string frame_file(std::size_t frame) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "frame_%06zu.vtu", frame);
  return buf;
}

std::size_t parse_index(std::string_view text, std::string_view item, std::size_t num_frames,
                        std::string_view what) {
  const auto v = parse_int(trim(text));
  if (!v || *v < 0) {
    throw InputError(std::string(what) + ": '" + std::string(item) +
                     "' is not a frame number, range A-B or A-B:STEP");
  }
  if (static_cast<std::size_t>(*v) >= num_frames) {
    throw InputError(std::string(what) + ": frame " + std::to_string(*v) + " is out of range (the animation has " +
                     std::to_string(num_frames) + " frames, 0.." + std::to_string(num_frames - 1) + ")");
  }
  return static_cast<std::size_t>(*v);
}

/// The skinned part of a bundle: the manifest's part with binding "skinned", else the part
/// named "tongue".
int find_tongue(const LoadedBundle& b) {
  std::string name;
  if (b.manifest.contains("parts") && b.manifest["parts"].is_array()) {
    for (const json& p : b.manifest["parts"]) {
      if (p.value("binding", std::string()) == "skinned") {
        name = p.value("name", std::string());
      }
    }
  }
  if (name.empty()) {
    name = "tongue";
  }
  for (std::size_t i = 0; i < b.model.parts.size(); ++i) {
    if (b.model.parts[i].name == name) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

std::vector<std::size_t> evenly_spaced(const std::vector<std::size_t>& frames, std::size_t n) {
  if (frames.size() <= n) {
    return frames;
  }
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < n; ++i) {
    out.push_back(frames[i * (frames.size() - 1) / (n - 1)]);
  }
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

} // namespace

std::vector<std::size_t> parse_frame_list(std::string_view spec, std::size_t num_frames, std::string_view what) {
  const std::string_view s = trim(spec);
  std::vector<std::size_t> out;
  if (num_frames == 0) {
    throw InputError(std::string(what) + ": the animation has no frames");
  }
  if (s.empty() || s == "all") {
    out.resize(num_frames);
    for (std::size_t f = 0; f < num_frames; ++f) {
      out[f] = f;
    }
    return out;
  }
  std::set<std::size_t> seen;
  for (std::string_view raw : split(s, ',')) {
    const std::string_view item = trim(raw);
    if (item.empty()) {
      throw InputError(std::string(what) + ": empty item in '" + std::string(spec) + "'");
    }
    std::string_view range = item;
    std::size_t step = 1;
    if (const auto colon = item.find(':'); colon != std::string_view::npos) {
      range = item.substr(0, colon);
      const auto st = parse_int(trim(item.substr(colon + 1)));
      if (!st || *st < 1) {
        throw InputError(std::string(what) + ": '" + std::string(item) + "' has a step that is not an integer >= 1");
      }
      step = static_cast<std::size_t>(*st);
    }
    std::size_t a = 0, b = 0;
    if (const auto dash = range.find('-'); dash != std::string_view::npos && dash > 0) {
      a = parse_index(range.substr(0, dash), item, num_frames, what);
      b = parse_index(range.substr(dash + 1), item, num_frames, what);
      if (b < a) {
        throw InputError(std::string(what) + ": '" + std::string(item) + "' ends before it starts");
      }
    } else {
      if (step != 1) {
        throw InputError(std::string(what) + ": '" + std::string(item) + "': a step needs a range A-B:STEP");
      }
      a = b = parse_index(range, item, num_frames, what);
    }
    for (std::size_t f = a; f <= b; f += step) {
      if (seen.insert(f).second) {
        out.push_back(f);
      }
    }
  }
  return out;
}

AuditInput audit_input(const Production& p, const fs::path& source) {
  AuditInput in;
  in.source = source;
  in.name = p.name;
  in.model = p.model;
  in.tongue_part = p.tongue_part;
  in.anchors = p.virtual_coil_rest;
  in.segmentation = p.segmentation;
  in.warnings = p.warnings;
  return in;
}

AuditInput load_audit_input(const fs::path& path, const ProgressCallback& progress) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw IoError(path.string() + ": no such bundle folder or configuration file");
  }
  if (!fs::is_directory(path, ec)) {
    const Config config = read_config(path);
    // The production path reports its own stages (reading, ik, ...) before the audit's.
    return audit_input(produce(config, progress), path);
  }
  report(progress, "loading bundle", 0.0);
  LoadBundleOptions lo;
  lo.read_validation = false;
  LoadedBundle b = load_bundle(path, lo);
  AuditInput in;
  in.source = path;
  in.name = b.name;
  in.tongue_part = find_tongue(b);
  if (in.tongue_part < 0) {
    throw InputError(path.string() + ": the bundle has no skinned part (manifest.json's parts "
                                     "list none with binding \"skinned\" and no part is named tongue)");
  }
  const auto t = static_cast<std::size_t>(in.tongue_part);
  const mesh::SurfaceMesh& tongue = b.model.parts[t];
  if (t >= b.model.weights.size() || !b.model.weights[t]) {
    throw InputError(path.string() + ": model.glb's part '" + tongue.name + "' has no skin weights");
  }
  const rig::SkinWeights& w = *b.model.weights[t];
  if (w.num_vertices() != tongue.num_vertices()) {
    throw InputError(path.string() + ": model.glb's tongue '" + tongue.name + "' has " +
                     std::to_string(tongue.num_vertices()) + " vertices but " +
                     std::to_string(w.num_vertices()) + " skin weights: the model does not match its weights");
  }
  for (const json& p : b.manifest.value("parts", json::array())) {
    if (p.value("name", std::string()) == tongue.name && p.contains("vertices") &&
        p["vertices"].is_number_integer() && p["vertices"].get<std::int64_t>() != tongue.num_vertices()) {
      throw InputError(path.string() + ": manifest.json says part '" + tongue.name + "' has " +
                       std::to_string(p["vertices"].get<std::int64_t>()) + " vertices, model.glb has " +
                       std::to_string(tongue.num_vertices()) + ": the model does not match the bundle");
    }
  }
  rig::require_valid_weights(w, tongue.num_vertices(), static_cast<int>(b.model.armature.bones.size()),
                             path.string() + ": the tongue's weights");
  // The virtual coils sit at the tongue nodes' seeds: the tails of the bones that move.
  std::vector<Eigen::Vector3d> anchors;
  for (const rig::Bone& bone : b.model.armature.bones) {
    if (!bone.is_fixed && !bone.is_jaw_attached) {
      anchors.push_back(bone.tail);
    }
  }
  in.anchors.resize(static_cast<Eigen::Index>(anchors.size()), 3);
  for (std::size_t i = 0; i < anchors.size(); ++i) {
    in.anchors.row(static_cast<Eigen::Index>(i)) = anchors[i].transpose();
  }
  in.segmentation = b.segmentation;
  in.model = std::move(b.model);
  return in;
}

AuditJobResult audit(const AuditInput& input, const AuditJobOptions& options, const ProgressCallback& progress) {
  AuditJobResult result;
  const std::string src = input.source.string();
  // ---- checks, before any work or writing ---------------------------------------------
  if (options.out_dir.empty()) {
    throw InputError("audit: no output folder given (--out DIR)");
  }
  {
    std::error_code ec;
    if (fs::exists(options.out_dir, ec) && !options.replace) {
      throw IoError(options.out_dir.string() + ": exists (use --force to replace it)");
    }
  }
  const rig::SkinnedModel& model = input.model;
  if (input.tongue_part < 0 || static_cast<std::size_t>(input.tongue_part) >= model.parts.size()) {
    throw InputError(src + ": no skinned part (tongue) to audit");
  }
  const auto tp = static_cast<std::size_t>(input.tongue_part);
  const mesh::SurfaceMesh& tongue = model.parts[tp];
  if (tp >= model.weights.size() || !model.weights[tp]) {
    throw InputError(src + ": the tongue '" + tongue.name + "' has no skin weights");
  }
  const rig::SkinWeights& surface_weights = *model.weights[tp];
  if (surface_weights.num_vertices() != tongue.num_vertices()) {
    throw InputError(src + ": the tongue '" + tongue.name + "' has " + std::to_string(tongue.num_vertices()) +
                     " vertices but " + std::to_string(surface_weights.num_vertices()) +
                     " skin weights: the model does not match its weights");
  }
  rig::require_valid_weights(surface_weights, tongue.num_vertices(), static_cast<int>(model.armature.bones.size()),
                             src + ": the tongue's weights");
  const rig::Animation& animation = model.animation;
  const std::size_t nframes = animation.frames.size();
  const std::vector<std::size_t> frames = parse_frame_list(options.frames, nframes, "--frames");
  const std::vector<compare::AuditMode> modes = compare::parse_modes(options.modes);
  std::vector<compare::AuditMode> vtk_modes;
  if (options.vtk_modes.empty()) {
    vtk_modes.push_back(modes.front());
  } else if (options.vtk_modes != "none") {
    for (const auto& m : compare::parse_modes(options.vtk_modes)) {
      const bool audited = std::any_of(modes.begin(), modes.end(), [&](const auto& a) { return a.name() == m.name(); });
      if (!audited) {
        throw InputError("--vtk-modes: " + m.name() + " is not among the audited modes (--mode)");
      }
      vtk_modes.push_back(m);
    }
  }
  std::vector<std::size_t> vtk_frames;
  if (options.vtk_frames == "auto") {
    vtk_frames = evenly_spaced(frames, 50);
  } else if (options.vtk_frames == "none") {
    vtk_modes.clear();
  } else if (options.vtk_frames == "all" || options.vtk_frames.empty()) {
    vtk_frames = frames;
  } else {
    vtk_frames = parse_frame_list(options.vtk_frames, nframes, "--vtk-frames");
    for (std::size_t f : vtk_frames) {
      if (std::find(frames.begin(), frames.end(), f) == frames.end()) {
        throw InputError("--vtk-frames: frame " + std::to_string(f) + " is not among the audited frames (--frames)");
      }
    }
  }

  // ---- tets, weights, audit -----------------------------------------------------------
  report(progress, "tetrahedralize", 0.05);
  mesh::SurfaceMesh named = tongue;
  if (named.name.empty()) {
    named.name = "tongue";
  }
  named.name = src + ": " + named.name;
  const auto t0 = std::chrono::steady_clock::now();
  mesh::TetMesh tets = mesh::tetrahedralize(named, options.tetrahedralize);
  const double tetgen_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  tets.name = tongue.name;
  const mesh::TetMeshStats stats = mesh::tet_mesh_stats(tets);
  report(progress, "weights", 0.15);
  const rig::SkinWeights weights = rig::tet_weights(tets, surface_weights, options.weights);

  compare::AuditOptions ao;
  ao.modes = modes;
  ao.frames = frames;
  ao.num_threads = options.num_threads;
  ao.correction_anchors = input.anchors;
  ao.correction = options.correction;
  const compare::VolumeAuditor auditor(tets, model.armature, weights, ao);
  ProgressCallback scaled;
  if (progress) {
    scaled = [&progress](std::string_view stage, double f) { progress(stage, 0.2 + 0.65 * f); };
  }
  result.audit = auditor.audit(animation, scaled);
  const compare::VolumeAudit& a = result.audit;

  // ---- report -------------------------------------------------------------------------
  report(progress, "writing", 0.85);
  json vtk_json = {{"unit", "mm"},
                   {"modes", json::array()},
                   {"frames", vtk_frames},
                   {"cell_data", {"J", "dominant_bone", "inverted"}},
                   {"point_data", {"displacement"}},
                   {"worst", json::object()}};
  for (const auto& m : vtk_modes) {
    vtk_json["modes"].push_back(m.name());
  }
  json bones = json::array();
  for (const rig::Bone& b : model.armature.bones) {
    bones.push_back(b.name);
  }
  bones.push_back("jaw");
  vtk_json["dominant_bone_names"] = bones;
  result.report = {{"format", "artimate-audit"},
                   {"format_version", 1},
                   {"source", src},
                   {"name", input.name},
                   {"units", {{"volume", "mm3"}, {"length", "mm"}, {"time", "s"}}},
                   {"tongue",
                    {{"part", tongue.name},
                     {"vertices", tongue.num_vertices()},
                     {"faces", tongue.num_faces()},
                     {"surface_volume_mm3", mesh::signed_volume(tongue) * 1e9}}},
                   {"tet_mesh",
                    {{"tetgen_switches", mesh::tetgen_switches(options.tetrahedralize,
                                                               1.0 / mesh::bounding_box(tongue).diagonal())},
                     {"vertices", stats.num_vertices},
                     {"interior_vertices", stats.num_interior_vertices},
                     {"tets", stats.num_tets},
                     {"volume_mm3", stats.volume_m3 * 1e9},
                     {"min_dihedral_deg", stats.min_dihedral_deg},
                     {"max_dihedral_deg", stats.max_dihedral_deg},
                     {"max_radius_edge_ratio", stats.max_radius_edge_ratio},
                     {"mean_radius_edge_ratio", stats.mean_radius_edge_ratio},
                     {"tetgen_seconds", tetgen_s}}},
                   {"animation",
                    {{"frames", nframes},
                     {"frame_rate_hz", animation.frame_rate_hz},
                     {"start_time_s", animation.start_time_s},
                     {"audited_frames", frames.size()}}},
                   {"volume_audit", compare::to_json(a)}};

  const double rate = animation.frame_rate_hz > 0 ? animation.frame_rate_hz : 1.0;
  auto recording_time = [&](std::size_t f) { return animation.start_time_s + double(f) / rate; };

  // ---- output folder (atomic) ---------------------------------------------------------
  std::vector<std::string> files;
  std::vector<std::string> warnings = input.warnings;
  json plots = json::array();
  write_directory_atomic(
      options.out_dir,
      [&](const fs::path& dir) {
        write_file_atomic(dir / "frames.csv", compare::frames_csv(a));
        files.push_back("frames.csv");
        if (!vtk_modes.empty()) {
          fs::create_directories(dir / "vtk");
          viz::VtkWriteOptions vo;
          vo.scale = 1000.0;
          vo.unit = "mm";
          vo.write_time = true;
          std::vector<double> region_bone(a.tet_region.size());
          for (Eigen::Index t = 0; t < a.tet_region.size(); ++t) {
            region_bone[static_cast<std::size_t>(t)] =
                a.regions[static_cast<std::size_t>(a.tet_region[t])].influence;
          }
          auto write_frame = [&](const fs::path& file, std::size_t f, const compare::AuditMode& mode) {
            const compare::PosedTets posed = auditor.pose(animation.frames[f], mode);
            viz::DataArray disp{"displacement", 3, {}, false};
            disp.values.resize(static_cast<std::size_t>(3 * posed.vertices.rows()));
            for (Eigen::Index v = 0; v < posed.vertices.rows(); ++v) {
              for (int k = 0; k < 3; ++k) {
                disp.values[static_cast<std::size_t>(3 * v + k)] = (posed.vertices(v, k) - tets.vertices(v, k)) * 1e3;
              }
            }
            viz::DataArray j{"J", 1, std::vector<double>(posed.j.data(), posed.j.data() + posed.j.size()), false};
            viz::DataArray bone{"dominant_bone", 1, region_bone, true};
            viz::DataArray inv{"inverted", 1, {}, true};
            inv.values.resize(static_cast<std::size_t>(posed.j.size()));
            for (Eigen::Index t = 0; t < posed.j.size(); ++t) {
              inv.values[static_cast<std::size_t>(t)] = posed.j[t] <= 0.0 ? 1.0 : 0.0;
            }
            viz::VtkWriteOptions fo = vo;
            fo.time_s = recording_time(f);
            viz::write_vtu(file, posed.vertices, tets.tets, {disp}, {j, bone, inv}, fo);
          };
          for (const compare::AuditMode& mode : vtk_modes) {
            const std::string name = mode.name();
            fs::create_directories(dir / "vtk" / name);
            std::vector<viz::PvdEntry> entries;
            for (std::size_t f : vtk_frames) {
              const std::string rel = name + "/" + frame_file(f);
              write_frame(dir / "vtk" / rel, f, mode);
              files.push_back("vtk/" + rel);
              entries.push_back({recording_time(f), 0, tongue.name, rel});
            }
            viz::write_pvd(dir / "vtk" / (name + ".pvd"), entries);
            files.push_back("vtk/" + name + ".pvd");
            const auto it = std::find_if(a.modes.begin(), a.modes.end(),
                                         [&](const compare::ModeAudit& m) { return m.name == name; });
            const std::string worst = "worst_" + name + ".vtu";
            write_frame(dir / "vtk" / worst, it->min_j_frame, mode);
            files.push_back("vtk/" + worst);
            vtk_json["worst"][name] = {{"frame", it->min_j_frame},
                                       {"min_j", it->min_j},
                                       {"inverted", it->min_j <= 0.0},
                                       {"file", "vtk/" + worst}};
          }
        }
        if (options.plots) {
          // Plots need a display (VTK offscreen on X11); without one the numbers still stand.
          try {
            std::vector<double> times;
            for (std::size_t f : a.frames) {
              times.push_back(recording_time(f));
            }
            std::vector<viz::VolumeRatioSeries> series;
            for (const compare::ModeAudit& m : a.modes) {
              viz::VolumeRatioSeries s;
              s.name = m.name;
              for (const compare::FrameAudit& fa : m.frames) {
                s.ratio.push_back(fa.ratio);
              }
              series.push_back(std::move(s));
            }
            // The plot wants non-decreasing times: frames in ascending order.
            std::vector<std::size_t> order(times.size());
            for (std::size_t i = 0; i < order.size(); ++i) {
              order[i] = i;
            }
            std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return times[x] < times[y]; });
            std::vector<double> sorted_times;
            for (std::size_t i : order) {
              sorted_times.push_back(times[i]);
            }
            for (auto& s : series) {
              std::vector<double> r;
              for (std::size_t i : order) {
                r.push_back(s.ratio[i]);
              }
              s.ratio = std::move(r);
            }
            viz::VolumeRatioPlotOptions po;
            po.title = "Tongue volume V/V0 (" + input.name + ")";
            if (input.segmentation && !input.segmentation->tiers.empty()) {
              for (const ema::Segment& seg : input.segmentation->tiers.front().items) {
                if (seg.end_s > seg.start_s) {
                  po.segments.push_back({seg.start_s, seg.end_s, seg.label});
                }
              }
            }
            viz::plot_volume_ratio(sorted_times, series, dir / "volume_ratio.png", po);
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
        }
        result.report["vtk"] = vtk_json;
        result.report["plots"] = plots;
        result.report["warnings"] = warnings;
        files.push_back("report.json");
        write_file_atomic(dir / "report.json", result.report.dump(2) + "\n");
      },
      options.replace);
  result.out_dir = options.out_dir;
  result.files = files;
  result.warnings = warnings;

  // ---- summary ------------------------------------------------------------------------
  std::ostringstream s;
  s << "audited " << input.name << ": " << frames.size() << " of " << nframes << " frames at "
    << fmt(animation.frame_rate_hz, 1) << " Hz; tongue " << tongue.num_vertices() << " vertices, V0 = "
    << fmt(a.rest_volume_m3 * 1e9, 1) << " mm^3, " << stats.num_tets << " tets (" << stats.num_interior_vertices
    << " interior vertices, TetGen " << fmt(tetgen_s, 2) << " s)\n";
  s << compare::comparison_table(a);
  for (const compare::ModeAudit& m : a.modes) {
    if (m.min_j <= 0.0 && !m.worst_inverted.empty()) {
      const auto& w = m.worst_inverted.front();
      s << "  worst inversion (" << m.name << "): frame " << m.min_j_frame << ", J = " << fmt(w.j, 3) << ", "
        << m.frames_with_inversion << " frames with inverted tets; worst in region "
        << a.regions[static_cast<std::size_t>(w.region)].name << " at (" << fmt(w.rest_centroid.x() * 1e3, 1)
        << ", " << fmt(w.rest_centroid.y() * 1e3, 1) << ", " << fmt(w.rest_centroid.z() * 1e3, 1)
        << ") mm (rest)\n";
      break;
    }
  }
  s << "  tet and surface volumes agree to "
    << [&] {
         double d = 0.0;
         for (const auto& m : a.modes) {
           d = std::max(d, m.max_surface_discrepancy);
         }
         char buf[32];
         std::snprintf(buf, sizeof buf, "%.1e", d);
         return std::string(buf);
       }()
    << " (relative)\n";
  s << "  wrote " << options.out_dir.string() << "/: report.json, frames.csv";
  std::size_t vtu = 0;
  for (const auto& f : files) {
    vtu += f.size() > 4 && f.compare(f.size() - 4, 4, ".vtu") == 0 ? 1 : 0;
  }
  if (vtu > 0) {
    s << ", vtk/ (" << vtu << " .vtu, " << vtk_modes.size() << " .pvd)";
  }
  for (const auto& p : plots) {
    s << ", " << p.get<std::string>();
  }
  s << "\n";
  result.summary = s.str();
  report(progress, "done", 1.0);
  return result;
}

AuditJobResult audit(const fs::path& bundle_or_config, const AuditJobOptions& options,
                     const ProgressCallback& progress) {
  if (options.out_dir.empty()) {
    throw InputError("audit: no output folder given (--out DIR)");
  }
  std::error_code ec;
  if (fs::exists(options.out_dir, ec) && !options.replace) {
    throw IoError(options.out_dir.string() + ": exists (use --force to replace it)");
  }
  const AuditInput input = load_audit_input(bundle_or_config, progress);
  return audit(input, options, progress);
}

} // namespace artimate::pipeline
