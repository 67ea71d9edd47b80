#pragma once
/// \file
/// \brief The compile configuration (TOML): model parts, seeds, armature, EMA recording and
/// coil roles, preprocessing, targets and jaw, the IK solver, bone-heat weights, media and
/// outputs. Each section embeds the Options of the library stage it configures, so every
/// library option has a key; every key is documented in docs/configuration.md.
///
/// Relative paths in a configuration file are resolved against the file's folder, so a
/// configuration and its data can be moved together.

#include "core/units.h"
#include "ema/formats.h"
#include "ema/preprocess.h"
#include "ik/solver.h"
#include "ik/targets.h"
#include "rig/skinning.h"
#include "rig/volume_correction.h"
#include "rig/weights.h"

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace artimate::pipeline {

/// \brief How a model part moves.
enum class PartBinding {
  skinned, ///< deformed by the tongue armature (bone-heat weights)
  jaw,     ///< follows the jaw's rigid motion (mandible, lower teeth)
  fixed,   ///< static in the head-corrected frame (maxilla, upper teeth)
};
std::string to_string(PartBinding binding);
/// \brief "skinned" (or "tongue"), "jaw", "fixed" (or "static", "head") → the binding.
/// \throws InputError naming the value and the choices
PartBinding parse_part_binding(std::string_view name);

struct PartConfig {
  std::string name;             ///< "tongue", "mandible", ...
  std::filesystem::path file;   ///< mesh file (OBJ, PLY, STL, OFF, VTP)
  PartBinding binding = PartBinding::fixed;
};

/// \brief [model] and [[model.parts]].
struct ModelConfig {
  std::vector<PartConfig> parts;
  std::optional<LengthUnit> unit;       ///< unit of the mesh and seed files; unset = infer
  std::filesystem::path seeds;          ///< CSV: name,x,y,z[,role] in `unit` (default m)
  std::filesystem::path armature;       ///< GraphViz .dot
  rig::BoneHeatOptions bone_heat;       ///< [weights]: the tongue's automatic weights
};

/// \brief [ema] and [ema.node_coils]: the recording, which coil each armature node tracks,
/// and its preprocessing.
struct EmaConfig {
  std::filesystem::path file;
  std::optional<ema::Format> format;    ///< nullopt: detected from the content
  std::filesystem::path channel_names;  ///< optional names file or sensor-map CSV
  /// Armature node (seed) → coil channel; a node not listed tracks the coil of its own name.
  /// The jaw's seed is mapped the same way.
  std::map<std::string, std::string> node_coils;
  /// The coil on the lower incisors, whose motion moves the jaw; nullopt: none. Its seed is
  /// the seed mapped to it in node_coils, else the seed of the coil's name.
  std::optional<std::string> jaw_coil;
  /// Bad samples, gap repair, head correction (reference coils, against the reference frame),
  /// smoothing. Resampling comes from OutputConfig::frame_rate_hz.
  ema::PreprocessOptions preprocess = default_preprocess();
  static ema::PreprocessOptions default_preprocess();
};

/// \brief [ik] and [jaw]: the targets (reference frame, layout fit, target smoothing, jaw
/// model) and the solver.
struct IkConfig {
  ik::TargetOptions targets; ///< jaw_node is filled from EmaConfig::jaw_coil at compile time
  ik::SolveOptions solve;    ///< preserve_volume is [output].volume_preserving
  /// Orientation targets from the coils' axes (ik::AnimationOptions::orientation_weight_m),
  /// metres per unit direction difference; 0 = positions only.
  double orientation_weight_m = 0.0;
};

/// \brief [media].
struct MediaConfig {
  std::filesystem::path audio;          ///< optional .wav copied into the bundle
  std::filesystem::path segmentation;   ///< optional .lab / .TextGrid
};

/// \brief [output].
struct OutputConfig {
  std::filesystem::path dir;            ///< bundles go to <dir>/<name>/; empty = ./out
  double frame_rate_hz = 0.0;           ///< output frame rate; 0 = the recording's rate
  /// The method of the analysis outputs (virtual coils, tongue volume, VTK); model.dae and
  /// model.glb always carry LBS, the method both formats define.
  rig::SkinningMethod skinning = rig::SkinningMethod::lbs;
  /// Correct the skinned tongue's volume per frame (rig/volume_correction.h, anchored at the
  /// virtual coils): the analysis outputs use the corrected surface and model.glb carries
  /// the correction as two morph targets; model.dae stays uncorrected.
  bool volume_correction = false;
  rig::VolumeCorrectionOptions correction; ///< its mask radii and tolerance
  bool vtk = false;                     ///< also write vtk/ (.vtp per frame, .pvd)
  int vtk_every = 1;                    ///< VTK: every n-th output frame (0, n, 2n, ...), n ≥ 1
  std::vector<std::int64_t> vtk_frames; ///< VTK: these output frames only (overrides vtk_every)
};

struct Config {
  std::filesystem::path source; ///< the file it was read from (empty for built-in)
  std::string name = "default"; ///< bundle name: output goes to <output.dir>/<name>/
  ModelConfig model;
  EmaConfig ema;
  IkConfig ik;
  MediaConfig media;
  OutputConfig output;
};

/// \brief Parses TOML text. Relative paths are resolved against `file`'s folder.
/// \throws FormatError naming `file` and the line for TOML syntax errors, unknown keys,
///         wrong value types and out-of-range values.
Config parse_config(std::string_view text, const std::filesystem::path& file);
/// \brief Reads and parses a configuration file. \throws IoError, FormatError.
Config read_config(const std::filesystem::path& file);

/// \brief TOML text of `config`, every key with a comment; paths written relative to
/// `base` where they lie below it. parse_config(to_toml(c, dir), dir / "x.toml") == c.
std::string to_toml(const Config& config, const std::filesystem::path& base);

} // namespace artimate::pipeline
