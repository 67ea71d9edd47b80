// The mri-import job (see pipeline/mri_import.h).
#include "pipeline/mri_import.h"

#include "compare/hausdorff.h"
#include "core/error.h"
#include "mesh/check.h"
#include "mesh/measures.h"
#include "mesh/repair.h"
#include "mesh/weld.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <utility>

namespace artimate::pipeline {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

std::string format_g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

json vec_mm(const Eigen::Vector3d& v) {
  return json::array({m_to_mm(v[0]), m_to_mm(v[1]), m_to_mm(v[2])});
}

/// Runs `f` and rethrows the project's errors with `prefix` in front, so that every message
/// names the input file (the library's own messages name the part or the volume).
template <class F>
auto with_context(const std::string& prefix, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const TopologyError& e) {
    throw TopologyError(prefix + e.what());
  } catch (const SolverError& e) {
    throw SolverError(prefix + e.what());
  } catch (const InputError& e) {
    throw InputError(prefix + e.what());
  }
}

json check_json(const mesh::MeshCheck& c) {
  return {{"ok", c.is_ok()},
          {"closed", c.is_closed},
          {"manifold", c.is_manifold},
          {"outward_oriented", c.is_outward_oriented},
          {"self_intersections", c.has_self_intersections},
          {"degenerate_faces", c.num_degenerate_faces},
          {"boundary_edges", c.num_boundary_edges},
          {"components", c.num_components},
          {"summary", c.summary}};
}

void check_options(const MriImportOptions& o) {
  if (o.edge_length_m && !(std::isfinite(*o.edge_length_m) && *o.edge_length_m > 0)) {
    throw InputError("edge length must be finite and positive, got " +
                     format_g(m_to_mm(*o.edge_length_m)) + " mm");
  }
  if (o.threshold && !std::isfinite(*o.threshold)) {
    throw InputError("threshold must be finite");
  }
}

class Timer {
public:
  explicit Timer(MriImportResult& result) : result_(result) {}
  void add(const std::string& stage, double seconds) { result_.timings.push_back({stage, seconds}); }
  template <class F>
  auto time(const std::string& stage, F&& f) -> decltype(f()) {
    const auto t0 = Clock::now();
    if constexpr (std::is_void_v<decltype(f())>) {
      f();
      add(stage, std::chrono::duration<double>(Clock::now() - t0).count());
    } else {
      auto r = f();
      add(stage, std::chrono::duration<double>(Clock::now() - t0).count());
      return r;
    }
  }

private:
  MriImportResult& result_;
};

