// manifest.json → Manifest, every member type-checked (see pipeline/manifest.h).
#include "pipeline/manifest.h"

#include "core/error.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <string>
#include <utility>

namespace artimate::pipeline {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string shown(const json& v) {
  std::string s = v.dump(-1, ' ', false, json::error_handler_t::replace);
  return s.size() > 60 ? s.substr(0, 57) + "..." : s;
}

/// Reads one JSON object's members with the member's path ("parts[2].tongue") in messages.
class Members {
public:
  Members(const json& object, const fs::path& file, std::string path)
      : o_(object), file_(file), path_(std::move(path)) {}

  std::string where(const char* key) const {
    return path_.empty() ? std::string("\"") + key + "\"" : path_ + "." + key;
  }
  const json* find(const char* key) const {
    const auto it = o_.find(key);
    return it == o_.end() ? nullptr : &*it;
  }
  [[noreturn]] void bad(const char* key, const json& v, const std::string& expected) const {
    throw FormatError(file_, where(key) + " is " + shown(v) + ", expected " + expected);
  }
  const json& require(const char* key, const std::string& expected) const {
    const json* v = find(key);
    if (v == nullptr) {
      throw FormatError(file_, "no " + where(key) + " (expected " + expected + ")");
    }
    return *v;
  }
  std::string string(const char* key, const std::string& what) const {
    const json* v = find(key);
    if (v == nullptr || !v->is_string()) {
      throw FormatError(file_, what + ": " + where(key) + " is missing or not a string");
    }
    return v->get<std::string>();
  }
  std::optional<std::string> optional_string(const char* key) const {
    const json* v = find(key);
    if (v == nullptr) {
      return std::nullopt;
    }
    if (!v->is_string()) {
      bad(key, *v, "a string");
    }
    return v->get<std::string>();
  }
  std::optional<std::int64_t> optional_integer(const char* key) const {
    const json* v = find(key);
    if (v == nullptr) {
      return std::nullopt;
    }
    // An unsigned value above INT64_MAX is no count a bundle can have.
    if (!v->is_number_integer() ||
        (v->is_number_unsigned() && v->get<std::uint64_t>() > std::uint64_t(INT64_MAX))) {
      bad(key, *v, "an integer");
    }
    return v->get<std::int64_t>();
  }
  bool optional_bool(const char* key, bool fallback) const {
    const json* v = find(key);
    if (v == nullptr) {
      return fallback;
    }
    if (!v->is_boolean()) {
      bad(key, *v, "true or false");
    }
    return v->get<bool>();
  }
  Eigen::Vector3d vec3(const char* key) const {
    const json* v = find(key);
    if (v == nullptr || !v->is_array() || v->size() != 3 || !(*v)[0].is_number() ||
        !(*v)[1].is_number() || !(*v)[2].is_number()) {
      throw FormatError(file_, where(key) + " is " + (v ? shown(*v) : std::string("missing")) +
                                   ", expected [x, y, z]");
    }
    const Eigen::Vector3d out((*v)[0].get<double>(), (*v)[1].get<double>(), (*v)[2].get<double>());
    if (!out.allFinite()) {
      throw FormatError(file_, where(key) + " is not finite");
    }
    return out;
  }
  const json& object() const { return o_; }

private:
  const json& o_;
  const fs::path& file_;
  std::string path_;
};

ManifestPart read_part(const json& p, const fs::path& file, const std::string& path) {
  if (!p.is_object()) {
    throw FormatError(file, path + " is " + shown(p) + ", expected an object");
  }
  const Members m(p, file, path);
  ManifestPart part;
  part.name = m.string("name", "a part");
  const std::string binding = m.string("binding", "part '" + part.name + "'");
  try {
    part.binding = parse_part_binding(binding);
  } catch (const InputError& e) {
    throw FormatError(file, "part '" + part.name + "': " + e.what());
  }
  part.num_vertices = m.optional_integer("vertices");
  part.num_faces = m.optional_integer("faces");
  part.is_tongue = m.optional_bool("tongue", false);
  return part;
}

ManifestCoil read_coil(const json& c, const fs::path& file, const std::string& path) {
  if (!c.is_object()) {
    throw FormatError(file, path + " is " + shown(c) + ", expected an object");
  }
  const Members m(c, file, path);
  ManifestCoil coil;
  coil.channel = m.string("coil", "a coil");
  coil.role = m.string("role", "coil '" + coil.channel + "'");
  coil.node = m.optional_string("node").value_or(std::string());
  if (m.find("seed_m") != nullptr) {
    coil.seed = m.vec3("seed_m");
  }
  return coil;
}

Manifest parse_checked(const json& root, const fs::path& file) {
  if (!root.is_object()) {
    throw FormatError(file, "not a JSON object (expected the bundle manifest)");
  }
  const Members m(root, file, "");
  Manifest out;
  {
    const json& v = m.require("format", "\"artimate-bundle\"");
    if (!v.is_string() || v.get<std::string>() != "artimate-bundle") {
      m.bad("format", v, "\"artimate-bundle\"");
    }
  }
  {
    const json& v = m.require("format_version", "1 or 2");
    if (!v.is_number_integer() || v.get<std::int64_t>() < 1 || v.get<std::int64_t>() > 2) {
      throw FormatError(file, "\"format_version\" is " + shown(v) +
                                  ", this reader knows versions 1 and 2");
    }
    out.format_version = v.get<std::int64_t>();
  }
  {
    const json& units = m.require("units", "{\"length\": \"m\", \"time\": \"s\"}");
    if (!units.is_object()) {
      m.bad("units", units, "{\"length\": \"m\", \"time\": \"s\"}");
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
  }
  {
    const json& rate = m.require("frame_rate_hz", "a frame rate in Hz > 0");
    if (!rate.is_number() || !std::isfinite(rate.get<double>()) || !(rate.get<double>() > 0.0)) {
      m.bad("frame_rate_hz", rate, "a number > 0");
    }
    out.frame_rate_hz = rate.get<double>();
  }
  out.name = m.optional_string("name").value_or(std::string());
  out.num_frames = m.optional_integer("num_frames");
  if (const json* files = m.find("files"); files != nullptr && files->is_array()) {
    for (const json& f : *files) {
      if (f.is_string()) {
        out.files.push_back(f.get<std::string>());
      }
    }
  }
  if (const json* s = m.find("skinning"); s != nullptr && s->is_object()) {
    out.virtual_coils_skinning = Members(*s, file, "skinning").optional_string("virtual_coils");
  }
  if (const json* parts = m.find("parts"); parts != nullptr) {
    if (!parts->is_array()) {
      m.bad("parts", *parts, "an array");
    }
    out.parts.emplace();
    for (std::size_t i = 0; i < parts->size(); ++i) {
      out.parts->push_back(read_part((*parts)[i], file, "parts[" + std::to_string(i) + "]"));
    }
  }
  if (const json* t = m.find("tongue"); t != nullptr && t->is_object() && t->contains("midsagittal_plane")) {
    const Members tongue(*t, file, "tongue");
    const json& plane = (*t)["midsagittal_plane"];
    if (!plane.is_object()) {
      tongue.bad("midsagittal_plane", plane, "an object with point_m and normal");
    }
    const Members pm(plane, file, "tongue.midsagittal_plane");
    ManifestTongueFrame frame;
    frame.point = pm.vec3("point_m");
    frame.normal = pm.vec3("normal");
    frame.long_axis = tongue.vec3("long_axis");
    const json* rms = tongue.find("plane_fit_rms_mm");
    frame.plane_fit_rms_m = rms != nullptr && rms->is_number() ? rms->get<double>() * 1e-3 : 0.0;
    out.tongue_frame = frame;
  }
  if (const json* coils = m.find("coils"); coils != nullptr && coils->is_array()) {
    for (std::size_t i = 0; i < coils->size(); ++i) {
      out.coils.push_back(read_coil((*coils)[i], file, "coils[" + std::to_string(i) + "]"));
    }
  }
  return out;
}

/// nlohmann's message without its "[json.exception.parse_error.101] " tag.
std::string json_message(const json::exception& e) {
  std::string s = e.what();
  if (s.rfind("[json.exception.", 0) == 0) {
    if (const auto end = s.find("] "); end != std::string::npos) {
      s = s.substr(end + 2);
    }
  }
  return s;
}

} // namespace

Manifest parse_manifest(std::string_view text, const fs::path& file) {
  json root;
  try {
    root = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    throw FormatError::at_byte(file, static_cast<std::int64_t>(e.byte > 0 ? e.byte - 1 : 0),
                               "not valid JSON: " + json_message(e));
  } catch (const json::exception& e) {
    throw FormatError(file, "not valid JSON: " + json_message(e));
  }
  try {
    return parse_checked(root, file);
  } catch (const json::exception& e) {
    // The checks above test each member's type before reading it; this is the net under them.
    throw FormatError(file, "unexpected JSON content: " + json_message(e));
  }
}

} // namespace artimate::pipeline
