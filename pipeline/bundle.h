#pragma once
/// \file
/// \brief The bundle: the portable resource `compile` produces (layout in pipeline/compile.h).

#include "ema/recording.h"
#include "ema/segmentation.h"
#include "mesh/surface_mesh.h"
#include "rig/export.h"
#include "rig/skinning.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace artimate::pipeline {

/// \brief What `vtk/` holds: one `.vtp` per chosen output frame of every part
/// (`vtk/<part>_<frame, 6 digits>.vtp`, positions in millimetres) and `vtk/model.pvd`, the
/// time series binding them to the frame times (seconds) with one ParaView part per part.
struct VtkSeriesOptions {
  std::vector<std::int64_t> frames;   ///< output frames to write, ascending, each in range
  std::vector<double> frame_times_s;  ///< per output frame (all frames), seconds
  rig::SkinningMethod skinning = rig::SkinningMethod::lbs; ///< how the parts are posed
  int tongue_part = -1;               ///< the part that gets the tongue's shape arrays; −1 none
  /// Called with (part, output frame, posed vertices) after a part is posed and before its
  /// arrays are computed, e.g. the tongue's volume correction; it must be safe to call
  /// concurrently for different frames. Empty = the skinned vertices as they are.
  std::function<void(std::size_t, std::int64_t, Eigen::MatrixX3d&)> adjust_posed;
  /// Write a part without weights (a fixed part: it never moves) once, as `<part>.vtp`
  /// without TimeValue, and reference that file from every timestep of model.pvd (valid
  /// ParaView usage); adjust_posed is then called once for it, with the first frame.
  bool share_static_parts = false;
  /// Float32 positions and point arrays, Int32 connectivity (viz::VtkWriteOptions::float32):
  /// about half the bytes; positions within 1e-5 mm of a 100 mm model.
  bool float32 = true;
  int threads = 0; ///< frames written in parallel by this many threads; 0 = one per core
};

/// \brief Everything a bundle holds, in memory.
struct BundleContent {
  std::string name;
  /// Parts at rest (metres), per-part weights (nullopt for fixed parts), armature, animation
  /// and Jaw joint: written as model.dae and model.glb (LBS).
  rig::SkinnedModel model;
  std::vector<std::string> part_bindings; ///< "skinned", "jaw", "fixed" per part
  ema::Recording coils;          ///< measured coils, model frame
  ema::Recording targets;        ///< IK targets, model frame
  ema::Recording virtual_coils;  ///< skinned surface points at the seeds
  std::filesystem::path audio;   ///< copied as audio.wav when set
  std::optional<ema::Segmentation> segmentation; ///< written as segmentation.lab
  std::optional<VtkSeriesOptions> vtk; ///< write vtk/ when set
  nlohmann::json manifest;       ///< manifest.json (the writer adds the file list)
  nlohmann::json report;         ///< validation/report.json
};

/// \brief Writes the bundle folder atomically (temporary folder + rename).
/// \returns the files written, relative to `dir` ('/' separated)
/// \throws IoError if `dir` exists and !replace, or on write failures; InputError when the
///         model cannot be exported (rig::require_valid_model) or a VTK frame is out of range
std::vector<std::string> write_bundle(const BundleContent& bundle, const std::filesystem::path& dir,
                                      bool replace);

/// \brief Writes the VTK series of `model` into `dir` (which must exist): the files of
/// VtkSeriesOptions, `vtk/` left out (the caller passes `<bundle>/vtk`).
///
/// Point data of every part: `displacement_mm` (distance of each vertex from its rest
/// position, mm). The tongue part (options.tongue_part) also gets the shape measures of
/// compare/shape.h — `asymmetry_mm`, `groove_depth_mm`, `mean_curvature` (1/mm), with the
/// midsagittal plane fitted to the rest tongue and the long axis from the armature's root to
/// its farthest bone tail — and `displacement_vector_mm` (3 components). Field data: `unit` =
/// "mm" and `TimeValue` = the frame's time in seconds.
/// \returns the files written, relative to `dir`, the .pvd last
/// \throws InputError when a frame is out of range, frame_times_s does not have one time
///         per animation frame or the tongue's shape reference cannot be built
///         (compare::ShapeReference); IoError on write failures
std::vector<std::string> write_vtk_series(const rig::SkinnedModel& model,
                                          const VtkSeriesOptions& options,
                                          const std::filesystem::path& dir);

} // namespace artimate::pipeline
