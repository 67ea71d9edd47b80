#include "web/site.h"

#include "compare/shape.h"
#include "core/error.h"
#include "core/file_io.h"
#include "pipeline/render.h"
#include "rig/gltf.h"
#include "synth/audio.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

namespace artimate::web {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string base64(std::string_view bytes) {
  static constexpr char kTable[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const auto a = static_cast<unsigned char>(bytes[i]), b = static_cast<unsigned char>(bytes[i + 1]),
               c = static_cast<unsigned char>(bytes[i + 2]);
    out += kTable[a >> 2];
    out += kTable[((a & 3) << 4) | (b >> 4)];
    out += kTable[((b & 15) << 2) | (c >> 6)];
    out += kTable[c & 63];
  }
  if (i < bytes.size()) {
    const auto a = static_cast<unsigned char>(bytes[i]);
    const auto b = i + 1 < bytes.size() ? static_cast<unsigned char>(bytes[i + 1]) : 0u;
    out += kTable[a >> 2];
    out += kTable[((a & 3) << 4) | (b >> 4)];
    out += i + 1 < bytes.size() ? kTable[(b & 15) << 2] : '=';
    out += '=';
  }
  return out;
}

// Float32 little-endian bytes as base64 (the page reads them with a Float32Array).
std::string float32_base64(const std::vector<float>& values) {
  std::string bytes(values.size() * sizeof(float), '\0');
  std::memcpy(bytes.data(), values.data(), bytes.size());
  return base64(bytes);
}

// Frames × 3 positions of one point (metres, model frame), NaN where missing.
json trajectories(const PointTrajectories& t, const std::string& kind) {
  json list = json::array();
  for (int p = 0; p < t.num_points(); ++p) {
    std::vector<float> xyz;
    xyz.reserve(static_cast<std::size_t>(3 * t.num_frames()));
    for (std::int64_t f = 0; f < t.num_frames(); ++f) {
      const Eigen::Vector3d x = t.position(f, p);
      for (int c = 0; c < 3; ++c) {
        xyz.push_back(std::isfinite(x(c)) ? static_cast<float>(x(c))
                                          : std::numeric_limits<float>::quiet_NaN());
      }
    }
    list.push_back({{"name", t.names()[static_cast<std::size_t>(p)]},
                    {"kind", kind},
                    {"start_time_s", t.start_time_s()},
                    {"rate_hz", t.rate_hz()},
                    {"frames", t.num_frames()},
                    {"positions", float32_base64(xyz)}});
  }
  return list;
}

json segmentation_json(const ema::Segmentation& s) {
  json tiers = json::array();
  for (const ema::Tier& tier : s.tiers) {
    json segments = json::array();
    for (const ema::Segment& seg : tier.items) {
      segments.push_back(json::array({seg.start_s, seg.end_s, seg.label}));
    }
    tiers.push_back({{"name", tier.name}, {"segments", std::move(segments)}});
  }
  return {{"tiers", std::move(tiers)}};
}

double segmentation_end_s(const ema::Segmentation& s, std::string* tier_name) {
  double end = -std::numeric_limits<double>::infinity();
  for (const ema::Tier& tier : s.tiers) {
    for (const ema::Segment& seg : tier.items) {
      if (seg.end_s > end) {
        end = seg.end_s;
        *tier_name = tier.name;
      }
    }
  }
  return end;
}

std::string seconds(double s) {
  std::ostringstream o;
  o.precision(3);
  o << std::fixed << s << " s";
  return o.str();
}

} // namespace

