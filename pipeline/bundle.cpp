#include "pipeline/bundle.h"

#include "compare/shape.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/parallel.h"
#include "ema/mview.h"
#include "ema/trajectories.h"
#include "ema/write.h"
#include "pipeline/reports.h"
#include "rig/collada.h"
#include "rig/gltf.h"
#include "rig/poser.h"
#include "synth/audio.h"
#include "viz/vtk_series.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

namespace artimate::pipeline {

namespace fs = std::filesystem;

std::string to_string(CoilRole role) {
  switch (role) {
  case CoilRole::tongue:
    return "tongue";
  case CoilRole::fixed:
    return "fixed (not driven)";
  case CoilRole::jaw:
    return "jaw";
  case CoilRole::reference:
    return "reference";
  }
  return "reference";
}

compare::ShapeOptions TongueFrame::shape_options() const {
  compare::ShapeOptions o;
  o.plane = plane;
  o.long_axis = long_axis;
  return o;
}

const mesh::SurfaceMesh& Bundle::tongue() const {
  if (tongue_part < 0 || tongue_part >= static_cast<int>(model.parts.size())) {
    throw InputError(where() + ": the bundle has no skinned part (tongue)");
  }
  return model.parts[static_cast<std::size_t>(tongue_part)];
}

std::string Bundle::where() const {
  if (!dir.empty()) {
    return dir.string();
  }
  if (production && !production->config.source.empty()) {
    return production->config.source.string();
  }
  return "bundle '" + name + "'";
}

namespace {

/// The AUDIO channel of an MVIEW .mat session as a float32 WAV. MVIEW stores samples as
/// doubles, either in [-1, 1] or on the 16-bit integer scale; the latter are scaled to [-1, 1].
void write_mview_audio(const fs::path& mat, const fs::path& wav) {
  ema::MviewSession s = ema::read_mview(mat);
  if (s.audio.empty()) {
    throw InputError(mat.string() + ": the MVIEW session has no AUDIO channel to write as audio.wav");
  }
  float peak = 0.0f;
  for (float v : s.audio) {
    peak = std::max(peak, std::abs(v));
  }
  const float scale = peak <= 1.0f ? 1.0f : peak <= 32768.0f ? 1.0f / 32768.0f : 1.0f / peak;
  for (float& v : s.audio) {
    v *= scale;
  }
  synth::WavOptions o;
  o.format = synth::SampleFormat::float32;
  synth::write_wav(wav, s.audio, static_cast<int>(std::lround(s.audio_rate_hz)), o);
}

/// A part name as a file-name stem: letters, digits, '-' and '_' kept, anything else '_',
/// so a name like "upper teeth" or "a/b" cannot escape vtk/ or need quoting.
std::string file_stem(const std::string& name, std::size_t index) {
  std::string s;
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '-' || c == '_';
    s += ok ? c : '_';
  }
  return s.empty() ? "part" + std::to_string(index) : s;
}

std::string frame_file(const std::string& stem, std::int64_t frame) {
  char digits[32];
  std::snprintf(digits, sizeof digits, "%06lld", static_cast<long long>(frame));
  return stem + "_" + digits + ".vtp";
}

std::vector<std::string> part_stems(const rig::SkinnedModel& model) {
  std::vector<std::string> stems;
  std::set<std::string> used;
  for (std::size_t i = 0; i < model.parts.size(); ++i) {
    std::string stem = file_stem(model.parts[i].name, i);
    for (int n = 2; used.count(stem); ++n) {
      stem = file_stem(model.parts[i].name, i) + "_" + std::to_string(n);
    }
    used.insert(stem);
    stems.push_back(stem);
  }
  return stems;
}

/// The point-data arrays of one posed part: displacement_mm, and for the tongue the shape
/// measures (compare/shape.h) and displacement_vector_mm.
std::vector<viz::DataArray> part_arrays(const mesh::SurfaceMesh& rest, const Eigen::MatrixX3d& posed,
                                        const compare::ShapeReference* shape) {
  const Eigen::MatrixX3d d = posed - rest.vertices;
  std::vector<viz::DataArray> arrays;
  if (shape != nullptr) {
    // displacement_mm comes with the shape measures, computed the same way.
    const compare::ShapeFrame frame = compare::shape_measures(*shape, posed);
    for (const auto& [name, values] : compare::shape_point_arrays(frame)) {
      arrays.push_back({name, 1, std::vector<double>(values.data(), values.data() + values.size()), false});
    }
    viz::DataArray vec{"displacement_vector_mm", 3, {}, false};
    vec.values.reserve(static_cast<std::size_t>(3 * d.rows()));
    for (Eigen::Index v = 0; v < d.rows(); ++v) {
      for (int c = 0; c < 3; ++c) {
        vec.values.push_back(d(v, c) * 1e3);
      }
    }
    arrays.push_back(std::move(vec));
    return arrays;
  }
  viz::DataArray distance{"displacement_mm", 1, {}, false};
  distance.values.resize(static_cast<std::size_t>(d.rows()));
  for (Eigen::Index v = 0; v < d.rows(); ++v) {
    distance.values[static_cast<std::size_t>(v)] = d.row(v).norm() * 1e3;
  }
  arrays.push_back(std::move(distance));
  return arrays;
}

void write_validation(const Bundle& b, const fs::path& dir) {
  fs::create_directory(dir);
  auto write_pos = [&](const PointTrajectories& t, const std::string& content, const char* file) {
    ema::Recording r = ema::to_recording(t);
    r.metadata()["header.Content"] = content;
    r.metadata()["header.Frame"] = "model (x forward, y left, z up), mm";
    r.metadata()["header.Software"] = "Artimate";
    ema::write_recording(r, dir / file);
  };
  write_pos(b.coils, "measured coils (model frame)", "coils.pos");
  write_pos(b.targets, "IK targets (model frame)", "targets.pos");
  write_pos(b.virtual_coils,
            "virtual coils (seeds carried by the skinning, " + rig::to_string(b.skinning) + ")",
            "virtual_coils.pos");
}

} // namespace

