#include "pipeline/config.h"

#include "core/error.h"
#include "core/file_io.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <utility>

namespace artimate::pipeline {

namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Reader {
  fs::path file;
  fs::path base;

  [[noreturn]] void fail(const toml::node& node, const std::string& message) const {
    const auto line = node.source().begin.line;
    if (line > 0) {
      throw FormatError::at_line(file, static_cast<std::int64_t>(line), message);
    }
    throw FormatError(file, message);
  }

  void only_keys(const toml::table& table, const std::string& where,
                 std::initializer_list<std::string_view> allowed) const {
    for (const auto& [key, value] : table) {
      if (std::find(allowed.begin(), allowed.end(), key.str()) == allowed.end()) {
        std::string list;
        for (auto a : allowed) {
          list += (list.empty() ? "" : ", ") + std::string(a);
        }
        fail(value, "unknown key '" + std::string(key.str()) + "' in " + where +
                        " (known keys: " + list + ")");
      }
    }
  }

  const toml::table* table(const toml::table& parent, std::string_view key) const {
    const toml::node* node = parent.get(key);
    if (!node) {
      return nullptr;
    }
    if (!node->is_table()) {
      fail(*node, "'" + std::string(key) + "' must be a table ([" + std::string(key) + "])");
    }
    return node->as_table();
  }

  void get(const toml::table& t, std::string_view key, std::string& out) const {
    if (const toml::node* n = t.get(key)) {
      if (!n->is_string()) {
        fail(*n, "'" + std::string(key) + "' must be a string");
      }
      out = n->as_string()->get();
    }
  }
  void get_path(const toml::table& t, std::string_view key, fs::path& out) const {
    std::string s;
    if (const toml::node* n = t.get(key)) {
      get(t, key, s);
      if (s.empty()) {
        fail(*n, "'" + std::string(key) + "' is an empty path");
      }
      out = resolve(s);
    }
  }
  fs::path resolve(const std::string& s) const {
    fs::path p(s);
    return p.is_absolute() || base.empty() ? p : (base / p).lexically_normal();
  }
  void get(const toml::table& t, std::string_view key, bool& out) const {
    if (const toml::node* n = t.get(key)) {
      if (!n->is_boolean()) {
        fail(*n, "'" + std::string(key) + "' must be true or false");
      }
      out = n->as_boolean()->get();
    }
  }
  void get(const toml::table& t, std::string_view key, double& out, double lo, double hi) const {
    if (const toml::node* n = t.get(key)) {
      if (n->is_integer()) {
        out = double(n->as_integer()->get());
      } else if (n->is_floating_point()) {
        out = n->as_floating_point()->get();
      } else {
        fail(*n, "'" + std::string(key) + "' must be a number");
      }
      if (!(out >= lo && out <= hi)) {
        std::ostringstream m;
        m << "'" << key << "' = " << out << " is out of range [" << lo << ", " << hi << "]";
        fail(*n, m.str());
      }
    }
  }
  void get(const toml::table& t, std::string_view key, int& out, int lo, int hi) const {
    if (const toml::node* n = t.get(key)) {
      if (!n->is_integer()) {
        fail(*n, "'" + std::string(key) + "' must be an integer");
      }
      const auto v = n->as_integer()->get();
      if (v < lo || v > hi) {
        fail(*n, "'" + std::string(key) + "' = " + std::to_string(v) + " is out of range [" +
                     std::to_string(lo) + ", " + std::to_string(hi) + "]");
      }
      out = static_cast<int>(v);
    }
  }
  /// A length key in millimetres stored in metres.
  void get_mm(const toml::table& t, std::string_view key, double& metres, double lo_mm,
              double hi_mm) const {
    double mm = metres * 1e3;
    get(t, key, mm, lo_mm, hi_mm);
    metres = mm * 1e-3;
  }
  void get(const toml::table& t, std::string_view key, Eigen::Vector3d& out) const {
    if (const toml::node* n = t.get(key)) {
      const toml::array* a = n->as_array();
      if (!a || a->size() != 3) {
        fail(*n, "'" + std::string(key) + "' must be an array of 3 numbers, e.g. [0, 1, 0]");
      }
      for (std::size_t i = 0; i < 3; ++i) {
        const toml::node& e = *a->get(i);
        if (e.is_integer()) {
          out[static_cast<Eigen::Index>(i)] = double(e.as_integer()->get());
        } else if (e.is_floating_point()) {
          out[static_cast<Eigen::Index>(i)] = e.as_floating_point()->get();
        } else {
          fail(e, "'" + std::string(key) + "' must contain numbers");
        }
      }
      if (!out.allFinite() || !(out.norm() > 0.0)) {
        fail(*n, "'" + std::string(key) + "' must be a finite non-zero direction");
      }
    }
  }
  /// One of `choices` (the names of an enum) → its index.
  template <class Enum>
  void get_choice(const toml::table& t, std::string_view key, Enum& out,
                  std::initializer_list<std::pair<std::string_view, Enum>> choices) const {
    if (const toml::node* n = t.get(key)) {
      std::string s;
      get(t, key, s);
      std::string list;
      for (const auto& [name, value] : choices) {
        if (name == s) {
          out = value;
          return;
        }
        list += (list.empty() ? "" : ", ") + std::string(name);
      }
      fail(*n, "'" + std::string(key) + "' = \"" + s + "\" is not one of " + list);
    }
  }
  void get(const toml::table& t, std::string_view key, std::vector<std::string>& out) const {
    if (const toml::node* n = t.get(key)) {
      const toml::array* a = n->as_array();
      if (!a) {
        fail(*n, "'" + std::string(key) + "' must be an array of strings");
      }
      out.clear();
      for (const toml::node& e : *a) {
        if (!e.is_string()) {
          fail(e, "'" + std::string(key) + "' must contain only strings");
        }
        out.push_back(e.as_string()->get());
      }
    }
  }
};


std::string relative_to(const fs::path& p, const fs::path& base) {
  if (p.empty()) {
    return {};
  }
  if (!base.empty()) {
    const fs::path rel = p.lexically_relative(base);
    if (!rel.empty() && *rel.begin() != "..") {
      return rel.generic_string();
    }
  }
  return p.generic_string();
}

std::string quoted(const std::string& s) {
  std::ostringstream out;
  out << toml::value<std::string>(s);
  return out.str();
}

std::string number(double v) {
  std::ostringstream out;
  out << toml::value<double>(v);
  return out.str();
}

std::string boolean(bool b) { return b ? "true" : "false"; }

std::string string_array(const std::vector<std::string>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) {
    s += (i ? ", " : "") + quoted(v[i]);
  }
  return s + "]";
}

