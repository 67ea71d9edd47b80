#include "pipeline/bundle.h"

#include "core/error.h"
#include "core/file_io.h"
#include "ema/read.h"
#include "ema/trajectories.h"
#include "rig/armature.h"
#include "rig/gltf_read.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace artimate::pipeline {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

bool is_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

json read_json(const fs::path& file) {
  const std::string text = read_file(file);
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    throw FormatError::at_byte(file, static_cast<std::int64_t>(e.byte > 0 ? e.byte - 1 : 0),
                               std::string("not valid JSON: ") + e.what());
  }
}

const json& require_key(const json& m, const fs::path& file, const char* key,
                        const std::string& expected) {
  const auto it = m.find(key);
  if (it == m.end()) {
    throw FormatError(file, std::string("no \"") + key + "\" (expected " + expected + ")");
  }
  return *it;
}

std::string shown(const json& v) {
  std::string s = v.dump();
  return s.size() > 60 ? s.substr(0, 57) + "..." : s;
}

void expect_string(const json& m, const fs::path& file, const char* key, const char* value) {
  const json& v = require_key(m, file, key, std::string("\"") + value + "\"");
  if (!v.is_string() || v.get<std::string>() != value) {
    throw FormatError(file, std::string("\"") + key + "\" is " + shown(v) + ", expected \"" +
                                value + "\"");
  }
}

/// Checks what the manifest promises before anything else is read.
void validate_manifest(const json& m, const fs::path& file) {
  if (!m.is_object()) {
    throw FormatError(file, "not a JSON object (expected the bundle manifest)");
  }
  expect_string(m, file, "format", "artimate-bundle");
  const json& version = require_key(m, file, "format_version", "1 or 2");
  if (!version.is_number_integer() || version.get<std::int64_t>() < 1 || version.get<std::int64_t>() > 2) {
    throw FormatError(file, "\"format_version\" is " + shown(version) +
                                ", this reader knows versions 1 and 2");
  }
  const json& units = require_key(m, file, "units", "{\"length\": \"m\", \"time\": \"s\"}");
  if (!units.is_object()) {
    throw FormatError(file, "\"units\" is " + shown(units) +
                                ", expected {\"length\": \"m\", \"time\": \"s\"}");
  }
  for (const auto& [key, value] : {std::pair<const char*, const char*>{"length", "m"},
                                   std::pair<const char*, const char*>{"time", "s"}}) {
    const auto it = units.find(key);
    if (it == units.end() || !it->is_string() || it->get<std::string>() != value) {
      throw FormatError(file, std::string("\"units\".\"") + key + "\" is " +
                                  (it == units.end() ? std::string("missing") : shown(*it)) +
                                  ", expected \"" + value + "\"");
    }
  }
  const json& rate = require_key(m, file, "frame_rate_hz", "a frame rate in Hz > 0");
  if (!rate.is_number() || !std::isfinite(rate.get<double>()) || !(rate.get<double>() > 0.0)) {
    throw FormatError(file, "\"frame_rate_hz\" is " + shown(rate) + ", expected a number > 0");
  }
  if (const auto it = m.find("name"); it != m.end() && !it->is_string()) {
    throw FormatError(file, "\"name\" is " + shown(*it) + ", expected a string");
  }
  if (const auto it = m.find("num_frames"); it != m.end() && !it->is_number_integer()) {
    throw FormatError(file, "\"num_frames\" is " + shown(*it) + ", expected an integer");
  }
}

Eigen::Vector3d vec_of(const json& v, const fs::path& file, const std::string& what) {
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number()) {
    throw FormatError(file, what + " is " + shown(v) + ", expected [x, y, z]");
  }
  const Eigen::Vector3d out(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  if (!out.allFinite()) {
    throw FormatError(file, what + " is not finite");
  }
  return out;
}

std::string string_of(const json& o, const char* key, const fs::path& file, const std::string& what) {
  const auto it = o.find(key);
  if (it == o.end() || !it->is_string()) {
    throw FormatError(file, what + ": \"" + key + "\" is missing or not a string");
  }
  return it->get<std::string>();
}

