#pragma once
/// \file
/// \brief `compile`: the production path (the 2012 paper's "model compiler"). An EMA
/// recording and a static model go in; a self-contained bundle comes out:
///
///     <out>/<name>/manifest.json        format version, units, rate, coils, parts, sources
///     <out>/<name>/model.dae            COLLADA 1.4.1, skinned + animated (LBS)
///     <out>/<name>/model.glb            glTF 2.0 binary, same content
///     <out>/<name>/segmentation.lab     when a segmentation was given
///     <out>/<name>/audio.wav            when audio was given
///     <out>/<name>/validation/coils.pos, targets.pos, virtual_coils.pos   (AG501 layout)
///     <out>/<name>/validation/report.json
///     <out>/<name>/vtk/<part>_<frame>.vtp, vtk/model.pvd   when asked (output.vtk)
///
/// Steps: read → mark bad samples → repair short gaps → head correction → smoothing →
/// resampling to the output rate → armature from the .dot and seeds → bone-heat weights →
/// targets (seeds moved by the coils' displacement from the reference frame; optionally
/// low-passed, [ik].target_smooth_hz) → IK per frame (warm start) → skinning (LBS or DQS for
/// the analysis) → trajectory fidelity and volume → export (always LBS). produce() runs all
/// of it in memory and returns a Production; compile() = produce() + write the bundle. The
/// bundle folder is written atomically: it appears complete or not at all.

#include "compare/report.h"
#include "core/progress.h"
#include "ema/segmentation.h"
#include "pipeline/config.h"
#include "rig/export.h"
#include "rig/skinning.h"
#include "rig/weights.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace artimate::pipeline {

/// \brief Point trajectories, frame-major: `[frame][column]`, metres, model frame
/// (x forward, y left, z up); a NaN position means "no sample" at that frame.
using Trajectories = std::vector<std::vector<Eigen::Vector3d>>;

/// \brief Everything the production path computes, in memory, before anything is written:
/// what compile() writes as the bundle, and what the volume audit (`artimate audit CONFIG`)
/// and other analyses start from without a bundle on disk.
///
/// Frames are the output frames (the recording after repair, head correction, smoothing and
/// resampling to the output rate): `model.animation.frames.size()` of them, and every
/// per-frame vector below has that length.
struct Production {
  std::string name; ///< the bundle name (Config::name)
  /// The exported model: parts at rest (metres, model frame, in Config::parts order), their
  /// weights (bone heat for the skinned part, jaw weights for jaw parts, nullopt for fixed
  /// parts), the armature at rest, the IK animation (one Pose per output frame,
  /// frame_rate_hz = the output rate, start_time_s = the time of frame 0 in the recording's
  /// clock) and the Jaw joint's rest position. Exactly what model.dae and model.glb carry.
  rig::SkinnedModel model;
  std::vector<PartBinding> part_bindings; ///< per part, as configured
  int tongue_part = -1;                   ///< index of the skinned part in model.parts
  /// Method of the analysis outputs: virtual coils, tongue volume and VTK (Config::skinning).
  /// The exports always use LBS.
  rig::SkinningMethod skinning = rig::SkinningMethod::lbs;

  /// Trajectory columns: the armature's tongue nodes that have a coil (armature node order),
  /// then the jaw seed when a jaw coil is configured. Names are node (seed) names.
  std::vector<std::string> coil_names;
  std::vector<std::string> coil_channels; ///< per column, the recording channel it comes from
  std::size_t num_tongue_coils = 0;        ///< the first columns that are IK targets
  /// The next columns: fixed armature nodes that have a coil. A fixed node cannot move, so
  /// its coil is no IK target; its virtual coil is compared with the measured coil only
  /// (report.json "fixed"). Their targets column holds the coil carried like a target.
  std::size_t num_fixed_coils = 0;
  /// Measured coils (repaired gaps left out, head-corrected, resampled) carried into the
  /// model frame like the targets (seed + R_ref · displacement) but not smoothed.
  Trajectories coils;
  Trajectories targets;       ///< IK targets (after optional target smoothing); jaw column: jaw seed moved by the jaw motion
  Trajectories virtual_coils; ///< the seeds carried by the skinning (method `skinning`)
  /// The seeds' skin weights (blended from the nearest tongue surface point) and rest
  /// positions ((#tongue + #fixed coils) × 3, metres) that make the virtual coils.
  rig::SkinWeights virtual_coil_weights;
  Eigen::MatrixX3d virtual_coil_rest;

