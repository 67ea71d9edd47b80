// `artimate mri-import` and `artimate mesh check|repair|remesh|convert|tetrahedralize|register`:
// thin wrappers over pipeline/mri_import and mesh/ — parse, call, print.
#include "apps/cli.h"
#include "apps/commands.h"

#include "core/error.h"
#include "core/file_io.h"
#include "core/units.h"
#include "compare/hausdorff.h"
#include "mesh/check.h"
#include "mesh/decimate.h"
#include "mesh/io.h"
#include "mesh/landmarks.h"
#include "mesh/measures.h"
#include "mesh/repair.h"
#include "mesh/tetrahedralize.h"
#include "pipeline/mri_import.h"
#include "rig/seeds.h"
#include "viz/vtk_series.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace artimate::cli {

namespace {

using nlohmann::json;

std::string check_unit_name(const std::string& text) {
  return parse_error_of([](const std::string& t) { parse_length_unit(t); }, text);
}

std::optional<LengthUnit> unit_or_none(const std::string& text) {
  if (text.empty()) {
    return std::nullopt;
  }
  return parse_length_unit(text);
}

/// Writes `report` to `file` ("-" = stdout) atomically.
void write_json(const json& report, const std::string& file) {
  if (file == "-") {
    std::cout << report.dump(2) << '\n';
  } else {
    write_file_atomic(file, report.dump(2) + "\n");
  }
}

mesh::ReadMeshResult load_mesh(const std::string& file, const std::string& unit) {
  mesh::ReadMeshOptions o;
  o.unit = unit_or_none(unit);
  return mesh::read_mesh(file, o);
}

std::string unit_note(const mesh::ReadMeshResult& r) {
  return to_string(r.unit_used) + (r.unit_was_inferred ? " (inferred from the bounding box)" : "");
}

void print_check(std::ostream& out, const mesh::MeshCheck& c) {
  auto yes = [](bool b) { return b ? "yes" : "no"; };
  out << "  closed              " << yes(c.is_closed) << " (" << c.num_boundary_edges
      << " boundary edges)\n";
  out << "  manifold            " << yes(c.is_manifold) << " (" << c.num_non_manifold_edges
      << " non-manifold edges, " << c.num_non_manifold_vertices << " non-manifold vertices)\n";
  out << "  oriented            " << yes(c.is_consistently_oriented) << " ("
      << c.num_inconsistent_edges << " inconsistent edges)\n";
  out << "  outward             " << yes(c.is_outward_oriented) << '\n';
  out << "  self-intersections  "
      << (c.self_intersections_checked ? (c.has_self_intersections ? "yes" : "no") : "not checked")
      << '\n';
  out << "  degenerate faces    " << c.num_degenerate_faces << '\n';
  out << "  components          " << c.num_components << '\n';
}

json check_json(const mesh::MeshCheck& c) {
  return {{"ok", c.is_ok()},
          {"closed", c.is_closed},
          {"manifold", c.is_manifold},
          {"consistently_oriented", c.is_consistently_oriented},
          {"outward_oriented", c.is_outward_oriented},
          {"self_intersections", c.has_self_intersections},
          {"self_intersections_checked", c.self_intersections_checked},
          {"boundary_edges", c.num_boundary_edges},
          {"non_manifold_edges", c.num_non_manifold_edges},
          {"non_manifold_vertices", c.num_non_manifold_vertices},
          {"inconsistent_edges", c.num_inconsistent_edges},
          {"degenerate_faces", c.num_degenerate_faces},
          {"components", c.num_components},
          {"summary", c.summary}};
}

json geometry_json(const mesh::SurfaceMesh& m) {
  const mesh::BoundingBox box = mesh::bounding_box(m);
  auto mm = [](const Eigen::Vector3d& v) {
    return json::array({m_to_mm(v[0]), m_to_mm(v[1]), m_to_mm(v[2])});
  };
  return {{"vertices", m.num_vertices()},
          {"faces", m.num_faces()},
          {"volume_mm3", mesh::signed_volume(m) * 1e9},
          {"area_mm2", mesh::surface_area(m) * 1e6},
          {"bounding_box_mm", {{"min", mm(box.min)}, {"max", mm(box.max)}, {"extent", mm(box.extent())}}}};
}

void print_geometry(std::ostream& out, const mesh::SurfaceMesh& m) {
  const mesh::BoundingBox box = mesh::bounding_box(m);
  out << "  vertices            " << m.num_vertices() << '\n';
  out << "  faces               " << m.num_faces() << '\n';
  out << "  volume              " << fixed(mesh::signed_volume(m) * 1e9, 1) << " mm^3\n";
  out << "  area                " << fixed(mesh::surface_area(m) * 1e6, 1) << " mm^2\n";
  out << "  bounding box        " << fixed(m_to_mm(box.extent()[0]), 2) << " x "
      << fixed(m_to_mm(box.extent()[1]), 2) << " x " << fixed(m_to_mm(box.extent()[2]), 2)
      << " mm\n";
}

mesh::WriteMeshOptions write_options(const std::string& unit, bool ascii) {
  mesh::WriteMeshOptions w;
  w.unit = unit.empty() ? LengthUnit::metre : parse_length_unit(unit);
  w.encoding = ascii ? mesh::MeshEncoding::ascii : mesh::MeshEncoding::binary;
  return w;
}

// ---- mri-import --------------------------------------------------------------------------

struct MriImportCommand {
  std::string input;
  std::string out;
  std::vector<int> labels;
  std::optional<double> threshold;
  int keep_components = 1;
  double smooth_passband = 0.1;
  int smooth_iterations = 20;
  std::optional<Eigen::Index> target_faces;
  std::string decimation = "openmesh";
  std::optional<double> edge_length_mm;
  std::string unit;
  std::string output_unit;
  std::string nifti_transform = "auto";
  std::string json_file;
  bool no_hausdorff = false;
  bool ascii = false;
  bool force = false;
};

int run_mri_import(const MriImportCommand& c, const Context& context) {
  pipeline::MriImportOptions o;
  o.labels = c.labels;
  o.threshold = c.threshold;
  o.extract.keep_components = c.keep_components;
  o.extract.smooth_passband = c.smooth_passband;
  o.extract.smooth_iterations = c.smooth_iterations;
  o.extract.target_faces = c.target_faces;
  o.extract.decimation.method = mesh::decimation_method_from_string(c.decimation);
  if (c.edge_length_mm) {
    o.edge_length_m = mm_to_m(*c.edge_length_mm);
  }
  o.surface_unit = unit_or_none(c.unit);
  o.compute_hausdorff = !c.no_hausdorff;
  const std::string& t = c.nifti_transform;
  o.volume.nifti_transform = t == "sform"    ? mesh::NiftiTransform::sform
                             : t == "qform"  ? mesh::NiftiTransform::qform
                             : t == "pixdim" ? mesh::NiftiTransform::pixdim
                                             : mesh::NiftiTransform::automatic;
  const bool is_volume = pipeline::is_volume_input(c.input);
  if (is_volume && c.labels.empty() == !c.threshold.has_value()) {
    throw UsageError("mri-import: a volume needs --label N (one or more) or --threshold V");
  }
  if (!is_volume && (!c.labels.empty() || c.threshold)) {
    throw UsageError("mri-import: --label and --threshold apply to volumes, not to the surface " +
                     c.input);
  }
  const mesh::WriteMeshOptions w = write_options(c.output_unit, c.ascii);
  mesh::mesh_format_from_extension(c.out); // an unwritable extension fails before the work
  // Output paths are known before the work when the part count is: one per label.
  {
    pipeline::MriImportResult shape;
    shape.parts.resize(std::max<std::size_t>(1, c.labels.size()));
    for (std::size_t i = 0; i < c.labels.size(); ++i) {
      shape.parts[i].label = c.labels[i];
    }
    for (const auto& p : pipeline::part_output_paths(c.out, shape)) {
      check_output_path(p, c.force);
    }
    if (!c.json_file.empty() && c.json_file != "-") {
      check_output_path(c.json_file, c.force);
    }
  }

  ProgressBar progress(context.globals);
  o.progress = progress.callback();
  const pipeline::MriImportResult r = pipeline::mri_import(c.input, o);
  pipeline::write_parts(r, c.out, w);
  json report = r.report;
  const auto paths = pipeline::part_output_paths(c.out, r);
  for (std::size_t i = 0; i < paths.size(); ++i) {
    report["parts"][i]["output"] = paths[i].string();
  }
  report["output_unit"] = to_string(w.unit);
  if (!c.json_file.empty()) {
    write_json(report, c.json_file);
  }
  progress.finish();
  print_warnings(context.globals, r.warnings);
  if (c.json_file != "-") {
    std::ostream& out = std::cout;
    out << c.input << " (" << report.value("kind", "") << ")\n";
    if (report.contains("volume")) {
      const json& v = report["volume"];
      out << "  voxels              " << v["dimensions"][0] << " x " << v["dimensions"][1] << " x "
          << v["dimensions"][2] << ", " << fixed(v["voxel_size_mm"][0].get<double>(), 3) << " x "
          << fixed(v["voxel_size_mm"][1].get<double>(), 3) << " x "
          << fixed(v["voxel_size_mm"][2].get<double>(), 3) << " mm\n";
      if (report.contains("volume_file")) {
        out << "  orientation         " << report["volume_file"]["orientation_source"].get<std::string>()
            << (v["direction_is_identity"].get<bool>() ? " (axis-aligned)" : " (oblique or flipped)")
            << '\n';
      }
    }
    if (report.contains("surface") && report["surface"].contains("unit")) {
      out << "  unit                " << report["surface"]["unit"].get<std::string>() << " ("
          << report["surface"]["unit_source"].get<std::string>() << ")\n";
    }
    for (std::size_t i = 0; i < r.parts.size(); ++i) {
      const json& p = report["parts"][i];
      out << r.parts[i].name << " -> " << paths[i].string() << '\n';
      if (p.contains("components")) {
        out << "  components          " << p["components"]["kept"] << " of " << p["components"]["found"]
            << " kept\n";
      }
      print_geometry(out, r.parts[i].mesh);
      out << "  genus               " << p["genus"] << '\n';
      out << "  check               " << p["check"]["summary"].get<std::string>() << '\n';
      if (p.contains("hausdorff_mm")) {
        out << "  hausdorff           " << fixed(p["hausdorff_mm"]["symmetric"].get<double>(), 3)
            << " mm (to raw " << fixed(p["hausdorff_mm"]["final_to_raw"].get<double>(), 3)
            << ", from raw " << fixed(p["hausdorff_mm"]["raw_to_final"].get<double>(), 3) << ")\n";
      }
    }
    out << "  time                " << fixed(report["total_seconds"].get<double>(), 2) << " s\n";
  }
  return kExitSuccess;
}

// ---- mesh check / repair / remesh / convert / tetrahedralize / register --------------------

struct MeshCommand {
  std::string input;
  std::string out;
  std::string unit;
  std::string output_unit;
  bool ascii = false;
  bool force = false;
  bool json = false;
  // check
  bool no_self_intersections = false;
  // repair
  bool no_fill_holes = false;
  bool no_fair = false;
  std::optional<Eigen::Index> max_hole_edges;
  // remesh
  double edge_length_mm = 0.0;
  int iterations = 5;
  bool no_sharp_edges = false;
  // tetrahedralize
  bool no_quality = false;
  double radius_edge = 2.0;
  std::optional<double> max_volume_mm3;
  // register
  std::string landmarks;
  bool scale = false;
  std::string seeds;
  std::string seeds_out;
  // decimate
  std::optional<Eigen::Index> faces;
  std::optional<double> ratio;
  std::string method = "openmesh";
  double max_normal_deviation_deg = 45.0;
  double max_aspect_ratio = 10.0;
  bool no_normal_guard = false;
  bool no_aspect_guard = false;
  bool hausdorff = false;
};

int run_check(const MeshCommand& c, const Context& context) {
  (void)context;
  const mesh::ReadMeshResult r = load_mesh(c.input, c.unit);
  mesh::CheckOptions o;
  o.check_self_intersections = !c.no_self_intersections;
  const mesh::MeshCheck check = mesh::check_mesh(r.mesh, o);
  if (c.json) {
    json j = {{"file", c.input}, {"unit", to_string(r.unit_used)},
              {"unit_inferred", r.unit_was_inferred}, {"check", check_json(check)}};
    j.update(geometry_json(r.mesh));
    std::cout << j.dump(2) << '\n';
  } else {
    std::cout << c.input << " (" << mesh::to_string(r.format) << ", " << unit_note(r) << ")\n";
    print_geometry(std::cout, r.mesh);
    print_check(std::cout, check);
  }
  if (!check.is_ok()) {
    throw CommandError(c.input + ": " + check.summary);
  }
  return kExitSuccess;
}

int run_repair(const MeshCommand& c, const Context& context) {
  const mesh::WriteMeshOptions w = write_options(c.output_unit, c.ascii);
  mesh::mesh_format_from_extension(c.out);
  check_output_path(c.out, c.force);
  const mesh::ReadMeshResult r = load_mesh(c.input, c.unit);
  mesh::RepairOptions o;
  o.fill_holes = !c.no_fill_holes;
  o.fair_holes = !c.no_fair;
  o.max_hole_edges = c.max_hole_edges;
  mesh::RepairResult rep;
  try {
    rep = mesh::repair_mesh(r.mesh, o);
  } catch (const TopologyError& e) {
    throw TopologyError(c.input + ": " + e.what());
  }
  mesh::write_mesh(rep.mesh, c.out, w);
  const mesh::RepairReport& rr = rep.report;
  print_note(context.globals,
             "repaired " + c.input + ": " + std::to_string(rr.num_merged_vertices) +
                 " vertices merged, " + std::to_string(rr.num_removed_faces) + " faces removed, " +
                 std::to_string(rr.num_holes_filled) + " of " + std::to_string(rr.num_holes) +
                 " holes filled, " + std::to_string(rr.num_self_intersecting_pairs_before) +
                 " self-intersecting pairs" + (rr.was_reoriented ? ", reoriented" : ""));
  print_note(context.globals, "wrote " + c.out + ": " + rr.check.summary);
  if (c.json) {
    json j = {{"input", c.input}, {"output", c.out}, {"check", check_json(rr.check)},
              {"merged_vertices", rr.num_merged_vertices}, {"removed_faces", rr.num_removed_faces},
              {"holes", rr.num_holes}, {"holes_filled", rr.num_holes_filled},
              {"self_intersecting_pairs", rr.num_self_intersecting_pairs_before},
              {"reoriented", rr.was_reoriented}};
    j.update(geometry_json(rep.mesh));
    std::cout << j.dump(2) << '\n';
  }
  return kExitSuccess;
}

int run_remesh(const MeshCommand& c, const Context& context) {
  const mesh::WriteMeshOptions w = write_options(c.output_unit, c.ascii);
  mesh::mesh_format_from_extension(c.out);
  check_output_path(c.out, c.force);
  const mesh::ReadMeshResult r = load_mesh(c.input, c.unit);
  mesh::RemeshOptions o;
  o.iterations = c.iterations;
  o.keep_sharp_edges = !c.no_sharp_edges;
  mesh::RemeshResult rm;
  try {
    rm = mesh::remesh_isotropic(r.mesh, mm_to_m(c.edge_length_mm), o);
  } catch (const TopologyError& e) {
    throw TopologyError(c.input + ": " + e.what());
  } catch (const InputError& e) {
    throw InputError(c.input + ": " + e.what());
  }
  mesh::write_mesh(rm.mesh, c.out, w);
  print_note(context.globals, "remeshed " + c.input + ": mean edge " +
                                  fixed(m_to_mm(rm.before.mean), 3) + " mm -> " +
                                  fixed(m_to_mm(rm.after.mean), 3) + " mm, " +
                                  std::to_string(rm.mesh.num_faces()) + " faces");
  print_note(context.globals, "wrote " + c.out + ": " + rm.check.summary);
  if (c.json) {
    json j = {{"input", c.input}, {"output", c.out}, {"check", check_json(rm.check)},
              {"target_edge_mm", c.edge_length_mm},
              {"edge_mm_before", {{"min", m_to_mm(rm.before.min)}, {"mean", m_to_mm(rm.before.mean)}, {"max", m_to_mm(rm.before.max)}}},
              {"edge_mm_after", {{"min", m_to_mm(rm.after.min)}, {"mean", m_to_mm(rm.after.mean)}, {"max", m_to_mm(rm.after.max)}}}};
    j.update(geometry_json(rm.mesh));
    std::cout << j.dump(2) << '\n';
  }
  return kExitSuccess;
}

json quality_json(const mesh::TriangleQuality& q) {
  return {{"min_angle_deg", q.min_angle_deg},       {"min_angle_p05_deg", q.min_angle_p05_deg},
          {"min_angle_median_deg", q.min_angle_median_deg}, {"aspect_median", q.aspect_median},
          {"aspect_p95", q.aspect_p95},             {"aspect_max", q.aspect_max},
          {"faces_below_20_deg", q.below_20_deg}};
}

int run_decimate(const MeshCommand& c, const Context& context) {
  if (c.faces.has_value() == c.ratio.has_value()) {
    throw UsageError("mesh decimate: give --faces N or --ratio R (exactly one)");
  }
  const mesh::WriteMeshOptions w = write_options(c.output_unit, c.ascii);
  mesh::mesh_format_from_extension(c.out);
  check_output_path(c.out, c.force);
  const mesh::ReadMeshResult r = load_mesh(c.input, c.unit);
  mesh::DecimateOptions o;
  o.method = mesh::decimation_method_from_string(c.method);
  o.target_faces = c.faces;
  o.ratio = c.ratio;
  o.max_normal_deviation_deg = c.no_normal_guard ? std::nullopt : std::optional(c.max_normal_deviation_deg);
  o.max_aspect_ratio = c.no_aspect_guard ? std::nullopt : std::optional(c.max_aspect_ratio);
  mesh::DecimateResult d;
  try {
    d = mesh::decimate(r.mesh.vertices, r.mesh.faces, o);
  } catch (const InputError& e) {
    throw InputError(c.input + ": " + e.what());
  }
  d.mesh.name = r.mesh.name;
  const mesh::MeshCheck check = mesh::check_mesh(d.mesh);
  mesh::write_mesh(d.mesh, c.out, w);
  print_warnings(context.globals, r.warnings);
  print_note(context.globals, "decimated " + c.input + " (" + mesh::to_string(o.method) + "): " +
                                  std::to_string(d.input_faces) + " -> " +
                                  std::to_string(d.mesh.num_faces()) + " faces (target " +
                                  std::to_string(d.target_faces) + ", " +
                                  mesh::to_string(d.stopped_by) + ") in " + fixed(d.seconds, 3) + " s");
  print_note(context.globals, "wrote " + c.out + ": " + check.summary);
  if (c.json) {
    json j = {{"input", c.input},
              {"output", c.out},
              {"method", mesh::to_string(o.method)},
              {"input_vertices", d.input_vertices},
              {"input_faces", d.input_faces},
              {"target_faces", d.target_faces},
              {"collapses", d.collapses},
              {"stopped_by", mesh::to_string(d.stopped_by)},
              {"seconds", d.seconds},
              {"quality_before", quality_json(mesh::triangle_quality(r.mesh.vertices, r.mesh.faces))},
              {"quality_after", quality_json(mesh::triangle_quality(d.mesh.vertices, d.mesh.faces))},
              {"check", check_json(check)}};
    if (o.method == mesh::DecimationMethod::openmesh) {
      j["guards"] = {{"max_normal_deviation_deg", o.max_normal_deviation_deg ? json(*o.max_normal_deviation_deg) : json()},
                     {"max_aspect_ratio", o.max_aspect_ratio ? json(*o.max_aspect_ratio) : json()}};
      j["blocked_collapses"] = {{"topology", d.blocked.by_topology}, {"normal", d.blocked.by_normal},
                                {"aspect", d.blocked.by_aspect}, {"legal", d.blocked.legal}};
    }
    if (c.hausdorff) {
      const compare::HausdorffDistances h = compare::hausdorff_distances(d.mesh, r.mesh);
      j["hausdorff_mm"] = {{"output_to_input", m_to_mm(h.a_to_b)}, {"input_to_output", m_to_mm(h.b_to_a)},
                           {"symmetric", m_to_mm(h.symmetric)}, {"error_bound", m_to_mm(h.error_bound)}};
    }
    j.update(geometry_json(d.mesh));
    std::cout << j.dump(2) << '\n';
  }
  return kExitSuccess;
}

int run_convert(const MeshCommand& c, const Context& context) {
  const mesh::WriteMeshOptions w = write_options(c.output_unit, c.ascii);
  mesh::mesh_format_from_extension(c.out);
  check_output_path(c.out, c.force);
  const mesh::ReadMeshResult r = load_mesh(c.input, c.unit);
  mesh::write_mesh(r.mesh, c.out, w);
  print_warnings(context.globals, r.warnings);
  print_note(context.globals, "read " + c.input + ": " + mesh::to_string(r.format) + ", " +
                                  unit_note(r) + ", " + std::to_string(r.mesh.num_vertices()) +
                                  " vertices, " + std::to_string(r.mesh.num_faces()) + " faces");
  print_note(context.globals, "wrote " + c.out + ": " +
                                  mesh::to_string(mesh::mesh_format_from_extension(c.out)) + ", " +
                                  to_string(w.unit));
  return kExitSuccess;
}

int run_tetrahedralize(const MeshCommand& c, const Context& context) {
  if (lower_extension(c.out) != "vtu") {
    throw UsageError("mesh tetrahedralize: the output must be a .vtu file, got " + c.out);
  }
  check_output_path(c.out, c.force);
  const mesh::ReadMeshResult r = load_mesh(c.input, c.unit);
  mesh::TetrahedralizeOptions o;
  o.quality = !c.no_quality;
  o.max_radius_edge_ratio = c.radius_edge;
  if (c.max_volume_mm3) {
    o.max_volume = *c.max_volume_mm3 * 1e-9;
  }
  mesh::TetMesh tets;
  try {
    tets = mesh::tetrahedralize(r.mesh, o);
  } catch (const TopologyError& e) {
    throw TopologyError(c.input + ": " + e.what());
  }
  viz::write_vtu(c.out, tets.vertices, tets.tets, {}, {});
  print_note(context.globals, "wrote " + c.out + ": " + std::to_string(tets.num_tets()) +
                                  " tetrahedra, " + std::to_string(tets.num_vertices()) +
                                  " vertices (" + std::to_string(tets.num_interior_vertices()) +
                                  " interior), metres");
  return kExitSuccess;
}

int run_register(const MeshCommand& c, const Context& context) {
  const mesh::WriteMeshOptions w = write_options(c.output_unit, c.ascii);
  mesh::mesh_format_from_extension(c.out);
  if (!c.seeds.empty() != !c.seeds_out.empty()) {
    throw UsageError("mesh register: --seeds and --seeds-out go together");
  }
  check_output_path(c.out, c.force);
  if (!c.seeds_out.empty()) {
    check_output_path(c.seeds_out, c.force);
  }
  mesh::ReadLandmarkPairsOptions lo;
  const auto pairs = mesh::read_landmark_pairs_csv(c.landmarks, lo);
  mesh::RegisterOptions ro;
  ro.allow_scale = c.scale;
  mesh::LandmarkRegistration reg;
  try {
    reg = mesh::fit_landmark_pairs(pairs, ro);
  } catch (const InputError& e) {
    throw InputError(c.landmarks + ": " + e.what());
  }
  const mesh::ReadMeshResult r = load_mesh(c.input, c.unit);
  std::vector<rig::SeedFileEntry> seeds;
  if (!c.seeds.empty()) {
    seeds = rig::read_seeds_csv(c.seeds);
  }
  const mesh::SurfaceMesh moved = mesh::transform_mesh(r.mesh, reg.transform);
  mesh::write_mesh(moved, c.out, w);
  if (!seeds.empty()) {
    // 12 significant digits: nanometres on a head-sized part, without the float noise of
    // the transform's last bits.
    auto num = [](double v) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.12g", v == 0.0 ? 0.0 : v);
      return std::string(buf);
    };
    std::ostringstream csv;
    csv << "name,x_mm,y_mm,z_mm,role\n";
    for (const auto& s : seeds) {
      const Eigen::Vector3d p = reg.transform.apply(s.seed.position);
      csv << s.seed.name << ',' << num(m_to_mm(p[0])) << ',' << num(m_to_mm(p[1])) << ','
          << num(m_to_mm(p[2])) << ',' << s.role << '\n';
    }
    write_file_atomic(c.seeds_out, csv.str());
  }
  const RigidTransform& t = reg.transform;
  json j;
  j["input"] = c.input;
  j["output"] = c.out;
  j["landmarks"] = c.landmarks;
  j["similarity"] = c.scale;
  j["scale"] = t.scale;
  j["translation_mm"] = {m_to_mm(t.translation[0]), m_to_mm(t.translation[1]), m_to_mm(t.translation[2])};
  j["rotation"] = json::array();
  for (int row = 0; row < 3; ++row) {
    j["rotation"].push_back({t.rotation(row, 0), t.rotation(row, 1), t.rotation(row, 2)});
  }
  j["rms_mm"] = m_to_mm(reg.rms);
  j["max_mm"] = m_to_mm(reg.max);
  j["residuals_mm"] = json::object();
  for (std::size_t i = 0; i < reg.names.size(); ++i) {
    j["residuals_mm"][reg.names[i]] = m_to_mm(reg.residuals[i]);
  }
  if (c.json) {
    std::cout << j.dump(2) << '\n';
  } else {
    std::cout << (c.scale ? "similarity" : "rigid") << " fit of " << pairs.size()
              << " landmarks from " << c.landmarks << '\n';
    std::cout << "  scale               " << fixed(t.scale, 6) << '\n';
    std::cout << "  translation         " << fixed(m_to_mm(t.translation[0]), 3) << ' '
              << fixed(m_to_mm(t.translation[1]), 3) << ' ' << fixed(m_to_mm(t.translation[2]), 3)
              << " mm\n";
    std::cout << "  residual rms        " << fixed(m_to_mm(reg.rms), 3) << " mm, max "
              << fixed(m_to_mm(reg.max), 3) << " mm\n";
    for (std::size_t i = 0; i < reg.names.size(); ++i) {
      std::cout << "    " << reg.names[i] << "  " << fixed(m_to_mm(reg.residuals[i]), 3) << " mm\n";
    }
  }
  print_note(context.globals, "wrote " + c.out + (c.seeds_out.empty() ? "" : " and " + c.seeds_out));
  return kExitSuccess;
}