/// Bindings and the tongue part from the manifest's parts (by name, in model order).
void read_parts(const json& m, const fs::path& file, Bundle& b) {
  b.bindings.assign(b.model.parts.size(), PartBinding::fixed);
  for (std::size_t i = 0; i < b.model.parts.size(); ++i) {
    if (i < b.model.weights.size() && b.model.weights[i]) {
      b.bindings[i] = PartBinding::jaw; // until the manifest says otherwise
    }
  }
  std::string tongue;
  if (const auto it = m.find("parts"); it != m.end()) {
    if (!it->is_array()) {
      throw FormatError(file, "\"parts\" is " + shown(*it) + ", expected an array");
    }
    for (const json& p : *it) {
      if (!p.is_object()) {
        throw FormatError(file, "a \"parts\" entry is " + shown(p) + ", expected an object");
      }
      const std::string name = string_of(p, "name", file, "a part");
      const std::string binding = string_of(p, "binding", file, "part '" + name + "'");
      PartBinding pb = PartBinding::fixed;
      try {
        pb = parse_part_binding(binding);
      } catch (const InputError& e) {
        throw FormatError(file, "part '" + name + "': " + e.what());
      }
      bool found = false;
      for (std::size_t i = 0; i < b.model.parts.size(); ++i) {
        if (b.model.parts[i].name != name) {
          continue;
        }
        found = true;
        b.bindings[i] = pb;
        for (const char* key : {"vertices", "faces"}) {
          const auto n = p.find(key);
          const Eigen::Index have = key[0] == 'v' ? b.model.parts[i].num_vertices() : b.model.parts[i].num_faces();
          if (n != p.end() && (!n->is_number_integer() || n->get<std::int64_t>() != have)) {
            throw FormatError(file, "part '" + name + "' has " + shown(*n) + " " + key + " but model.glb holds " +
                                        std::to_string(have) + ": the manifest does not match the model");
          }
        }
      }
      if (!found) {
        throw FormatError(file, "part '" + name + "' is not in model.glb: the manifest does not match the model");
      }
      if (p.value("tongue", false) || (tongue.empty() && pb == PartBinding::skinned)) {
        tongue = name;
      }
    }
  }
  if (tongue.empty()) {
    tongue = "tongue";
  }
  for (std::size_t i = 0; i < b.model.parts.size(); ++i) {
    if (b.model.parts[i].name == tongue) {
      b.tongue_part = static_cast<int>(i);
    }
  }
}

/// The tongue's shape frame: the manifest's (version 2), else derived as produce() does.
void read_tongue_frame(const json& m, const fs::path& file, Bundle& b) {
  if (b.tongue_part < 0) {
    return;
  }
  if (const auto it = m.find("tongue"); it != m.end() && it->is_object() && it->contains("midsagittal_plane")) {
    const json& plane = (*it)["midsagittal_plane"];
    b.tongue_frame.plane.point = vec_of(plane.value("point_m", json()), file, "tongue.midsagittal_plane.point_m");
    b.tongue_frame.plane.normal = vec_of(plane.value("normal", json()), file, "tongue.midsagittal_plane.normal");
    b.tongue_frame.long_axis = vec_of(it->value("long_axis", json()), file, "tongue.long_axis");
    const json rms = it->value("plane_fit_rms_mm", json());
    b.tongue_frame.plane_fit_rms_m = rms.is_number() ? rms.get<double>() * 1e-3 : 0.0;
    return;
  }
  compare::ShapeOptions so;
  so.long_axis = rig::long_axis(b.model.armature);
  const compare::ShapeReference ref(b.tongue(), so);
  b.tongue_frame.plane = ref.plane();
  b.tongue_frame.plane_fit_rms_m = ref.plane_fit_rms_m();
  b.tongue_frame.long_axis = so.long_axis;
}

CoilRole role_of(const std::string& s, const fs::path& file) {
  for (const CoilRole r : {CoilRole::tongue, CoilRole::fixed, CoilRole::jaw, CoilRole::reference}) {
    if (to_string(r) == s) {
      return r;
    }
  }
  throw FormatError(file, "coil role \"" + s + "\" is not one of tongue, fixed (not driven), jaw, reference");
}

