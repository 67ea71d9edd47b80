#include "pipeline/config.h"

#include "core/error.h"
#include "core/file_io.h"

#include <toml++/toml.h>

#include <algorithm>
#include <set>
#include <sstream>

namespace artimate::pipeline {

namespace fs = std::filesystem;

namespace {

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

PartBinding parse_binding(const Reader& r, const toml::node& node, const std::string& s) {
  if (s == "skinned" || s == "tongue") {
    return PartBinding::skinned;
  }
  if (s == "jaw") {
    return PartBinding::jaw;
  }
  if (s == "fixed" || s == "static" || s == "head") {
    return PartBinding::fixed;
  }
  r.fail(node, "binding '" + s + "' is not one of skinned, jaw, fixed");
}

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
  r.only_keys(root, "the configuration", {"name", "model", "ema", "ik", "media", "output"});
  r.get(root, "name", c.name);
  if (c.name.empty() || c.name.find('/') != std::string::npos || c.name == "." || c.name == "..") {
    throw FormatError(file, "'name' = \"" + c.name + "\" must be a plain folder name");
  }

  if (const toml::table* m = r.table(root, "model")) {
    r.only_keys(*m, "[model]", {"unit", "seeds", "armature", "parts"});
    if (const toml::node* n = m->get("unit")) {
      std::string u;
      r.get(*m, "unit", u);
      try {
        c.model_unit = parse_length_unit(u);
      } catch (const InputError& e) {
        r.fail(*n, e.what());
      }
    }
    r.get_path(*m, "seeds", c.seeds);
    r.get_path(*m, "armature", c.armature);
    if (const toml::node* n = m->get("parts")) {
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
        part.binding = parse_binding(r, e, binding);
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

  if (const toml::table* e = r.table(root, "ema")) {
    r.only_keys(*e, "[ema]",
                {"file", "format", "channel_names", "reference_coils", "jaw_coil", "node_coils",
                 "reference_frame", "fit_layout", "repair", "max_gap_ms", "max_rms",
                 "smooth_hz"});
    r.get_path(*e, "file", c.ema_file);
    r.get(*e, "format", c.ema_format);
    r.get_path(*e, "channel_names", c.channel_names);
    r.get(*e, "reference_coils", c.reference_coils);
    if (!c.reference_coils.empty() && c.reference_coils.size() < 3) {
      r.fail(*e->get("reference_coils"), "'reference_coils' needs at least 3 coils for head "
                                         "correction (or none)");
    }
    r.get(*e, "jaw_coil", c.jaw_coil);
    if (const toml::table* nc = r.table(*e, "node_coils")) {
      for (const auto& [key, value] : *nc) {
        if (!value.is_string()) {
          r.fail(value, "node_coils." + std::string(key.str()) + " must be a coil name string");
        }
        c.node_coils[std::string(key.str())] = value.as_string()->get();
      }
    }
    r.get(*e, "reference_frame", c.reference_frame, 0, 1 << 30);
    r.get(*e, "fit_layout", c.fit_layout);
    r.get(*e, "repair", c.repair);
    double gap_ms = c.max_gap_s * 1e3;
    r.get(*e, "max_gap_ms", gap_ms, 0.0, 10000.0);
    c.max_gap_s = gap_ms * 1e-3;
    r.get(*e, "max_rms", c.max_rms, 0.0, 1e9);
    r.get(*e, "smooth_hz", c.smooth_hz, 0.0, 1e6);
  }

  if (const toml::table* k = r.table(root, "ik")) {
    r.only_keys(*k, "[ik]", {"target_smooth_hz"});
    r.get(*k, "target_smooth_hz", c.target_smooth_hz, 0.0, 1e6);
  }

  if (const toml::table* m = r.table(root, "media")) {
    r.only_keys(*m, "[media]", {"audio", "segmentation"});
    r.get_path(*m, "audio", c.audio);
    r.get_path(*m, "segmentation", c.segmentation);
  }

  if (const toml::table* o = r.table(root, "output")) {
    r.only_keys(*o, "[output]", {"dir", "frame_rate_hz", "skinning", "volume_preserving",
                                 "volume_correction", "vtk", "vtk_every", "vtk_frames"});
    r.get_path(*o, "dir", c.out_dir);
    r.get(*o, "frame_rate_hz", c.frame_rate_hz, 0.0, 10000.0);
    r.get(*o, "skinning", c.skinning);
    if (c.skinning != "lbs" && c.skinning != "dqs") {
      r.fail(*o->get("skinning"), "'skinning' = \"" + c.skinning + "\" must be \"lbs\" or \"dqs\"");
    }
    r.get(*o, "volume_preserving", c.volume_preserving);
    r.get(*o, "volume_correction", c.volume_correction);
    r.get(*o, "vtk", c.vtk);
    r.get(*o, "vtk_every", c.vtk_every, 1, 1 << 30);
    if (const toml::node* n = o->get("vtk_frames")) {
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
  return c;
}

Config read_config(const fs::path& file) { return parse_config(read_file(file), file); }

std::string to_toml(const Config& c, const fs::path& base) {
  std::ostringstream out;
  out << "# Artimate compile configuration. Every key: docs/configuration.md.\n"
      << "# Relative paths are relative to this file's folder.\n\n"
      << "name = " << quoted(c.name) << "  # bundle folder name under [output].dir\n\n";
  out << "[model]\n";
  if (c.model_unit) {
    out << "unit = " << quoted(to_string(*c.model_unit))
        << "  # unit of the mesh and seed files: m, cm or mm\n";
  }
  out << "seeds = " << quoted(relative_to(c.seeds, base))
      << "  # CSV name,x,y,z[,role]: coil positions on the rest model\n"
      << "armature = " << quoted(relative_to(c.armature, base))
      << "  # GraphViz tree of coil nodes; each edge is a bone\n\n";
  for (const auto& p : c.parts) {
    out << "[[model.parts]]\nname = " << quoted(p.name) << "\nfile = "
        << quoted(relative_to(p.file, base)) << "\nbinding = " << quoted(to_string(p.binding))
        << "  # skinned (armature), jaw (rigid with the jaw) or fixed\n\n";
  }
  out << "[ema]\nfile = " << quoted(relative_to(c.ema_file, base)) << "\n"
      << "format = " << quoted(c.ema_format) << "  # auto, ag500, ag501, est, ndi, csv\n";
  if (!c.channel_names.empty()) {
    out << "channel_names = " << quoted(relative_to(c.channel_names, base))
        << "  # names file or sensor-map CSV\n";
  }
  out << "reference_coils = [";
  for (std::size_t i = 0; i < c.reference_coils.size(); ++i) {
    out << (i ? ", " : "") << quoted(c.reference_coils[i]);
  }
  out << "]  # >= 3 coils fixed to the head, for head correction\n"
      << "jaw_coil = " << quoted(c.jaw_coil) << "  # lower-incisor coil; \"\" = none\n"
      << "reference_frame = " << c.reference_frame
      << "  # frame whose coil layout matches the rest model\n"
      << "fit_layout = " << (c.fit_layout ? "true" : "false")
      << "  # fit that layout to the seeds rigidly first\n"
      << "repair = " << (c.repair ? "true" : "false") << "  # interpolate short gaps\n"
      << "max_gap_ms = " << number(c.max_gap_s * 1e3) << "  # longest gap to interpolate\n"
      << "max_rms = " << number(c.max_rms) << "  # RMS threshold for bad samples; 0 = off\n"
      << "smooth_hz = " << number(c.smooth_hz) << "  # zero-phase low-pass cutoff; 0 = off\n";
  if (!c.node_coils.empty()) {
    out << "\n[ema.node_coils]  # armature node = coil channel, where they differ\n";
    for (const auto& [node, coil] : c.node_coils) {
      out << node << " = " << quoted(coil) << "\n";
    }
  }
  out << "\n[ik]\n"
      << "target_smooth_hz = " << number(c.target_smooth_hz)
      << "  # zero-phase low-pass of the IK targets at the output rate; 0 = off\n";
  out << "\n[media]\n";
  if (!c.audio.empty()) {
    out << "audio = " << quoted(relative_to(c.audio, base)) << "\n";
  }
  if (!c.segmentation.empty()) {
    out << "segmentation = " << quoted(relative_to(c.segmentation, base)) << "\n";
  }
  out << "\n[output]\n";
  if (!c.out_dir.empty()) {
    out << "dir = " << quoted(relative_to(c.out_dir, base)) << "\n";
  } else {
    out << "# dir = \"out\"  # bundles go to <dir>/<name>/; default: out/ in the current folder\n";
  }
  out << "frame_rate_hz = " << number(c.frame_rate_hz) << "  # 0 = the recording's rate\n"
      << "skinning = " << quoted(c.skinning)
      << "  # lbs or dqs: virtual coils, volume and VTK (exports are always lbs)\n"
      << "volume_preserving = " << (c.volume_preserving ? "true" : "false")
      << "  # stretched bones thin out to keep their volume\n"
      << "volume_correction = " << (c.volume_correction ? "true" : "false")
      << "  # restore the tongue's rest volume per frame (model.glb: morph target)\n"
      << "vtk = " << (c.vtk ? "true" : "false") << "  # also write vtk/ for ParaView\n"
      << "vtk_every = " << c.vtk_every << "  # vtk/: every n-th output frame\n";
  if (!c.vtk_frames.empty()) {
    out << "vtk_frames = [";
    for (std::size_t i = 0; i < c.vtk_frames.size(); ++i) {
      out << (i ? ", " : "") << c.vtk_frames[i];
    }
    out << "]  # vtk/: only these output frames\n";
  }
  return out.str();
}

} // namespace artimate::pipeline
