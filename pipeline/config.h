#pragma once
/// \file
/// \brief The compile configuration (TOML): model parts, seeds, armature, EMA recording and
/// coil roles, preprocessing, and outputs. Every key is documented in docs/configuration.md.
///
/// Relative paths in a configuration file are resolved against the file's folder, so a
/// configuration and its data can be moved together.

#include "core/units.h"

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

struct PartConfig {
  std::string name;             ///< "tongue", "mandible", ...
  std::filesystem::path file;   ///< mesh file (OBJ, PLY, STL, OFF, VTP)
  PartBinding binding = PartBinding::fixed;
};

struct Config {
  std::filesystem::path source; ///< the file it was read from (empty for built-in)
  std::string name = "default"; ///< bundle name: output goes to <out_dir>/<name>/

  // [model]
  std::vector<PartConfig> parts;
  std::optional<LengthUnit> model_unit; ///< unit of the mesh and seed files; unset = infer
  std::filesystem::path seeds;          ///< CSV: name,x,y,z[,role] in model_unit (default m)
  std::filesystem::path armature;       ///< GraphViz .dot

  // [ema]
  std::filesystem::path ema_file;
  std::string ema_format = "auto";      ///< "auto" or a format name (ag500, ag501, est, ndi, csv)
  std::filesystem::path channel_names;  ///< optional names file or sensor-map CSV
  std::vector<std::string> reference_coils; ///< ≥ 3 for head correction; empty = none
  std::string jaw_coil;                 ///< coil that moves with the lower incisors; "" = none
  std::map<std::string, std::string> node_coils; ///< armature node → coil; unlisted = same name
  int reference_frame = 0;              ///< frame whose coil layout is the rest layout
  bool fit_layout = false;              ///< fit the rest coil layout to the seeds rigidly first
  bool repair = true;                   ///< interpolate short gaps
  double max_gap_s = 0.05;              ///< longest gap to interpolate, seconds
  double max_rms = 0.0;                 ///< samples with RMS above this are bad; 0 = no check
  double smooth_hz = 0.0;               ///< zero-phase low-pass cutoff, Hz; 0 = off

  // [ik]
  /// Zero-phase Butterworth low-pass of the IK targets at the output rate (after head
  /// correction, resampling and the layout fit), Hz; 0 = off. See docs/configuration.md.
  double target_smooth_hz = 0.0;

  // [media]
  std::filesystem::path audio;          ///< optional .wav copied into the bundle
  std::filesystem::path segmentation;   ///< optional .lab / .TextGrid

  // [output]
  std::filesystem::path out_dir;        ///< bundles go to <out_dir>/<name>/; empty = ./out
  double frame_rate_hz = 0.0;           ///< output frame rate; 0 = the recording's rate
  /// "lbs" or "dqs": the method of the analysis outputs (virtual coils, tongue volume, VTK);
  /// model.dae and model.glb always carry LBS, the method both formats define.
  std::string skinning = "lbs";
  bool volume_preserving = true;        ///< bones keep their volume when they stretch
  /// Correct the skinned tongue's volume per frame (rig/volume_correction.h, anchored at the
  /// virtual coils): the analysis outputs use the corrected surface and model.glb carries
  /// the correction as a morph target; model.dae stays uncorrected.
  bool volume_correction = false;
  bool vtk = false;                     ///< also write vtk/ (.vtp per frame, .pvd)
  int vtk_every = 1;                    ///< VTK: every n-th output frame (0, n, 2n, ...), n ≥ 1
  std::vector<std::int64_t> vtk_frames; ///< VTK: these output frames only (overrides vtk_every)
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
