#pragma once
/// \file
/// \brief Loading a bundle folder written by compile() (layout in pipeline/compile.h) back
/// into memory: for the viewer, the renderer, the volume audit and synthesis.

#include "ema/recording.h"
#include "ema/segmentation.h"
#include "rig/export.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace artimate::pipeline {

/// \brief A bundle as loaded: the validated manifest, the model and the optional files.
struct LoadedBundle {
  std::filesystem::path dir;  ///< the bundle folder as given
  nlohmann::json manifest;    ///< manifest.json as read (validated, see load_bundle())
  std::string name;           ///< manifest "name"
  double frame_rate_hz = 0.0; ///< manifest "frame_rate_hz" (= model.animation.frame_rate_hz)
  std::int64_t num_frames = 0; ///< = model.animation.frames.size()
  /// model.glb (rig/gltf_read.h): parts (metres, model frame, rest pose), weights, armature,
  /// animation (LBS, as exported) and the Jaw joint head.
  rig::SkinnedModel model;
  std::optional<ema::Segmentation> segmentation;  ///< segmentation.lab, when present
  std::optional<ema::Recording> coils;            ///< validation/coils.pos (metres, model frame)
  std::optional<ema::Recording> targets;          ///< validation/targets.pos
  std::optional<ema::Recording> virtual_coils;    ///< validation/virtual_coils.pos
  std::optional<nlohmann::json> report;           ///< validation/report.json, when present
  std::optional<std::filesystem::path> audio;     ///< audio.wav, when present
  std::optional<std::filesystem::path> vtk_series; ///< the .pvd in vtk/, when present
};

struct LoadBundleOptions {
  bool read_validation = true; ///< read validation/*.pos and report.json (false: leave unset)
  bool read_segmentation = true; ///< read segmentation.lab when present
};

/// \brief Loads the bundle in `dir`.
///
/// manifest.json must say `"format": "artimate-bundle"`, `"format_version": 1`, units
/// `{"length": "m", "time": "s"}` and a finite `frame_rate_hz` > 0 that equals model.glb's
/// frame rate (and `num_frames`, when given, its frame count). Optional files are read
/// when they exist: segmentation.lab (ema/segmentation.h), validation/*.pos (ema/read.h,
/// AG501 layout), validation/report.json, audio.wav and vtk/*.pvd (their paths only;
/// when vtk/ holds several .pvd files the first in name order).
/// \throws IoError if `dir` is not a folder or a required file (manifest.json, model.glb)
///         is missing or unreadable; FormatError naming the file (manifest.json, model.glb,
///         a .pos, the .lab, report.json) and what is wrong with it; nothing is returned
///         partially.
LoadedBundle load_bundle(const std::filesystem::path& dir, const LoadBundleOptions& options = {});

} // namespace artimate::pipeline
