#include "pipeline/bundle.h"

#include "compare/shape.h"
#include "core/error.h"
#include "core/file_io.h"
#include "ema/write.h"
#include "rig/collada.h"
#include "rig/gltf.h"
#include "viz/vtk_series.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <exception>
#include <set>
#include <thread>

namespace artimate::pipeline {

namespace fs = std::filesystem;

namespace {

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

/// The tongue's long axis (root → tip) for the groove slices: from the armature's root to
/// the bone tail farthest from it, so a model whose front is −x (ArtiSynth's) slices the
/// right way round too.
Eigen::Vector3d tongue_long_axis(const rig::Armature& armature) {
  Eigen::Vector3d best = Eigen::Vector3d::UnitX();
  double best_d = 0.0;
  for (const rig::Bone& b : armature.bones) {
    const Eigen::Vector3d d = b.tail - armature.root_position;
    if (d.norm() > best_d) {
      best_d = d.norm();
      best = d / d.norm();
    }
  }
  return best;
}

/// Shape measures of the posed tongue (compare/shape.h) as point-data arrays for its .vtp:
/// asymmetry_mm, groove_depth_mm, displacement_mm, mean_curvature.
std::vector<viz::DataArray> tongue_shape_arrays(const compare::ShapeReference& reference,
                                                const Eigen::MatrixX3d& posed) {
  const compare::ShapeFrame frame = compare::shape_measures(reference, posed);
  std::vector<viz::DataArray> arrays;
  for (const auto& [name, values] : compare::shape_point_arrays(frame)) {
    viz::DataArray a{name, 1, std::vector<double>(values.data(), values.data() + values.size()),
                     false};
    arrays.push_back(std::move(a));
  }
  return arrays;
}

} // namespace

std::vector<std::string> write_vtk_series(const rig::SkinnedModel& model,
                                          const VtkSeriesOptions& options, const fs::path& dir) {
  const auto F = static_cast<std::int64_t>(model.animation.frames.size());
  if (static_cast<std::int64_t>(options.frame_times_s.size()) != F) {
    throw InputError("VTK series: " + std::to_string(options.frame_times_s.size()) +
                     " frame times for " + std::to_string(F) + " animation frames");
  }
  for (const std::int64_t f : options.frames) {
    if (f < 0 || f >= F) {
      throw InputError("VTK series: frame " + std::to_string(f) + " is outside 0.." +
                       std::to_string(F - 1));
    }
  }
  if (model.weights.size() != model.parts.size()) {
    throw InputError("VTK series: " + std::to_string(model.weights.size()) + " weights for " +
                     std::to_string(model.parts.size()) + " parts");
  }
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

  std::optional<compare::ShapeReference> shape;
  if (options.tongue_part >= 0 && options.tongue_part < static_cast<int>(model.parts.size())) {
    compare::ShapeOptions so;
    so.long_axis = tongue_long_axis(model.armature);
    shape.emplace(model.parts[static_cast<std::size_t>(options.tongue_part)], so);
  }

  // The file list and the .pvd follow from the options alone (frame-major, parts in order),
  // so the frames can be written in any order, on several threads.
  const std::size_t P = model.parts.size();
  auto is_shared = [&](std::size_t i) {
    return options.share_static_parts && !model.weights[i] && !options.frames.empty();
  };
  std::vector<std::string> files;
  std::vector<viz::PvdEntry> entries;
  for (std::size_t i = 0; i < P; ++i) {
    if (is_shared(i)) {
      files.push_back(stems[i] + ".vtp");
    }
  }
  for (const std::int64_t f : options.frames) {
    for (std::size_t i = 0; i < P; ++i) {
      const std::string file = is_shared(i) ? stems[i] + ".vtp" : frame_file(stems[i], f);
      if (!is_shared(i)) {
        files.push_back(file);
      }
      entries.push_back({options.frame_times_s[static_cast<std::size_t>(f)], static_cast<int>(i),
                         model.parts[i].name, file});
    }
  }

  // One worker per core (at most options.threads): Skinner keeps per-pose state, so each
  // worker has its own; the shape reference is shared read-only.
  rig::SkinningOptions skin_options;
  skin_options.method = options.skinning;
  unsigned workers = options.threads > 0 ? static_cast<unsigned>(options.threads)
                                         : std::max(1u, std::thread::hardware_concurrency());
  workers = static_cast<unsigned>(
      std::min<std::size_t>(workers, std::max<std::size_t>(1, options.frames.size())));
  std::vector<std::vector<std::optional<rig::Skinner>>> skinners(workers);
  for (auto& per_worker : skinners) {
    for (std::size_t i = 0; i < P; ++i) {
      if (model.weights[i]) {
        per_worker.emplace_back(std::in_place, model.armature, *model.weights[i],
                                model.parts[i].vertices, skin_options);
      } else {
        per_worker.emplace_back(std::nullopt);
      }
    }
  }

  viz::VtkWriteOptions base;
  base.scale = 1000.0;
  base.unit = "mm";
  base.write_time = true;
  base.float32 = options.float32;
  base.int32_ids = options.float32;

  // Writes part i posed as `posed` into `file`; `time` nullopt for a shared static part.
  auto write_part = [&](std::size_t i, Eigen::MatrixX3d& posed, std::int64_t f,
                        const std::string& file, bool with_time) {
    const mesh::SurfaceMesh& part = model.parts[i];
    if (options.adjust_posed) {
      options.adjust_posed(i, f, posed);
    }
    const Eigen::MatrixX3d d = posed - part.vertices;
    std::vector<viz::DataArray> point_data;
    const bool is_tongue = shape && static_cast<int>(i) == options.tongue_part;
    if (is_tongue) {
      // displacement_mm comes with the shape measures, computed the same way.
      point_data = tongue_shape_arrays(*shape, posed);
      viz::DataArray vec{"displacement_vector_mm", 3, {}, false};
      vec.values.reserve(static_cast<std::size_t>(3 * d.rows()));
      for (Eigen::Index v = 0; v < d.rows(); ++v) {
        for (int c = 0; c < 3; ++c) {
          vec.values.push_back(d(v, c) * 1e3);
        }
      }
      point_data.push_back(std::move(vec));
    } else {
      viz::DataArray distance{"displacement_mm", 1, {}, false};
      distance.values.resize(static_cast<std::size_t>(d.rows()));
      for (Eigen::Index v = 0; v < d.rows(); ++v) {
        distance.values[static_cast<std::size_t>(v)] = d.row(v).norm() * 1e3;
      }
      point_data.push_back(std::move(distance));
    }
    viz::VtkWriteOptions wo = base;
    wo.write_time = with_time;
    wo.time_s = options.frame_times_s[static_cast<std::size_t>(f)];
    viz::write_vtp(dir / file, posed, part.faces, point_data, {}, wo);
  };

  for (std::size_t i = 0; i < P; ++i) {
    if (is_shared(i)) {
      Eigen::MatrixX3d posed = model.parts[i].vertices;
      write_part(i, posed, options.frames.front(), stems[i] + ".vtp", false);
    }
  }

  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::vector<std::exception_ptr> errors(workers);
  auto work = [&](unsigned w) {
    try {
      std::vector<Eigen::MatrixX3d> posed(P);
      for (std::size_t k = next++; k < options.frames.size() && !failed; k = next++) {
        const std::int64_t f = options.frames[k];
        const auto fi = static_cast<std::size_t>(f);
        for (std::size_t i = 0; i < P; ++i) {
          if (is_shared(i)) {
            continue;
          }
          if (skinners[w][i]) {
            skinners[w][i]->skin(model.animation.frames[fi], posed[i]);
          } else {
            posed[i] = model.parts[i].vertices;
          }
          write_part(i, posed[i], f, frame_file(stems[i], f), true);
        }
      }
    } catch (...) {
      errors[w] = std::current_exception();
      failed = true;
    }
  };
  std::vector<std::thread> threads;
  for (unsigned w = 1; w < workers; ++w) {
    threads.emplace_back(work, w);
  }
  work(0);
  for (std::thread& t : threads) {
    t.join();
  }
  for (const std::exception_ptr& e : errors) {
    if (e) {
      std::rethrow_exception(e);
    }
  }
  viz::write_pvd(dir / "model.pvd", entries);
  files.push_back("model.pvd");
  return files;
}

std::vector<std::string> write_bundle(const BundleContent& b, const fs::path& dir, bool replace) {
  rig::SkinnedModel model = b.model;
  model.name = b.name.empty() ? model.name : b.name;
  std::vector<std::string> files;
  write_directory_atomic(
      dir,
      [&](const fs::path& tmp) {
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
        if (!b.audio.empty()) {
          write_file_atomic(tmp / "audio.wav", read_file(b.audio));
          files.push_back("audio.wav");
        }
        fs::create_directory(tmp / "validation");
        ema::write_recording(b.coils, tmp / "validation" / "coils.pos");
        ema::write_recording(b.targets, tmp / "validation" / "targets.pos");
        ema::write_recording(b.virtual_coils, tmp / "validation" / "virtual_coils.pos");
        write_file_atomic(tmp / "validation" / "report.json", b.report.dump(2) + "\n");
        for (const char* f : {"validation/coils.pos", "validation/targets.pos",
                              "validation/virtual_coils.pos", "validation/report.json"}) {
          files.push_back(f);
        }
        if (b.vtk) {
          fs::create_directory(tmp / "vtk");
          for (const auto& f : write_vtk_series(model, *b.vtk, tmp / "vtk")) {
            files.push_back("vtk/" + f);
          }
        }
        nlohmann::json manifest = b.manifest;
        manifest["files"] = files;
        write_file_atomic(tmp / "manifest.json", manifest.dump(2) + "\n");
      },
      replace);
  files.insert(files.begin(), "manifest.json");
  return files;
}

} // namespace artimate::pipeline