std::vector<std::string> write_vtk_series(const Bundle& bundle, const VtkOutput& output,
                                          const fs::path& dir) {
  const rig::SkinnedModel& model = bundle.model;
  const std::int64_t nf = bundle.num_frames();
  for (const std::int64_t f : output.frames) {
    if (f < 0 || f >= nf) {
      throw InputError("VTK series: frame " + std::to_string(f) + " is outside 0.." + std::to_string(nf - 1));
    }
  }
  const std::vector<std::string> stems = part_stems(model);
  std::optional<compare::ShapeReference> shape;
  if (bundle.tongue_part >= 0) {
    shape.emplace(bundle.tongue(), bundle.tongue_frame.shape_options());
  }
  const std::size_t np = model.parts.size();
  auto is_shared = [&](std::size_t i) {
    return output.share_static_parts && !model.weights[i] && !output.frames.empty() &&
           std::none_of(model.morph_targets.begin(), model.morph_targets.end(),
                        [&](const rig::SkinnedModel::MorphTarget& m) { return m.part == static_cast<int>(i); });
  };
  // The file list and the .pvd follow from the options alone (frame-major, parts in order),
  // so the frames can be written in any order, on several threads.
  std::vector<std::string> files;
  std::vector<viz::PvdEntry> entries;
  for (std::size_t i = 0; i < np; ++i) {
    if (is_shared(i)) {
      files.push_back(stems[i] + ".vtp");
    }
  }
  for (const std::int64_t f : output.frames) {
    for (std::size_t i = 0; i < np; ++i) {
      const std::string file = is_shared(i) ? stems[i] + ".vtp" : frame_file(stems[i], f);
      if (!is_shared(i)) {
        files.push_back(file);
      }
      entries.push_back({bundle.time_s(f), static_cast<int>(i), model.parts[i].name, file});
    }
  }
  viz::VtkWriteOptions base;
  base.scale = 1000.0;
  base.unit = "mm";
  base.write_time = true;
  base.float32 = output.float32;
  base.int32_ids = output.float32;
  auto write_part = [&](std::size_t i, const Eigen::MatrixX3d& posed, std::int64_t f, const std::string& file,
                        bool with_time) {
    const bool is_tongue = shape && static_cast<int>(i) == bundle.tongue_part;
    viz::VtkWriteOptions wo = base;
    wo.write_time = with_time;
    wo.time_s = bundle.time_s(f);
    viz::write_vtp(dir / file, posed, model.parts[i].faces,
                   part_arrays(model.parts[i], posed, is_tongue ? &*shape : nullptr), {}, wo);
  };
  for (std::size_t i = 0; i < np; ++i) {
    if (is_shared(i)) {
      write_part(i, model.parts[i].vertices, output.frames.front(), stems[i] + ".vtp", false);
    }
  }
  // One Poser per worker: a Skinner keeps per-pose state; the shape reference is read-only.
  ParallelOptions po;
  po.threads = output.threads;
  rig::SkinningOptions so;
  so.method = bundle.skinning;
  std::vector<std::unique_ptr<rig::Poser>> posers(parallel_workers(output.frames.size(), po));
  parallel_for(output.frames.size(), po, [&](std::size_t w, std::size_t begin, std::size_t end) {
    if (!posers[w]) {
      posers[w] = std::make_unique<rig::Poser>(model, so);
    }
    Eigen::MatrixX3d posed;
    for (std::size_t k = begin; k < end; ++k) {
      const std::int64_t f = output.frames[k];
      for (std::size_t i = 0; i < np; ++i) {
        if (!is_shared(i)) {
          posers[w]->pose(i, static_cast<std::size_t>(f), posed);
          write_part(i, posed, f, frame_file(stems[i], f), true);
        }
      }
    }
  });
  viz::write_pvd(dir / "model.pvd", entries);
  files.push_back("model.pvd");
  return files;
}

