#include "pipeline/bundle.h"

#include "core/error.h"
#include "core/file_io.h"
#include "ema/read.h"
#include "ema/trajectories.h"
#include "pipeline/manifest.h"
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

namespace {

bool is_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

/// Bindings and the tongue part from the manifest's parts (by name, in model order).
void read_parts(const Manifest& m, const fs::path& file, Bundle& b) {
  b.bindings.assign(b.model.parts.size(), PartBinding::fixed);
  for (std::size_t i = 0; i < b.model.parts.size(); ++i) {
    if (i < b.model.weights.size() && b.model.weights[i]) {
      b.bindings[i] = PartBinding::jaw; // until the manifest says otherwise
    }
  }
  std::string tongue;
  if (m.parts) {
    for (const ManifestPart& p : *m.parts) {
      bool found = false;
      for (std::size_t i = 0; i < b.model.parts.size(); ++i) {
        if (b.model.parts[i].name != p.name) {
          continue;
        }
        found = true;
        b.bindings[i] = p.binding;
        const std::pair<const char*, std::optional<std::int64_t>> counts[] = {
            {"vertices", p.num_vertices}, {"faces", p.num_faces}};
        for (const auto& [key, n] : counts) {
          const Eigen::Index have = key[0] == 'v' ? b.model.parts[i].num_vertices() : b.model.parts[i].num_faces();
          if (n && *n != have) {
            throw FormatError(file, "part '" + p.name + "' has " + std::to_string(*n) + " " + key +
                                        " but model.glb holds " + std::to_string(have) +
                                        ": the manifest does not match the model");
          }
        }
      }
      if (!found) {
        throw FormatError(file, "part '" + p.name + "' is not in model.glb: the manifest does not match the model");
      }
      if (p.is_tongue || (tongue.empty() && p.binding == PartBinding::skinned)) {
        tongue = p.name;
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
void read_tongue_frame(const Manifest& m, Bundle& b) {
  if (b.tongue_part < 0) {
    return;
  }
  if (m.tongue_frame) {
    b.tongue_frame.plane.point = m.tongue_frame->point;
    b.tongue_frame.plane.normal = m.tongue_frame->normal;
    b.tongue_frame.long_axis = m.tongue_frame->long_axis;
    b.tongue_frame.plane_fit_rms_m = m.tongue_frame->plane_fit_rms_m;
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
void read_coils(const Manifest& m, const fs::path& file, Bundle& b) {
  for (const ManifestCoil& c : m.coils) {
    CoilInfo info;
    info.channel = c.channel;
    info.role = role_of(c.role, file);
    info.node = c.node;
    if (c.seed) {
      info.seed = *c.seed;
    }
    b.coils_info.push_back(std::move(info));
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
  const Manifest m = parse_manifest(read_file(manifest_file), manifest_file);
  Bundle b;
  b.dir = dir;
  const double rate = m.frame_rate_hz;
  b.name = m.name;
  b.files = m.files;
  const fs::path model_file = dir / "model.glb";
  if (!is_file(model_file)) {
    throw IoError(model_file.string() + ": no such file (the bundle's model)");
  }
  b.model = rig::read_gltf(model_file);
  if (b.model.animation.frame_rate_hz != rate) {
    throw FormatError(model_file, "frame rate " + std::to_string(b.model.animation.frame_rate_hz) +
                                      " Hz, but " + manifest_file.string() + " says " + std::to_string(rate) + " Hz");
  }
  if (m.num_frames && *m.num_frames != b.num_frames()) {
    throw FormatError(model_file, std::to_string(b.num_frames()) + " frames, but " + manifest_file.string() +
                                      " says " + std::to_string(*m.num_frames));
  }
  if (b.name.empty()) {
    b.name = b.model.name;
  }
  if (m.virtual_coils_skinning) {
    const std::string& method = *m.virtual_coils_skinning;
    b.skinning = method.rfind("dqs", 0) == 0 ? rig::SkinningMethod::dqs : rig::SkinningMethod::lbs;
  }
  read_parts(m, manifest_file, b);
  read_tongue_frame(m, b);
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
