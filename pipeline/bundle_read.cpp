#include "pipeline/bundle_read.h"

#include "core/error.h"
#include "core/file_io.h"
#include "ema/read.h"
#include "rig/gltf_read.h"

#include <algorithm>
#include <cmath>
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
  const json& version = require_key(m, file, "format_version", "1");
  if (!version.is_number_integer() || version.get<std::int64_t>() != 1) {
    throw FormatError(file, "\"format_version\" is " + shown(version) +
                                ", this reader knows version 1");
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

std::optional<ema::Recording> read_pos_if_present(const fs::path& file) {
  if (!is_file(file)) {
    return std::nullopt;
  }
  return ema::read_recording(file);
}

} // namespace

LoadedBundle load_bundle(const fs::path& dir, const LoadBundleOptions& options) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw IoError(dir.string() + ": not a bundle folder (no such directory)");
  }
  const fs::path manifest_file = dir / "manifest.json";
  if (!is_file(manifest_file)) {
    throw IoError(manifest_file.string() + ": no such file (every bundle has a manifest.json)");
  }
  LoadedBundle b;
  b.dir = dir;
  b.manifest = read_json(manifest_file);
  validate_manifest(b.manifest, manifest_file);
  b.frame_rate_hz = b.manifest["frame_rate_hz"].get<double>();
  if (const auto it = b.manifest.find("name"); it != b.manifest.end()) {
    b.name = it->get<std::string>();
  }

  const fs::path model_file = dir / "model.glb";
  if (!is_file(model_file)) {
    throw IoError(model_file.string() + ": no such file (the bundle's model)");
  }
  b.model = rig::read_gltf(model_file);
  if (b.model.animation.frame_rate_hz != b.frame_rate_hz) {
    throw FormatError(model_file, "frame rate " + std::to_string(b.model.animation.frame_rate_hz) +
                                      " Hz, but " + manifest_file.string() + " says " +
                                      std::to_string(b.frame_rate_hz) + " Hz");
  }
  b.num_frames = static_cast<std::int64_t>(b.model.animation.frames.size());
  if (const auto it = b.manifest.find("num_frames");
      it != b.manifest.end() && it->get<std::int64_t>() != b.num_frames) {
    throw FormatError(model_file, std::to_string(b.num_frames) + " frames, but " +
                                      manifest_file.string() + " says " +
                                      std::to_string(it->get<std::int64_t>()));
  }
  if (b.name.empty()) {
    b.name = b.model.name;
  }

  if (options.read_segmentation && is_file(dir / "segmentation.lab")) {
    b.segmentation = ema::read_segmentation(dir / "segmentation.lab");
  }
  if (options.read_validation) {
    b.coils = read_pos_if_present(dir / "validation" / "coils.pos");
    b.targets = read_pos_if_present(dir / "validation" / "targets.pos");
    b.virtual_coils = read_pos_if_present(dir / "validation" / "virtual_coils.pos");
    if (is_file(dir / "validation" / "report.json")) {
      b.report = read_json(dir / "validation" / "report.json");
    }
  }
  if (is_file(dir / "audio.wav")) {
    b.audio = dir / "audio.wav";
  }
  if (fs::is_directory(dir / "vtk", ec)) {
    std::vector<fs::path> series;
    for (const fs::directory_entry& e : fs::directory_iterator(dir / "vtk", ec)) {
      if (e.is_regular_file(ec) && lower_extension(e.path()) == "pvd") {
        series.push_back(e.path());
      }
    }
    std::sort(series.begin(), series.end());
    if (!series.empty()) {
      b.vtk_series = series.front();
    }
  }
  return b;
}

} // namespace artimate::pipeline