std::vector<std::string> write_bundle(const Bundle& b, const fs::path& dir,
                                      const BundleWriteOptions& options, const ProgressCallback& progress) {
  rig::SkinnedModel model = b.model;
  model.name = b.name.empty() ? model.name : b.name;
  rig::require_valid_model(model);
  std::vector<std::string> files;
  write_directory_atomic(
      dir,
      [&](const fs::path& tmp) {
        report(progress, "writing model", 0.0);
        rig::write_collada(model, tmp / "model.dae");
        files.push_back("model.dae");
        rig::write_gltf(model, tmp / "model.glb");
        files.push_back("model.glb");
        if (b.segmentation) {
          ema::SegmentationWriteOptions o;
          o.format = ema::SegmentationFormat::xwaves_lab;
          if (b.segmentation->tiers.size() > 1) {
            o.tier = b.segmentation->tiers[0].name;
          }
          ema::write_segmentation(*b.segmentation, tmp / "segmentation.lab", o);
          files.push_back("segmentation.lab");
        }
        if (!b.audio.empty() && ema::is_mat_file(read_file(b.audio).substr(0, 128))) {
          write_mview_audio(b.audio, tmp / "audio.wav");
          files.push_back("audio.wav");
        } else if (!b.audio.empty()) {
          write_file_atomic(tmp / "audio.wav", read_file(b.audio));
          files.push_back("audio.wav");
        }
        report(progress, "writing validation", 0.2);
        write_validation(b, tmp / "validation");
        write_file_atomic(tmp / "validation" / "report.json",
                          report_json(b, options.vtk.has_value()).dump(2) + "\n");
        for (const char* f : {"validation/coils.pos", "validation/targets.pos",
                              "validation/virtual_coils.pos", "validation/report.json"}) {
          files.push_back(f);
        }
        if (options.vtk) {
          report(progress, "writing vtk", 0.3);
          fs::create_directory(tmp / "vtk");
          for (const auto& f : write_vtk_series(b, *options.vtk, tmp / "vtk")) {
            files.push_back("vtk/" + f);
          }
        }
        write_file_atomic(tmp / "manifest.json",
                          manifest_json(b, files, options.vtk.has_value()).dump(2) + "\n");
      },
      options.replace);
  files.insert(files.begin(), "manifest.json");
  report(progress, "written", 1.0);
  return files;
}

} // namespace artimate::pipeline