/// Repair, remeshing, check and report of one part; `raw` is what Hausdorff compares to.
MriImportPart finish_part(std::string name, mesh::SurfaceMesh surface, const mesh::SurfaceMesh& raw,
                          const MriImportOptions& o, Timer& timer, json part_report,
                          double progress_from, double progress_to) {
  MriImportPart part;
  part.name = name;
  surface.name = name;
  const std::string prefix = name + ": ";
  auto progress = [&](const char* stage, double f) {
    report(o.progress, stage, progress_from + f * (progress_to - progress_from));
  };

  progress("repairing", 0.0);
  mesh::RepairOptions ro;
  const mesh::RepairResult repaired =
      timer.time(name + ": repair", [&] { return mesh::repair_mesh(surface, ro); });
  const mesh::RepairReport& rr = repaired.report;
  part_report["repair"] = {{"merged_vertices", rr.num_merged_vertices},
                           {"removed_faces", rr.num_removed_faces},
                           {"holes", rr.num_holes},
                           {"holes_filled", rr.num_holes_filled},
                           {"hole_faces_added", rr.num_hole_faces_added},
                           {"self_intersecting_pairs", rr.num_self_intersecting_pairs_before},
                           {"self_intersections_removed", rr.self_intersections_removed},
                           {"reoriented", rr.was_reoriented}};
  mesh::SurfaceMesh result = repaired.mesh;
  mesh::MeshCheck check = rr.check;

  if (o.edge_length_m) {
    progress("remeshing", 0.3);
    const mesh::RemeshResult rm = timer.time(name + ": remesh", [&] {
      return mesh::remesh_isotropic(result, *o.edge_length_m);
    });
    part_report["remesh"] = {{"target_edge_mm", m_to_mm(*o.edge_length_m)},
                             {"edge_mm_before", {{"min", m_to_mm(rm.before.min)},
                                                 {"mean", m_to_mm(rm.before.mean)},
                                                 {"max", m_to_mm(rm.before.max)}}},
                             {"edge_mm_after", {{"min", m_to_mm(rm.after.min)},
                                                {"mean", m_to_mm(rm.after.mean)},
                                                {"max", m_to_mm(rm.after.max)}}}};
    result = rm.mesh;
    check = rm.check;
  }
  progress("checking", 0.7);
  // The repair and the remeshing already checked their results and throw on failure; this
  // is the final word recorded in the report.
  timer.time(name + ": check", [&] { check = mesh::check_mesh(result); });
  if (!check.is_ok()) {
    throw TopologyError(prefix + "the final model fails the check: " + check.summary);
  }
  part_report["check"] = check_json(check);
  part_report["vertices"] = result.num_vertices();
  part_report["faces"] = result.num_faces();
  part_report["volume_mm3"] = mesh::signed_volume(result) * 1e9;
  part_report["area_mm2"] = mesh::surface_area(result) * 1e6;
  part_report["genus"] = mesh::genus(result);
  const mesh::BoundingBox box = mesh::bounding_box(result);
  part_report["bounding_box_mm"] = {
      {"min", vec_mm(box.min)}, {"max", vec_mm(box.max)}, {"extent", vec_mm(box.extent())}};
  const mesh::EdgeLengthStats edges = mesh::edge_length_stats(result);
  part_report["edge_mm"] = {
      {"min", m_to_mm(edges.min)}, {"mean", m_to_mm(edges.mean)}, {"max", m_to_mm(edges.max)}};

  if (o.compute_hausdorff) {
    progress("hausdorff", 0.8);
    const compare::HausdorffDistances h = timer.time(
        name + ": hausdorff", [&] { return compare::hausdorff_distances(result, raw); });
    part_report["hausdorff_mm"] = {{"final_to_raw", m_to_mm(h.a_to_b)},
                                   {"raw_to_final", m_to_mm(h.b_to_a)},
                                   {"symmetric", m_to_mm(h.symmetric)},
                                   {"error_bound", m_to_mm(h.error_bound)}};
  }
  part.mesh = std::move(result);
  part.report = std::move(part_report);
  progress("done", 1.0);
  return part;
}

void finish_report(MriImportResult& r) {
  json parts = json::array();
  for (const MriImportPart& p : r.parts) {
    parts.push_back(p.report);
  }
  r.report["parts"] = parts;
  json t = json::array();
  double total = 0.0;
  for (const StageTime& s : r.timings) {
    t.push_back({{"stage", s.stage}, {"seconds", s.seconds}});
    total += s.seconds;
  }
  r.report["timings"] = t;
  r.report["total_seconds"] = total;
  r.report["warnings"] = r.warnings;
}