/// The coils and the virtual coils' seeds (version 1: the moving bones' tails, as produced).
void read_coils(const json& m, const fs::path& file, Bundle& b) {
  if (const auto it = m.find("coils"); it != m.end() && it->is_array()) {
    for (const json& c : *it) {
      if (!c.is_object()) {
        throw FormatError(file, "a \"coils\" entry is " + shown(c) + ", expected an object");
      }
      CoilInfo info;
      info.channel = string_of(c, "coil", file, "a coil");
      info.role = role_of(string_of(c, "role", file, "coil '" + info.channel + "'"), file);
      info.node = c.value("node", std::string());
      if (c.contains("seed_m")) {
        info.seed = vec_of(c["seed_m"], file, "coil '" + info.channel + "' seed_m");
      }
      b.coils_info.push_back(std::move(info));
    }
  }
  std::vector<Eigen::Vector3d> seeds;
  for (const CoilInfo& c : b.coils_info) {
    if ((c.role == CoilRole::tongue || c.role == CoilRole::fixed) && c.seed.allFinite()) {
      seeds.push_back(c.seed);
    }
  }
  if (seeds.empty()) {
    for (const rig::Bone& bone : b.model.armature.bones) {
      if (!bone.is_fixed && !bone.is_jaw_attached) {
        seeds.push_back(bone.tail);
      }
    }
  }
  if (b.tongue_part >= 0 && b.model.weights[static_cast<std::size_t>(b.tongue_part)]) {
    Eigen::MatrixX3d rest(static_cast<Eigen::Index>(seeds.size()), 3);
    for (std::size_t i = 0; i < seeds.size(); ++i) {
      rest.row(static_cast<Eigen::Index>(i)) = seeds[i].transpose();
    }
    b.virtual_coil_binding =
        rig::bind_surface_points(b.tongue(), *b.model.weights[static_cast<std::size_t>(b.tongue_part)], rest);
  }
}

std::optional<PointTrajectories> read_pos_if_present(const fs::path& file) {
  if (!is_file(file)) {
    return std::nullopt;
  }
  const ema::Recording r = ema::read_recording(file);
  return ema::to_trajectories(r, r.channel_names());
}

} // namespace

Bundle load_bundle(const fs::path& dir, const LoadBundleOptions& options) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw IoError(dir.string() + ": not a bundle folder (no such directory)");
  }
  const fs::path manifest_file = dir / "manifest.json";
  if (!is_file(manifest_file)) {
    throw IoError(manifest_file.string() + ": no such file (every bundle has a manifest.json)");
  }
  const json m = read_json(manifest_file);
  validate_manifest(m, manifest_file);
  Bundle b;
  b.dir = dir;
  const double rate = m["frame_rate_hz"].get<double>();
  if (const auto it = m.find("name"); it != m.end()) {
    b.name = it->get<std::string>();
  }
  if (const auto it = m.find("files"); it != m.end() && it->is_array()) {
    for (const json& f : *it) {
      if (f.is_string()) {
        b.files.push_back(f.get<std::string>());
      }
    }
  }
  const fs::path model_file = dir / "model.glb";
  if (!is_file(model_file)) {
    throw IoError(model_file.string() + ": no such file (the bundle's model)");
  }
  b.model = rig::read_gltf(model_file);
  if (b.model.animation.frame_rate_hz != rate) {
    throw FormatError(model_file, "frame rate " + std::to_string(b.model.animation.frame_rate_hz) +
                                      " Hz, but " + manifest_file.string() + " says " + std::to_string(rate) + " Hz");
  }
  if (const auto it = m.find("num_frames"); it != m.end() && it->get<std::int64_t>() != b.num_frames()) {
    throw FormatError(model_file, std::to_string(b.num_frames()) + " frames, but " + manifest_file.string() +
                                      " says " + std::to_string(it->get<std::int64_t>()));
  }
  if (b.name.empty()) {
    b.name = b.model.name;
  }
  if (const auto it = m.find("skinning"); it != m.end() && it->is_object()) {
    const std::string method = it->value("virtual_coils", std::string("lbs"));
    b.skinning = method.rfind("dqs", 0) == 0 ? rig::SkinningMethod::dqs : rig::SkinningMethod::lbs;
  }
  read_parts(m, manifest_file, b);
  read_tongue_frame(m, manifest_file, b);
  read_coils(m, manifest_file, b);
  if (options.read_segmentation && is_file(dir / "segmentation.lab")) {
    b.segmentation = ema::read_segmentation(dir / "segmentation.lab");
  }
  if (options.read_validation) {
    if (auto t = read_pos_if_present(dir / "validation" / "coils.pos")) {
      b.coils = std::move(*t);
    }
    if (auto t = read_pos_if_present(dir / "validation" / "targets.pos")) {
      b.targets = std::move(*t);
    }
    if (auto t = read_pos_if_present(dir / "validation" / "virtual_coils.pos")) {
      b.virtual_coils = std::move(*t);
    }
  }
  if (is_file(dir / "audio.wav")) {
    b.audio = dir / "audio.wav";
  }
  return b;
}

} // namespace artimate::pipeline