void parse_model(const Reader& r, const toml::table& m, ModelConfig& c) {
  r.only_keys(m, "[model]", {"unit", "seeds", "armature", "parts"});
  if (const toml::node* n = m.get("unit")) {
    std::string u;
    r.get(m, "unit", u);
    try {
      c.unit = parse_length_unit(u);
    } catch (const InputError& e) {
      r.fail(*n, e.what());
    }
  }
  r.get_path(m, "seeds", c.seeds);
  r.get_path(m, "armature", c.armature);
  if (const toml::node* n = m.get("parts")) {
    const toml::array* parts = n->as_array();
    if (!parts) {
      r.fail(*n, "'parts' must be an array of tables ([[model.parts]])");
    }
    for (const toml::node& e : *parts) {
      const toml::table* t = e.as_table();
      if (!t) {
        r.fail(e, "each entry of 'parts' must be a table with name, file and binding");
      }
      r.only_keys(*t, "[[model.parts]]", {"name", "file", "binding"});
      PartConfig part;
      r.get(*t, "name", part.name);
      r.get_path(*t, "file", part.file);
      std::string binding = "fixed";
      r.get(*t, "binding", binding);
      try {
        part.binding = parse_part_binding(binding);
      } catch (const InputError& err) {
        r.fail(e, err.what());
      }
      if (part.name.empty() || part.file.empty()) {
        r.fail(e, "a model part needs a 'name' and a 'file'");
      }
      for (const auto& other : c.parts) {
        if (other.name == part.name) {
          r.fail(e, "model part '" + part.name + "' is listed twice");
        }
      }
      c.parts.push_back(std::move(part));
    }
  }
}