SiteResult write_site(const pipeline::Bundle& bundle, const fs::path& dir, const SiteOptions& options,
                      const ProgressCallback& progress) {
  // ---- everything checked and built in memory first --------------------------------------
  for (const std::string& m : options.measures) {
    compare::shape_measure_unit(m); // throws InputError naming the known measures
  }
  if (!options.measures.empty() && bundle.tongue_part < 0) {
    throw InputError(bundle.where() + ": the bundle has no tongue part to colour by a measure");
  }
  SiteResult result;
  std::string glb;
  if (!bundle.dir.empty()) {
    const fs::path file = bundle.dir / "model.glb";
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) {
      throw IoError(file.string() + ": missing (a bundle's model, written by `artimate compile`)");
    }
    glb = read_file(file);
  } else {
    glb = rig::gltf_binary(bundle.model);
  }
  report(progress, "model", 0.05);

  std::string audio_bytes;
  double audio_duration_s = 0.0;
  if (!bundle.audio.empty()) {
    audio_bytes = read_file(bundle.audio);
    const synth::Audio audio = synth::decode_wav(audio_bytes, bundle.audio);
    audio_duration_s = audio.duration_s();
  } else {
    result.warnings.push_back(bundle.where() +
                              ": no audio.wav: the page's timeline shows the labels only");
  }
  if (bundle.segmentation && !audio_bytes.empty()) {
    std::string tier;
    const double end = segmentation_end_s(*bundle.segmentation, &tier);
    if (end > audio_duration_s + options.segmentation_tolerance_s) {
      const fs::path lab = bundle.dir.empty() ? fs::path("segmentation") : bundle.dir / "segmentation.lab";
      throw InputError(lab.string() + ": tier '" + tier + "' ends at " + seconds(end) +
                       ", after the end of the audio (" + bundle.audio.filename().string() + ": " +
                       seconds(audio_duration_s) + ")");
    }
  }
  std::string lab_bytes;
  if (bundle.segmentation && !bundle.dir.empty() && fs::is_regular_file(bundle.dir / "segmentation.lab")) {
    lab_bytes = read_file(bundle.dir / "segmentation.lab");
  }

  json site;
  site["format"] = "artimate-web";
  site["format_version"] = 1;
  site["name"] = bundle.name;
  site["title"] = options.title.empty() ? "Artimate — " + bundle.name : options.title;
  site["frame_rate_hz"] = bundle.frame_rate_hz();
  site["num_frames"] = bundle.num_frames();
  site["start_time_s"] = bundle.model.animation.start_time_s;
  json parts = json::array();
  for (std::size_t p = 0; p < bundle.model.parts.size(); ++p) {
    parts.push_back({{"name", bundle.model.parts[p].name},
                     {"vertices", bundle.model.parts[p].num_vertices()},
                     {"is_tongue", static_cast<int>(p) == bundle.tongue_part},
                     {"is_static", !bundle.model.weights[p].has_value()}});
  }
  site["parts"] = std::move(parts);
  site["glb"] = base64(glb);
  if (!audio_bytes.empty()) {
    site["audio"] = {{"file", "audio.wav"}, {"mime", "audio/wav"}, {"duration_s", audio_duration_s},
                     {"base64", base64(audio_bytes)}};
  } else {
    site["audio"] = nullptr;
  }
  site["segmentation"] = bundle.segmentation ? segmentation_json(*bundle.segmentation) : json(nullptr);
  json markers = json::array();
  for (const auto& [t, kind] : {std::pair{&bundle.coils, "coil"}, std::pair{&bundle.targets, "target"},
                                std::pair{&bundle.virtual_coils, "virtual_coil"}}) {
    for (json& m : trajectories(*t, kind)) {
      markers.push_back(std::move(m));
    }
  }
  if (bundle.coils.num_points() == 0) {
    result.warnings.push_back(bundle.where() + ": no validation/coils.pos: no coil markers or traces");
  }
  site["markers"] = std::move(markers);

  // Per-frame tongue measures, from the library (the numbers `artimate render` colours by).
  json measures = json::array();
  if (!options.measures.empty()) {
    pipeline::BundleScenes scenes(bundle, pipeline::SceneOptions{});
    const std::int64_t nf = bundle.num_frames();
    const auto nv = static_cast<std::size_t>(bundle.tongue().num_vertices());
    std::vector<std::vector<float>> values(options.measures.size());
    for (auto& v : values) {
      v.reserve(static_cast<std::size_t>(nf) * nv);
    }
    for (std::int64_t f = 0; f < nf; ++f) {
      const compare::ShapeFrame shape = scenes.shape(f);
      for (std::size_t m = 0; m < options.measures.size(); ++m) {
        const Eigen::VectorXd& a = compare::shape_array(shape, options.measures[m]);
        for (Eigen::Index i = 0; i < a.size(); ++i) {
          values[m].push_back(static_cast<float>(a(i)));
        }
      }
      report(progress, "measures", 0.1 + 0.8 * double(f + 1) / double(nf));
    }
    for (std::size_t m = 0; m < options.measures.size(); ++m) {
      const std::string& name = options.measures[m];
      float peak = 0.0f;
      for (float v : values[m]) {
        peak = std::max(peak, std::abs(v));
      }
      peak = std::max(peak, 1e-6f);
      const bool diverging = name != "displacement_mm";
      // 8 bits per value are plenty for a colour map and keep data.js small: q in 0..255
      // stands for lo + q / 255 · (hi − lo).
      const float lo = diverging ? -peak : 0.0f, hi = peak;
      std::string q(values[m].size(), '\0');
      for (std::size_t i = 0; i < q.size(); ++i) {
        const float u = std::clamp((values[m][i] - lo) / (hi - lo), 0.0f, 1.0f);
        q[i] = static_cast<char>(static_cast<unsigned char>(std::lround(255.0f * (std::isfinite(u) ? u : 0.5f))));
      }
      measures.push_back({{"name", name},
                          {"unit", compare::shape_measure_unit(name)},
                          {"range", diverging ? json::array({-peak, peak}) : json::array({0.0f, peak})},
                          {"diverging", diverging},
                          {"part", bundle.model.parts[static_cast<std::size_t>(bundle.tongue_part)].name},
                          {"vertices", nv},
                          {"encoding", "uint8 over range"},
                          {"values", base64(q)}});
    }
  }
  site["measures"] = std::move(measures);
  site["warnings"] = result.warnings;

  const std::string data_js = "// Written by `artimate web`: the bundle's data for index.html.\n"
                              "window.ARTIMATE_SITE = " + site.dump() + ";\n";
  result.data_bytes = static_cast<std::int64_t>(data_js.size());

  // ---- written at once ------------------------------------------------------------------------
  std::vector<std::pair<std::string, std::string_view>> files{
      {"index.html", site_asset("index.html")},
      {"viewer.js", site_asset("viewer.js")},
      {"data.js", data_js},
      {"model.glb", glb}};
  if (!audio_bytes.empty()) {
    files.emplace_back("audio.wav", audio_bytes);
  }
  if (!lab_bytes.empty()) {
    files.emplace_back("segmentation.lab", lab_bytes);
  }
  write_directory_atomic(
      dir,
      [&](const fs::path& tmp) {
        for (const auto& [name, bytes] : files) {
          write_file_atomic(tmp / name, bytes);
        }
      },
      options.replace);
  for (const auto& f : files) {
    result.files.push_back(f.first);
  }
  report(progress, "site", 1.0);
  return result;
}

} // namespace artimate::web