MriImportResult import_volume(const mesh::Volume& volume, const MriImportOptions& o,
                              MriImportResult result) {
  check_options(o);
  if (o.labels.empty() == !o.threshold.has_value()) {
    throw InputError(volume.name + ": give label values or a threshold (exactly one of them) "
                                   "to extract a surface from a volume");
  }
  mesh::require_valid_volume(volume);
  json& rep = result.report;
  rep["kind"] = "volume";
  rep["volume"]["name"] = volume.name;
  rep["volume"]["dimensions"] = {volume.dimensions[0], volume.dimensions[1], volume.dimensions[2]};
  rep["volume"]["voxel_size_mm"] = vec_mm(volume.spacing);
  rep["volume"]["origin_mm"] = vec_mm(volume.origin);
  json dir = json::array();
  for (int r = 0; r < 3; ++r) {
    dir.push_back({volume.direction(r, 0), volume.direction(r, 1), volume.direction(r, 2)});
  }
  rep["volume"]["direction"] = dir;
  rep["volume"]["direction_is_identity"] = volume.direction.isIdentity(1e-12);

  Timer timer(result);
  std::vector<std::pair<std::string, std::optional<int>>> specs;
  for (int label : o.labels) {
    specs.emplace_back("label " + std::to_string(label), label);
  }
  if (o.threshold) {
    specs.emplace_back("threshold " + format_g(*o.threshold), std::nullopt);
  }
  // Extract every part first: an absent label fails before any slow repair runs.
  std::vector<mesh::ExtractedSurface> extracted;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    report(o.progress, "extracting " + specs[i].first, double(i) / double(specs.size()) * 0.2);
    const auto& [name, label] = specs[i];
    mesh::ExtractedSurface s = label ? mesh::extract_label_surface(volume, *label, o.extract)
                                     : mesh::extract_threshold_surface(volume, *o.threshold, o.extract);
    timer.add(name + ": isosurface", s.seconds_isosurface);
    timer.add(name + ": components", s.seconds_components);
    if (o.extract.smooth_iterations > 0) {
      timer.add(name + ": smoothing", s.seconds_smoothing);
    }
    if (o.extract.target_faces) {
      timer.add(name + ": decimation", s.seconds_decimation);
    }
    extracted.push_back(std::move(s));
  }
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const auto& [name, label] = specs[i];
    const mesh::ExtractedSurface& s = extracted[i];
    json pr;
    pr["name"] = name;
    if (label) {
      pr["label"] = *label;
    } else {
      pr["threshold"] = *o.threshold;
    }
    pr["voxels_inside"] = s.num_voxels_inside;
    pr["raw_faces"] = s.num_raw_faces;
    pr["components"] = {{"found", s.num_components}, {"kept", s.num_components_kept}};
    pr["faces_after_smoothing_and_decimation"] = s.mesh.num_faces();
    if (s.decimation_stop) {
      pr["decimation"] = {{"method", mesh::to_string(o.extract.decimation.method)},
                          {"target_faces", *o.extract.target_faces},
                          {"stopped_by", mesh::to_string(*s.decimation_stop)}};
    }
    const double from = 0.2 + 0.8 * double(i) / double(specs.size());
    const double to = 0.2 + 0.8 * double(i + 1) / double(specs.size());
    MriImportPart part = with_context(volume.name + ": ", [&] {
      return finish_part(name, s.mesh, s.raw, o, timer, pr, from, to);
    });
    part.label = label;
    result.parts.push_back(std::move(part));
  }
  finish_report(result);
  return result;
}

MriImportResult import_surface(const mesh::SurfaceMesh& surface, const MriImportOptions& o,
                               MriImportResult result, const std::string& where) {
  check_options(o);
  if (!o.labels.empty() || o.threshold) {
    throw InputError(where + ": --label and --threshold apply to volumes, not to a surface");
  }
  result.report["kind"] = "surface";
  Timer timer(result);
  const mesh::WeldResult welded = timer.time(surface.name + ": weld", [&] {
    return with_context(where + ": ", [&] { return mesh::weld(surface); });
  });
  result.report["surface"]["welded_vertices"] = welded.num_merged_vertices;
  result.report["surface"]["collapsed_faces"] = welded.num_removed_faces;
  json pr;
  pr["name"] = surface.name;
  pr["input_vertices"] = surface.num_vertices();
  pr["input_faces"] = surface.num_faces();
  MriImportPart part = with_context(where + ": ", [&] {
    return finish_part(surface.name.empty() ? "surface" : surface.name, welded.mesh, surface, o,
                       timer, pr, 0.1, 1.0);
  });
  result.parts.push_back(std::move(part));
  finish_report(result);
  return result;
}

} // namespace