void parse_ema(const Reader& r, const toml::table& e, EmaConfig& c, IkConfig& ik) {
  r.only_keys(e, "[ema]",
              {"file", "format", "channel_names", "reference_coils", "jaw_coil", "node_coils",
               "reference_frame", "head_reference", "fit_layout", "repair", "max_gap_ms",
               "max_rms", "check_ndi_status", "valid_ndi_status", "smooth_hz", "smooth_order"});
  r.get_path(e, "file", c.file);
  if (const toml::node* n = e.get("format")) {
    std::string f;
    r.get(e, "format", f);
    if (f == "auto") {
      c.format.reset();
    } else {
      try {
        c.format = ema::parse_format(f);
      } catch (const InputError& err) {
        r.fail(*n, std::string(err.what()) + " (or \"auto\")");
      }
    }
  }
  r.get_path(e, "channel_names", c.channel_names);
  ema::PreprocessOptions& p = c.preprocess;
  r.get(e, "reference_coils", p.reference_coils);
  if (!p.reference_coils.empty() && p.reference_coils.size() < 3) {
    r.fail(*e.get("reference_coils"), "'reference_coils' needs at least 3 coils for head "
                                       "correction (or none)");
  }
  if (e.get("jaw_coil")) {
    std::string jaw;
    r.get(e, "jaw_coil", jaw);
    c.jaw_coil = jaw.empty() ? std::nullopt : std::optional<std::string>(jaw);
  }
  if (const toml::table* nc = r.table(e, "node_coils")) {
    for (const auto& [key, value] : *nc) {
      if (!value.is_string()) {
        r.fail(value, "node_coils." + std::string(key.str()) + " must be a coil name string");
      }
      c.node_coils[std::string(key.str())] = value.as_string()->get();
    }
  }
  int reference_frame = ik.targets.reference_frame;
  r.get(e, "reference_frame", reference_frame, 0, 1 << 30);
  ik.targets.reference_frame = reference_frame;
  p.head.reference_frame = reference_frame;
  r.get_choice(e, "head_reference", p.head.reference,
               {{"frame", ema::HeadReference::frame}, {"mean", ema::HeadReference::mean}});
  r.get(e, "fit_layout", ik.targets.fit_layout);
  bool repair = p.repair->interpolate;
  r.get(e, "repair", repair);
  p.repair->interpolate = repair;
  double gap_ms = p.repair->max_gap_s * 1e3;
  r.get(e, "max_gap_ms", gap_ms, 0.0, 10000.0);
  p.repair->max_gap_s = gap_ms * 1e-3;
  if (e.get("max_rms")) {
    double rms = 0.0;
    r.get(e, "max_rms", rms, 0.0, 1e9);
    p.bad_samples->max_rms = rms > 0.0 ? std::optional<double>(rms) : std::nullopt;
  }
  r.get(e, "check_ndi_status", p.bad_samples->check_ndi_status);
  r.get(e, "valid_ndi_status", p.bad_samples->valid_ndi_status, 0, 1 << 30);
  r.get(e, "smooth_hz", p.smooth_hz, 0.0, 1e6);
  r.get(e, "smooth_order", p.smooth.order, 1, 20);
}

void parse_ik(const Reader& r, const toml::table& k, IkConfig& c) {
  r.only_keys(k, "[ik]",
              {"target_smooth_hz", "reference_samples", "weight", "min_stretch", "max_stretch",
               "tolerance_mm", "max_iterations", "goal_residual_mm", "min_relative_improvement",
               "initial_damping_mm", "max_step_angle_deg", "jaw_attach_weight", "orientation_weight_mm"});
  r.get(k, "target_smooth_hz", c.targets.smooth_hz, 0.0, 1e6);
  r.get(k, "reference_samples", c.targets.reference_frames, 1, 1 << 20);
  r.get(k, "weight", c.targets.weight, 1e-12, 1e12);
  ik::SolveOptions& s = c.solve;
  r.get(k, "min_stretch", s.min_stretch, 1e-3, 1.0);
  r.get(k, "max_stretch", s.max_stretch, 1.0, 1e3);
  r.get_mm(k, "tolerance_mm", s.tolerance, 0.0, 1e3);
  r.get(k, "max_iterations", s.max_iterations, 1, 1 << 20);
  r.get_mm(k, "goal_residual_mm", s.goal_residual, 0.0, 1e3);
  r.get(k, "min_relative_improvement", s.min_relative_improvement, 0.0, 1.0);
  r.get_mm(k, "initial_damping_mm", s.initial_damping, 1e-9, 1e6);
  double step_deg = s.max_step_angle * 180.0 / kPi;
  r.get(k, "max_step_angle_deg", step_deg, 1e-3, 180.0);
  s.max_step_angle = step_deg * kPi / 180.0;
  r.get(k, "jaw_attach_weight", s.jaw_attach_weight, 0.0, 1e12);
  r.get_mm(k, "orientation_weight_mm", c.orientation_weight_m, 0.0, 1e6);
}