  /// Per frame and tongue column: the IK residual |target − posed node|, metres (NaN when the
  /// frame had no target for that node), and whether it was reached (within 0.01 mm).
  std::vector<std::vector<double>> ik_residuals_m;
  std::vector<std::vector<bool>> ik_reached;
  /// Per output frame, seconds in the recording's clock: start_time_s + f / frame_rate_hz.
  std::vector<double> frame_times_s;
  double tongue_rest_volume_m3 = 0.0;   ///< surface volume of the rest tongue, m³
  std::vector<double> tongue_volumes_m3; ///< per frame, skinned with `skinning` (corrected when volume_corrected), m³

  /// Config::volume_correction: the analysis tongue of frame f is
  /// skin(rest) + α_f · (skin(rest + D) − skin(rest)) with D = volume_correction_morph and
  /// α_f = volume_correction_alpha_m[f] (method `skinning`); the virtual coils ride it.
  /// model.morph_targets then holds two targets on the tongue, "volume_correction_inflate"
  /// = s·D and "volume_correction_deflate" = −s·D (s = the largest |α|), weighted
  /// max(±α, 0)/s ∈ [0, 1] with the α solved under LBS, so model.glb replays the corrected
  /// tongue exactly in players that clamp morph weights to [0, 1] (Blender, game engines).
  bool volume_corrected = false;
  std::vector<double> volume_correction_alpha_m; ///< per frame, metres (0 where not converged)
  Eigen::MatrixX3d volume_correction_morph;      ///< #V×3 of the tongue, metres per unit α

  std::optional<ema::Segmentation> segmentation; ///< when Config::segmentation is set
  std::filesystem::path audio;                   ///< Config::audio (copied into the bundle)

  compare::ValidationReport validation; ///< trajectory fidelity, IK residuals, volume range
  nlohmann::json report;   ///< validation/report.json's content
  nlohmann::json manifest; ///< manifest.json's content, without the "files" list
  std::vector<std::string> warnings; ///< sentences for the user (unit inference, gaps, ...)
};

/// \brief "lbs" or "dqs" → the method.
/// \throws InputError naming `where` (e.g. the configuration file) and the value found
rig::SkinningMethod parse_skinning_method(const std::string& name, const std::string& where);

/// \brief Runs the production path on `config` in memory: reads and checks every input,
/// preprocesses the recording, builds the rig, solves IK per frame and measures fidelity and
/// volume. Writes nothing.
/// \throws InputError, FormatError, IoError, TopologyError with messages naming the file and
///         the place (unknown coil names, a seed missing for a node, a .dot that is not a
///         tree, a tongue that is not closed, an empty recording, an unknown skinning method,
///         VTK frames beyond the recording ...).
Production produce(const Config& config, const ProgressCallback& progress = {});

struct CompileOptions {
  bool replace = false; ///< replace an existing bundle folder (CLI --force)
  /// compile_default() only: edits the embedded default's configuration before it is
  /// compiled (the CLI's --vtk, --skinning, ... without a CONFIG); unset = as generated.
  std::function<void(Config&)> adjust_default;
};

struct CompileResult {
  std::filesystem::path bundle;       ///< the bundle folder
  nlohmann::json report;              ///< validation/report.json's content
  std::string summary;                ///< one screen for the CLI
  std::vector<std::string> warnings;  ///< sentences for the user (unit inference, gaps, ...)
  std::vector<std::string> files;     ///< paths written, relative to the bundle
};

/// \brief Runs the production path on `config`: produce(), then the bundle is written to
/// `<config.out_dir>/<config.name>/` (with `vtk/` when config.vtk).
/// \throws as produce(); IoError when the bundle folder exists and !options.replace (checked
///         before any work) or cannot be written.
CompileResult compile(const Config& config, const CompileOptions& options = {},
                      const ProgressCallback& progress = {});

/// \brief `artimate compile` with no arguments: generates the embedded default (the
/// project's model and a simulated session, see pipeline/example.h) in a temporary folder and
/// compiles it into `out_dir`/default/.
CompileResult compile_default(const std::filesystem::path& out_dir,
                              const CompileOptions& options = {},
                              const ProgressCallback& progress = {});

} // namespace artimate::pipeline