bool is_volume_input(const std::filesystem::path& input) { return mesh::is_volume_path(input); }

MriImportResult mri_import_volume(const mesh::Volume& volume, const MriImportOptions& options) {
  return import_volume(volume, options, MriImportResult{});
}

MriImportResult mri_import_surface(const mesh::SurfaceMesh& surface, const MriImportOptions& options) {
  return import_surface(surface, options, MriImportResult{}, surface.name);
}

MriImportResult mri_import(const std::filesystem::path& input, const MriImportOptions& options) {
  check_options(options);
  MriImportResult result;
  result.report["input"] = input.string();
  if (is_volume_input(input)) {
    if (options.labels.empty() == !options.threshold.has_value()) {
      throw InputError(input.string() + ": a volume needs --label N (one or more) or "
                                        "--threshold V, exactly one of them");
    }
    report(options.progress, "reading volume", 0.0);
    const auto t0 = Clock::now();
    mesh::ReadVolumeResult vr = mesh::read_volume(input, options.volume);
    result.timings.push_back({"read", std::chrono::duration<double>(Clock::now() - t0).count()});
    vr.volume.name = input.string();
    result.warnings = vr.warnings;
    result.report["volume_file"] = {{"format", mesh::to_string(vr.format)},
                                    {"orientation_source", vr.orientation_source},
                                    {"qfac", vr.qfac},
                                    {"scalar_type", vr.scalar_type},
                                    {"components", vr.num_components}};
    return import_volume(vr.volume, options, std::move(result));
  }
  if (!options.labels.empty() || options.threshold) {
    // Checked before reading, so that a misspelt volume extension is not read as a surface.
    throw InputError(input.string() + ": --label and --threshold apply to volumes (.nii, "
                                      ".nii.gz, .mha, .mhd, .nrrd, .vti, DICOM folder), not to "
                                      "a surface");
  }
  report(options.progress, "reading surface", 0.0);
  mesh::ReadMeshOptions ro;
  ro.unit = options.surface_unit;
  ro.weld = false; // welded below, and counted in the report
  const auto t0 = Clock::now();
  mesh::ReadMeshResult mr = mesh::read_mesh(input, ro);
  result.timings.push_back({"read", std::chrono::duration<double>(Clock::now() - t0).count()});
  result.warnings = mr.warnings;
  result.report["surface"] = {{"format", mesh::to_string(mr.format)},
                              {"unit", to_string(mr.unit_used)},
                              {"unit_source", mr.unit_was_inferred ? "bounding box" : "given"},
                              {"vertices", mr.mesh.num_vertices()},
                              {"faces", mr.mesh.num_faces()}};
  MriImportResult out = import_surface(mr.mesh, options, std::move(result), input.string());
  return out;
}

std::vector<std::filesystem::path> part_output_paths(const std::filesystem::path& out,
                                                     const MriImportResult& result) {
  if (result.parts.size() <= 1) {
    return {out};
  }
  std::vector<std::filesystem::path> paths;
  const std::string stem = out.stem().string();
  const std::string ext = out.extension().string();
  for (std::size_t i = 0; i < result.parts.size(); ++i) {
    const MriImportPart& p = result.parts[i];
    const std::string suffix = p.label ? "_label" + std::to_string(*p.label) : "_" + std::to_string(i);
    paths.push_back(out.parent_path() / (stem + suffix + ext));
  }
  return paths;
}

void write_parts(const MriImportResult& result, const std::filesystem::path& out,
                 const mesh::WriteMeshOptions& options) {
  const auto paths = part_output_paths(out, result);
  for (std::size_t i = 0; i < result.parts.size(); ++i) {
    mesh::write_mesh(result.parts[i].mesh, paths[i], options);
  }
}

} // namespace artimate::pipeline