void parse_jaw(const Reader& r, const toml::table& j, IkConfig& c) {
  r.only_keys(j, "[jaw]", {"model", "hinge_axis"});
  r.get_choice(j, "model", c.targets.jaw_model,
               {{"translation", ik::JawModel::translation}, {"hinge", ik::JawModel::hinge}});
  r.get(j, "hinge_axis", c.targets.hinge_axis);
}

void parse_weights(const Reader& r, const toml::table& w, rig::BoneHeatOptions& b) {
  r.only_keys(w, "[weights]",
              {"heat_constant", "tie_tolerance", "use_visibility", "visibility_epsilon",
               "min_distance", "vertex_area", "prune_threshold", "max_influences"});
  r.get(w, "heat_constant", b.heat_constant, 1e-12, 1e12);
  r.get(w, "tie_tolerance", b.tie_tolerance, 0.0, 1.0);
  r.get(w, "use_visibility", b.use_visibility);
  r.get(w, "visibility_epsilon", b.visibility_epsilon, 0.0, 0.01);
  r.get(w, "min_distance", b.min_distance, 1e-12, 0.01);
  r.get_choice(w, "vertex_area", b.vertex_area,
               {{"mixed", rig::VertexArea::mixed_voronoi}, {"barycentric", rig::VertexArea::barycentric}});
  r.get(w, "prune_threshold", b.sparsify.prune_threshold, 0.0, 0.999);
  r.get(w, "max_influences", b.sparsify.max_influences, 1, rig::kMaxInfluences);
}

void parse_output(const Reader& r, const toml::table& o, OutputConfig& c, ema::PreprocessOptions& p,
                  ik::SolveOptions& solve) {
  r.only_keys(o, "[output]",
              {"dir", "frame_rate_hz", "anti_alias", "anti_alias_fraction", "anti_alias_order",
               "skinning", "volume_preserving", "volume_correction", "correction_inner_mm",
               "correction_outer_mm", "vtk", "vtk_every", "vtk_frames"});
  r.get_path(o, "dir", c.dir);
  r.get(o, "frame_rate_hz", c.frame_rate_hz, 0.0, 10000.0);
  p.resample_hz = c.frame_rate_hz;
  r.get(o, "anti_alias", p.resample.anti_alias);
  r.get(o, "anti_alias_fraction", p.resample.anti_alias_fraction, 1e-3, 1.0);
  r.get(o, "anti_alias_order", p.resample.anti_alias_order, 1, 20);
  r.get_choice(o, "skinning", c.skinning,
               {{"lbs", rig::SkinningMethod::lbs}, {"dqs", rig::SkinningMethod::dqs}});
  r.get(o, "volume_preserving", solve.preserve_volume);
  r.get(o, "volume_correction", c.volume_correction);
  r.get_mm(o, "correction_inner_mm", c.correction.inner_radius_m, 0.0, 1e3);
  r.get_mm(o, "correction_outer_mm", c.correction.outer_radius_m, 0.0, 1e3);
  if (!(c.correction.outer_radius_m > c.correction.inner_radius_m)) {
    r.fail(o, "'correction_outer_mm' must be larger than 'correction_inner_mm'");
  }
  r.get(o, "vtk", c.vtk);
  r.get(o, "vtk_every", c.vtk_every, 1, 1 << 30);
  if (const toml::node* n = o.get("vtk_frames")) {
    const toml::array* a = n->as_array();
    if (!a) {
      r.fail(*n, "'vtk_frames' must be an array of output frame numbers, e.g. [0, 100, 200]");
    }
    for (const toml::node& e : *a) {
      if (!e.is_integer() || e.as_integer()->get() < 0) {
        r.fail(e, "'vtk_frames' must contain only frame numbers >= 0");
      }
      c.vtk_frames.push_back(e.as_integer()->get());
    }
  }
}

} // namespace