void add_io_options(CLI::App* cmd, MeshCommand& o, bool writes) {
  cmd->add_option("--unit", o.unit, "Unit of the input's coordinates: mm, cm or m (default: inferred "
                                    "from the bounding box)")
      ->check(CLI::Validator(check_unit_name, "UNIT", "unit"));
  if (writes) {
    cmd->add_option("--output-unit", o.output_unit, "Unit of the written coordinates (default m)")
        ->check(CLI::Validator(check_unit_name, "UNIT", "unit"));
    cmd->add_flag("--ascii", o.ascii, "ASCII PLY/STL/VTP/VTK output (default binary)");
    cmd->add_flag("--force", o.force, "Overwrite outputs that exist");
  }
}

} // namespace

void register_mesh_commands(CLI::App& app, Context& context) {
  // mri-import
  {
    auto c = std::make_shared<MriImportCommand>();
    CLI::App* cmd = app.add_subcommand(
        "mri-import", "Static model from an MRI volume (NIfTI, MetaImage, NRRD, .vti, DICOM folder) "
                      "or an MRI-derived surface: closed, outward, self-intersection free, remeshed");
    cmd->add_option("INPUT", c->input, "Volume file, DICOM folder, or surface (.stl .obj .ply .off .vtp .vtk)")
        ->required();
    cmd->add_option("-o,--output", c->out, "Mesh to write (.obj .ply .stl .off .vtp .vtk); several "
                                           "labels write <stem>_label<N><ext>")
        ->required();
    auto* label = cmd->add_option("--label", c->labels, "Label value to extract (repeat for several parts)");
    auto* threshold = cmd->add_option("--threshold", c->threshold,
                                      "Intensity iso-value (volume value units)");
    label->excludes(threshold);
    cmd->add_option("--keep-components", c->keep_components,
                    "Keep the K largest connected components (0 keeps all)")
        ->check(CLI::Range(0, 1000000))
        ->capture_default_str();
    cmd->add_option("--smooth-passband", c->smooth_passband,
                    "Windowed-sinc pass band in (0, 2]; lower is smoother")
        ->check(CLI::Range(1e-6, 2.0))
        ->capture_default_str();
    cmd->add_option("--smooth-iterations", c->smooth_iterations,
                    "Windowed-sinc iterations (0: no smoothing)")
        ->check(CLI::Range(0, 1000))
        ->capture_default_str();
    cmd->add_option("--target-faces", c->target_faces, "Decimate the isosurface to about N faces")
        ->check(CLI::Range(Eigen::Index(4), Eigen::Index(1) << 40));
    cmd->add_option("--decimation", c->decimation,
                    "Decimater for --target-faces: openmesh (guarded half-edge collapses) or vtk")
        ->check(CLI::IsMember({"openmesh", "vtk"}))
        ->capture_default_str();
    cmd->add_option("--edge-length", c->edge_length_mm, "Isotropic remeshing target edge length, mm")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--unit", c->unit, "Unit of a surface input: mm, cm or m (default: inferred)")
        ->check(CLI::Validator(check_unit_name, "UNIT", "unit"));
    cmd->add_option("--output-unit", c->output_unit, "Unit of the written coordinates (default m)")
        ->check(CLI::Validator(check_unit_name, "UNIT", "unit"));
    cmd->add_option("--nifti-transform", c->nifti_transform,
                    "NIfTI voxel-to-world: auto (sform, else qform), sform, qform, pixdim")
        ->check(CLI::IsMember({"auto", "sform", "qform", "pixdim"}))
        ->capture_default_str();
    cmd->add_option("--json", c->json_file, "Write the report as JSON to this file ('-': stdout)");
    cmd->add_flag("--no-hausdorff", c->no_hausdorff, "Skip the Hausdorff distances to the raw isosurface");
    cmd->add_flag("--ascii", c->ascii, "ASCII PLY/STL/VTP/VTK output (default binary)");
    cmd->add_flag("--force", c->force, "Overwrite outputs that exist");
    cmd->callback([c, &context] {
      context.set_action([c, &context] { return run_mri_import(*c, context); });
    });
  }

  CLI::App* group = app.add_subcommand("mesh", "Surface meshes: check, repair, remesh, decimate, "
                                               "convert, tetrahedralize, register");
  group->require_subcommand(1);
  auto add = [&](const char* name, const char* help, bool writes,
                 int (*run)(const MeshCommand&, const Context&)) {
    auto o = std::make_shared<MeshCommand>();
    CLI::App* cmd = group->add_subcommand(name, help);
    cmd->add_option("INPUT", o->input, "Mesh file (.obj .ply .stl .off .vtp .vtk)")->required();
    add_io_options(cmd, *o, writes);
    cmd->callback([o, &context, run] {
      context.set_action([o, &context, run] { return run(*o, context); });
    });
    return std::make_pair(cmd, o);
  };

  {
    auto [cmd, o] = add("check", "Closed, manifold, outward, self-intersections, degenerate faces "
                                 "(exit 1 if any check fails)", false, run_check);
    cmd->add_flag("--json", o->json, "Print one JSON object");
    cmd->add_flag("--no-self-intersections", o->no_self_intersections, "Skip the self-intersection test");
  }
  {
    auto [cmd, o] = add("repair", "Weld, orient outward, fill and fair holes, remove "
                                  "self-intersections, then check", true, run_repair);
    cmd->add_option("-o,--output", o->out, "Mesh to write")->required();
    cmd->add_flag("--no-fill-holes", o->no_fill_holes, "Leave holes open");
    cmd->add_flag("--no-fair", o->no_fair, "Fill holes without fairing");
    cmd->add_option("--max-hole-edges", o->max_hole_edges, "Leave holes with more edges open")
        ->check(CLI::Range(Eigen::Index(3), Eigen::Index(1) << 40));
    cmd->add_flag("--json", o->json, "Print a JSON report on stdout");
  }
  {
    auto [cmd, o] = add("remesh", "Isotropic remeshing to an edge length (CGAL)", true, run_remesh);
    cmd->add_option("-o,--output", o->out, "Mesh to write")->required();
    cmd->add_option("--edge-length", o->edge_length_mm, "Target edge length, mm")
        ->required()
        ->check(CLI::PositiveNumber);
    cmd->add_option("--iterations", o->iterations, "Remeshing rounds")
        ->check(CLI::Range(1, 100))
        ->capture_default_str();
    cmd->add_flag("--no-sharp-edges", o->no_sharp_edges,
                  "Let creases (dihedral angle over 30 degrees) be smoothed away");
    cmd->add_flag("--json", o->json, "Print a JSON report on stdout");
  }
  {
    auto [cmd, o] = add("decimate", "Quadric decimation to a face count (OpenMesh with normal-flip "
                                    "and aspect-ratio guards, or VTK)", true, run_decimate);
    cmd->add_option("-o,--output", o->out, "Mesh to write")->required();
    auto* faces = cmd->add_option("--faces", o->faces, "Target face count")
                      ->check(CLI::Range(Eigen::Index(1), Eigen::Index(1) << 40));
    auto* ratio = cmd->add_option("--ratio", o->ratio, "Target as a fraction of the input's faces, (0, 1]")
                      ->check(CLI::Range(1e-9, 1.0));
    faces->excludes(ratio);
    cmd->add_option("--method", o->method, "openmesh or vtk")
        ->check(CLI::IsMember({"openmesh", "vtk"}))
        ->capture_default_str();
    cmd->add_option("--max-normal-deviation", o->max_normal_deviation_deg,
                    "OpenMesh: largest turn of a face normal per collapse, degrees, (0, 180)")
        ->check(CLI::Range(1e-6, 179.999))
        ->capture_default_str();
    cmd->add_option("--max-aspect-ratio", o->max_aspect_ratio,
                    "OpenMesh: worst triangle allowed (longest edge / its height), > 1.1547")
        ->check(CLI::Range(1.1548, 1e6))
        ->capture_default_str();
    cmd->add_flag("--no-normal-guard", o->no_normal_guard, "OpenMesh: no normal-flip guard");
    cmd->add_flag("--no-aspect-guard", o->no_aspect_guard, "OpenMesh: no aspect-ratio guard");
    cmd->add_flag("--hausdorff", o->hausdorff, "With --json: Hausdorff distances to the input (CGAL)");
    cmd->add_flag("--json", o->json, "Print a JSON report on stdout");
  }
  {
    auto [cmd, o] = add("convert", "Change format (by extension) and unit", true, run_convert);
    cmd->add_option("OUTPUT", o->out, "Mesh to write")->required();
  }
  {
    auto [cmd, o] = add("tetrahedralize", "TetGen volume mesh of a closed surface, written as .vtu "
                                          "(metres)", true, run_tetrahedralize);
    cmd->add_option("-o,--output", o->out, ".vtu file to write")->required();
    cmd->add_flag("--no-quality", o->no_quality, "No quality refinement (surface vertices only)");
    cmd->add_option("--radius-edge", o->radius_edge, "Largest radius-edge ratio (quality)")
        ->check(CLI::Range(1.0, 100.0))
        ->capture_default_str();
    cmd->add_option("--max-volume", o->max_volume_mm3, "Largest tetrahedron volume, mm^3")
        ->check(CLI::PositiveNumber);
  }
  {
    auto [cmd, o] = add("register", "Rigid or similarity fit from landmark pairs; writes the moved "
                                    "mesh (and seeds)", true, run_register);
    cmd->add_option("-o,--output", o->out, "Moved mesh to write")->required();
    cmd->add_option("--landmarks", o->landmarks,
                    "Landmark pairs CSV: name,source_x,source_y,source_z,target_x,target_y,target_z "
                    "(mm unless the header says _m/_cm)")
        ->required();
    cmd->add_flag("--scale", o->scale, "Fit a similarity transform (uniform scale)");
    cmd->add_option("--seeds", o->seeds, "Seeds CSV (name,x,y,z[,role]) to move with the mesh");
    cmd->add_option("--seeds-out", o->seeds_out, "Where to write the moved seeds (CSV, mm)");
    cmd->add_flag("--json", o->json, "Print the fit as JSON on stdout");
  }
}

} // namespace artimate::cli