std::string to_string(PartBinding binding) {
  switch (binding) {
  case PartBinding::skinned:
    return "skinned";
  case PartBinding::jaw:
    return "jaw";
  case PartBinding::fixed:
    return "fixed";
  }
  return "fixed";
}

PartBinding parse_part_binding(std::string_view s) {
  if (s == "skinned" || s == "tongue") {
    return PartBinding::skinned;
  }
  if (s == "jaw") {
    return PartBinding::jaw;
  }
  if (s == "fixed" || s == "static" || s == "head") {
    return PartBinding::fixed;
  }
  throw InputError("binding '" + std::string(s) + "' is not one of skinned, jaw, fixed");
}

ema::PreprocessOptions EmaConfig::default_preprocess() {
  ema::PreprocessOptions p;
  p.repair->interpolate = true; // short gaps are filled unless [ema].repair = false
  p.head.reference = ema::HeadReference::frame;
  p.keep_measured = true;       // validation/coils.pos: the coils as measured
  return p;
}

Config parse_config(std::string_view text, const fs::path& file) {
  Reader r{file, file.parent_path()};
  toml::table root;
  try {
    root = toml::parse(text, file.string());
  } catch (const toml::parse_error& e) {
    throw FormatError::at_line(file, static_cast<std::int64_t>(e.source().begin.line),
                               "TOML: " + std::string(e.description()));
  }
  Config c;
  c.source = file;
  r.only_keys(root, "the configuration",
              {"name", "model", "ema", "ik", "jaw", "weights", "media", "output"});
  r.get(root, "name", c.name);
  if (c.name.empty() || c.name.find('/') != std::string::npos || c.name == "." || c.name == "..") {
    throw FormatError(file, "'name' = \"" + c.name + "\" must be a plain folder name");
  }
  if (const toml::table* m = r.table(root, "model")) {
    parse_model(r, *m, c.model);
  }
  if (const toml::table* e = r.table(root, "ema")) {
    parse_ema(r, *e, c.ema, c.ik);
  }
  if (const toml::table* k = r.table(root, "ik")) {
    parse_ik(r, *k, c.ik);
  }
  if (const toml::table* j = r.table(root, "jaw")) {
    parse_jaw(r, *j, c.ik);
  }
  if (const toml::table* w = r.table(root, "weights")) {
    parse_weights(r, *w, c.model.bone_heat);
  }
  if (const toml::table* m = r.table(root, "media")) {
    r.only_keys(*m, "[media]", {"audio", "segmentation"});
    r.get_path(*m, "audio", c.media.audio);
    r.get_path(*m, "segmentation", c.media.segmentation);
  }
  if (const toml::table* o = r.table(root, "output")) {
    parse_output(r, *o, c.output, c.ema.preprocess, c.ik.solve);
  }
  if (c.ik.solve.max_stretch < c.ik.solve.min_stretch) {
    throw FormatError(file, "[ik] max_stretch < min_stretch");
  }
  return c;
}

Config read_config(const fs::path& file) { return parse_config(read_file(file), file); }

std::string to_toml(const Config& c, const fs::path& base) {
  std::ostringstream out;
  const ema::PreprocessOptions& p = c.ema.preprocess;
  const ik::TargetOptions& t = c.ik.targets;
  const ik::SolveOptions& s = c.ik.solve;
  const rig::BoneHeatOptions& w = c.model.bone_heat;
  out << "# Artimate compile configuration. Every key: docs/configuration.md.\n"
      << "# Relative paths are relative to this file's folder.\n\n"
      << "name = " << quoted(c.name) << "  # bundle folder name under [output].dir\n\n";
  out << "[model]\n";
  if (c.model.unit) {
    out << "unit = " << quoted(to_string(*c.model.unit))
        << "  # unit of the mesh and seed files: m, cm or mm\n";
  }
  // Paths left empty (a configuration still being built) are left out: the reader rejects
  // an empty path, and a missing one is reported by the compile that needs it.
  if (!c.model.seeds.empty()) {
    out << "seeds = " << quoted(relative_to(c.model.seeds, base))
        << "  # CSV name,x,y,z[,role]: coil positions on the rest model\n";
  }
  if (!c.model.armature.empty()) {
    out << "armature = " << quoted(relative_to(c.model.armature, base))
        << "  # GraphViz tree of coil nodes; each edge is a bone\n";
  }
  out << "\n";
  for (const auto& part : c.model.parts) {
    out << "[[model.parts]]\nname = " << quoted(part.name) << "\nfile = "
        << quoted(relative_to(part.file, base)) << "\nbinding = " << quoted(to_string(part.binding))
        << "  # skinned (armature), jaw (rigid with the jaw) or fixed\n\n";
  }
  out << "[ema]\n";
  if (!c.ema.file.empty()) {
    out << "file = " << quoted(relative_to(c.ema.file, base)) << "\n";
  }
  out << "format = " << quoted(c.ema.format ? ema::to_string(*c.ema.format) : "auto")
      << "  # auto, ag500, ag501, est, ndi, csv\n";
  if (!c.ema.channel_names.empty()) {
    out << "channel_names = " << quoted(relative_to(c.ema.channel_names, base))
        << "  # names file or sensor-map CSV\n";
  }
  out << "reference_coils = " << string_array(p.reference_coils)
      << "  # >= 3 coils fixed to the head, for head correction\n"
      << "head_reference = " << quoted(p.head.reference == ema::HeadReference::mean ? "mean" : "frame")
      << "  # head correction against the reference frame or the mean layout\n"
      << "jaw_coil = " << quoted(c.ema.jaw_coil.value_or(""))
      << "  # lower-incisor coil; \"\" = none (its seed: node_coils, else its name)\n"
      << "reference_frame = " << t.reference_frame
      << "  # frame whose coil layout matches the rest model\n"
      << "fit_layout = " << boolean(t.fit_layout) << "  # fit that layout to the seeds rigidly first\n"
      << "repair = " << boolean(p.repair && p.repair->interpolate) << "  # interpolate short gaps\n"
      << "max_gap_ms = " << number((p.repair ? p.repair->max_gap_s : 0.05) * 1e3)
      << "  # longest gap to interpolate\n"
      << "max_rms = " << number(p.bad_samples && p.bad_samples->max_rms ? *p.bad_samples->max_rms : 0.0)
      << "  # RMS threshold for bad samples; 0 = off\n"
      << "check_ndi_status = " << boolean(!p.bad_samples || p.bad_samples->check_ndi_status)
      << "  # NDI Wave: samples whose status is not valid_ndi_status are bad\n"
      << "valid_ndi_status = " << (p.bad_samples ? p.bad_samples->valid_ndi_status : 55)
      << "  # the NDI Wave's OK status\n"
      << "smooth_hz = " << number(p.smooth_hz) << "  # zero-phase low-pass cutoff; 0 = off\n"
      << "smooth_order = " << p.smooth.order << "  # Butterworth order of one pass\n";
  if (!c.ema.node_coils.empty()) {
    out << "\n[ema.node_coils]  # armature node (seed) = coil channel, where they differ\n";
    for (const auto& [node, coil] : c.ema.node_coils) {
      out << quoted(node) << " = " << quoted(coil) << "\n";
    }
  }
  out << "\n[ik]\n"
      << "target_smooth_hz = " << number(t.smooth_hz)
      << "  # zero-phase low-pass of the IK targets at the output rate; 0 = off\n"
      << "reference_samples = " << t.reference_frames
      << "  # valid samples from the reference frame on averaged per coil\n"
      << "weight = " << number(t.weight) << "  # weight of every target\n"
      << "min_stretch = " << number(s.min_stretch) << "  # bone stretch limits\n"
      << "max_stretch = " << number(s.max_stretch) << "\n"
      << "tolerance_mm = " << number(s.tolerance * 1e3) << "  # a target is reached within this\n"
      << "max_iterations = " << s.max_iterations << "  # linear solves per frame\n"
      << "goal_residual_mm = " << number(s.goal_residual * 1e3) << "  # stop when every target is this close\n"
      << "min_relative_improvement = " << number(s.min_relative_improvement)
      << "  # stop when a step improves less\n"
      << "initial_damping_mm = " << number(s.initial_damping * 1e3) << "  # Levenberg-Marquardt lambda at the start\n"
      << "max_step_angle_deg = " << number(s.max_step_angle * 180.0 / kPi) << "  # largest rotation step\n"
      << "jaw_attach_weight = " << number(s.jaw_attach_weight)
      << "  # weight of the implied target of attach=jaw nodes\n"
      << "orientation_weight_mm = " << number(c.ik.orientation_weight_m * 1e3)
      << "  # orientation targets from the coils' axes (mm per unit direction difference); 0 = off\n";
  out << "\n[jaw]\n"
      << "model = " << quoted(t.jaw_model == ik::JawModel::hinge ? "hinge" : "translation")
      << "  # translation (one position coil) or hinge (rotation from the coil's orientation)\n"
      << "hinge_axis = [" << number(t.hinge_axis.x()) << ", " << number(t.hinge_axis.y()) << ", "
      << number(t.hinge_axis.z()) << "]  # model frame, hinge only\n";
  out << "\n[weights]  # bone-heat automatic weights of the tongue\n"
      << "heat_constant = " << number(w.heat_constant) << "\n"
      << "tie_tolerance = " << number(w.tie_tolerance) << "  # bones this close share a vertex's heat\n"
      << "use_visibility = " << boolean(w.use_visibility) << "  # heat only from visible bones\n"
      << "visibility_epsilon = " << number(w.visibility_epsilon) << "  # x bounding-box diagonal\n"
      << "min_distance = " << number(w.min_distance) << "  # x bounding-box diagonal\n"
      << "vertex_area = " << quoted(w.vertex_area == rig::VertexArea::barycentric ? "barycentric" : "mixed")
      << "  # mass matrix: mixed (Voronoi) or barycentric\n"
      << "prune_threshold = " << number(w.sparsify.prune_threshold) << "  # smaller weights are dropped\n"
      << "max_influences = " << w.sparsify.max_influences << "  # per vertex, 1..4\n";
  out << "\n[media]\n";
  if (!c.media.audio.empty()) {
    out << "audio = " << quoted(relative_to(c.media.audio, base)) << "\n";
  }
  if (!c.media.segmentation.empty()) {
    out << "segmentation = " << quoted(relative_to(c.media.segmentation, base)) << "\n";
  }
  const OutputConfig& o = c.output;
  out << "\n[output]\n";
  if (!o.dir.empty()) {
    out << "dir = " << quoted(relative_to(o.dir, base)) << "\n";
  } else {
    out << "# dir = \"out\"  # bundles go to <dir>/<name>/; default: out/ in the current folder\n";
  }
  out << "frame_rate_hz = " << number(o.frame_rate_hz) << "  # 0 = the recording's rate\n"
      << "anti_alias = " << boolean(p.resample.anti_alias) << "  # low-pass before lowering the rate\n"
      << "anti_alias_fraction = " << number(p.resample.anti_alias_fraction) << "  # of the new Nyquist frequency\n"
      << "anti_alias_order = " << p.resample.anti_alias_order << "\n"
      << "skinning = " << quoted(rig::to_string(o.skinning))
      << "  # lbs or dqs: virtual coils, volume and VTK (exports are always lbs)\n"
      << "volume_preserving = " << boolean(s.preserve_volume)
      << "  # stretched bones thin out to keep their volume\n"
      << "volume_correction = " << boolean(o.volume_correction)
      << "  # restore the tongue's rest volume per frame (model.glb: morph targets)\n"
      << "correction_inner_mm = " << number(o.correction.inner_radius_m * 1e3)
      << "  # the correction leaves the surface still this close to a virtual coil\n"
      << "correction_outer_mm = " << number(o.correction.outer_radius_m * 1e3)
      << "  # and acts fully from this distance\n"
      << "vtk = " << boolean(o.vtk) << "  # also write vtk/ for ParaView\n"
      << "vtk_every = " << o.vtk_every << "  # vtk/: every n-th output frame\n";
  if (!o.vtk_frames.empty()) {
    out << "vtk_frames = [";
    for (std::size_t i = 0; i < o.vtk_frames.size(); ++i) {
      out << (i ? ", " : "") << o.vtk_frames[i];
    }
    out << "]  # vtk/: only these output frames\n";
  }
  return out.str();
}

} // namespace artimate::pipeline
