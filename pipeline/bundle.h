#pragma once
/// \file
/// \brief `Bundle`: the one in-memory shape of Artimate's portable resource. produce()
/// (pipeline/compile.h) returns it, write_bundle() writes it, load_bundle() reads it back
/// into the same type, and audit, render, view, synthesis and the Python API work on it.
///
/// On disk (`<out>/<name>/`):
///
///     manifest.json        format version, units, rate, parts (binding, which is the
///                          tongue, its shape frame), coils (role, node, seed), sources,
///                          options, which skinning and correction each output carries
///     model.dae            COLLADA 1.4.1, skinned + animated (LBS)
///     model.glb            glTF 2.0 binary, same content, plus the morph targets
///     segmentation.lab     when a segmentation was given
///     audio.wav            when audio was given
///     validation/coils.pos, targets.pos, virtual_coils.pos   (AG501 layout, model frame)
///     validation/report.json   how the bundle was made (ProductionRecord)
///     vtk/<part>_<frame>.vtp, vtk/model.pvd   when asked
///
/// The bundle folder is written atomically: it appears complete or not at all.

#include "compare/report.h"
#include "compare/shape.h"
#include "core/trajectories.h"
#include "ema/preprocess.h"
#include "ema/segmentation.h"
#include "ik/targets.h"
#include "pipeline/config.h"
#include "rig/export.h"
#include "rig/skinning.h"
#include "rig/surface_points.h"
#include "rig/volume_correction.h"

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace artimate::pipeline {

/// \brief What a coil of the recording does in the bundle.
enum class CoilRole {
  tongue,    ///< drives an IK target
  fixed,     ///< on a fixed armature node: not driven, its virtual coil is compared only
  jaw,       ///< moves the jaw
  reference, ///< head-fixed, used for head correction
};
std::string to_string(CoilRole role); ///< "tongue", "fixed (not driven)", "jaw", "reference"

/// \brief One coil of the recording and what it is bound to.
struct CoilInfo {
  std::string channel;                ///< the recording's channel name
  std::string node;                   ///< the armature node / seed it tracks ("" for reference)
  CoilRole role = CoilRole::tongue;
  Eigen::Vector3d seed = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
};

/// \brief The frame the tongue's shape measures are taken in (compare/shape.h): recorded in
/// the manifest so that compile's vtk/, render, view and audit measure alike.
struct TongueFrame {
  compare::MidsagittalPlane plane; ///< fitted to the rest tongue (metres, model frame)
  double plane_fit_rms_m = 0.0;    ///< how symmetric the rest tongue is about it
  Eigen::Vector3d long_axis = Eigen::Vector3d::UnitX(); ///< root → tip (the armature's)
  /// The shape options that reproduce these measures.
  compare::ShapeOptions shape_options() const;
};

/// \brief A file the bundle was made from.
struct SourceFile {
  std::string role;   ///< "ema", "seeds", "armature", "part:<name>", "audio", "segmentation"
  std::string file;   ///< its file name
  std::string sha256; ///< of its bytes
};

/// \brief The volume correction's figures (rig/volume_correction.h), when it ran.
struct VolumeCorrectionRecord {
  rig::VolumeCorrectionOptions options;
  /// The solve under LBS, whose α model.glb's two morph targets carry.
  rig::VolumeCorrectionSummary solved;
  /// V/V0 of the analysis surface (method Bundle::skinning) without the correction; with it:
  /// ValidationReport::tongue_volume. Under DQS the LBS-solved α restore the volume to
  /// within the difference between the methods, not exactly.
  compare::VolumeSeriesStats analysis_before;
  double rmse_uncorrected_mm = 0.0; ///< virtual coils vs targets without the correction
  double rmse_corrected_mm = 0.0;   ///< and with it
};

/// \brief How the bundle was made: every stage's typed result. The writer turns it into
/// validation/report.json; a bundle loaded from disk has none (the file stays on disk).
struct ProductionRecord {
  Config config;                           ///< the configuration it was compiled from
  std::vector<SourceFile> sources;
  ema::PreprocessReport preprocessing;
  // Targets.
  std::int64_t missing_coil_samples = 0;
  std::optional<ik::LayoutFit> layout_fit;
  std::optional<ik::TargetSmoothing> target_smoothing;
  // IK.
  /// ik_residual_m[f][k]: |target − posed node| of tongue coil k at frame f, metres (NaN
  /// without a target); the IK's per-frame result behind validation.ik_residuals.
  std::vector<std::vector<double>> ik_residual_m;
  /// ik_angle_error_rad[f][k]: orientation error of tongue coil k at frame f (radians, NaN
  /// without an orientation target); ik_oriented[k]: coil k got orientation targets.
  std::vector<std::vector<double>> ik_angle_error_rad;
  std::vector<bool> ik_oriented;
  std::vector<std::string> ik_nodes; ///< the IK targets' nodes, in the order above
  std::int64_t unreached_targets = 0;
  std::int64_t frames_not_converged = 0;
  double mean_iterations = 0.0;
  int max_iterations = 0;
  // Bone heat.
  std::int64_t vertices_without_visible_bone = 0;
  int fallback_components = 0;
  // Fidelity and volume.
  compare::ValidationReport validation;    ///< virtual coils vs targets and coils, IK, volume
  std::optional<compare::TrajectoryComparison> fixed_vs_coils; ///< fixed nodes' virtual coils
  std::vector<double> tongue_volumes_m3;   ///< per frame, the analysis surface
  std::optional<VolumeCorrectionRecord> volume_correction;
};

/// \brief A bundle in memory.
struct Bundle {
  std::string name;
  /// Parts at rest (metres, model frame), per-part weights (nullopt for fixed parts),
  /// armature, the IK animation (LBS, as exported; start_time_s on the recording's clock),
  /// the Jaw joint and morph targets (e.g. the volume correction) — what model.glb holds.
  rig::SkinnedModel model;
  std::vector<PartBinding> bindings; ///< per part
  int tongue_part = -1;              ///< the skinned part
  TongueFrame tongue_frame;
  /// Method of the analysis outputs (virtual coils, tongue volume, vtk/); exports are LBS.
  rig::SkinningMethod skinning = rig::SkinningMethod::lbs;

  /// Every coil of the recording, in the manifest's order: tongue, fixed, jaw, reference.
  std::vector<CoilInfo> coils_info;
  /// Trajectories (metres, model frame), one point per tongue coil, then per fixed coil,
  /// then the jaw coil when there is one, named by node, at the animation's frames.
  PointTrajectories coils;         ///< measured coils (repaired gaps left out), unsmoothed
  PointTrajectories targets;       ///< IK targets; jaw point: the jaw seed moved by the jaw
  PointTrajectories virtual_coils; ///< the seeds carried by the skinning (method `skinning`)
  /// The seeds of the tongue and fixed coils bound to the rest tongue surface (the virtual
  /// coils' weights and rest positions; the volume correction's anchors).
  rig::SurfacePointBinding virtual_coil_binding;

  std::optional<ema::Segmentation> segmentation;
  /// A .wav file (copied as audio.wav), or an MVIEW .mat session whose AUDIO channel
  /// write_bundle() writes as audio.wav (float32); empty: none.
  std::filesystem::path audio;
  std::optional<ProductionRecord> production; ///< set by produce(), not by load_bundle()
  std::vector<std::string> warnings; ///< sentences for the user (unit inference, gaps, ...)

  std::filesystem::path dir;         ///< the folder it was loaded from (empty: produced)
  std::vector<std::string> files;    ///< the files the manifest lists (loaded bundles)

  std::int64_t num_frames() const { return static_cast<std::int64_t>(model.animation.frames.size()); }
  double frame_rate_hz() const { return model.animation.frame_rate_hz; }
  /// Time of frame f on the recording's clock: start_time_s + f / rate, seconds.
  double time_s(std::int64_t f) const { return model.animation.start_time_s + double(f) / frame_rate_hz(); }
  const mesh::SurfaceMesh& tongue() const;
  /// What names the bundle in messages: its folder, else its configuration, else its name.
  std::string where() const;
};

/// \brief Which frames `vtk/` holds: every `every`-th frame from 0, or the listed ones.
struct VtkOutput {
  std::vector<std::int64_t> frames; ///< output frames, ascending, each in range
  bool share_static_parts = false;  ///< fixed parts once as `<part>.vtp` (valid ParaView usage)
  bool float32 = true;              ///< Float32 positions and arrays (±1e-5 mm at 100 mm)
  int threads = 0;                  ///< frames written in parallel; 0 = one per core
};

struct BundleWriteOptions {
  bool replace = false;            ///< replace an existing bundle folder
  std::optional<VtkOutput> vtk;    ///< write vtk/ when set
};

/// \brief Writes the bundle folder atomically (temporary folder + rename).
/// \returns the files written, relative to `dir` ('/' separated)
/// \throws IoError if `dir` exists and !options.replace, or on write failures; InputError
///         when the model cannot be exported (rig::require_valid_model) or a VTK frame is out
///         of range
std::vector<std::string> write_bundle(const Bundle& bundle, const std::filesystem::path& dir,
                                      const BundleWriteOptions& options = {},
                                      const ProgressCallback& progress = {});

/// \brief Writes vtk/'s files for `bundle` into `dir` (which must exist): one `.vtp` per
/// frame and part (`<part>_<frame, 6 digits>.vtp`, millimetres) and `model.pvd`.
///
/// Parts are posed with rig::Poser (morph targets applied) by the bundle's analysis
/// method. Point data of every part: `displacement_mm`; the tongue also gets the shape
/// measures of compare/shape.h in the bundle's TongueFrame — `asymmetry_mm`,
/// `groove_depth_mm`, `mean_curvature` (1/mm) — and `displacement_vector_mm`. Field data:
/// `unit` = "mm" and `TimeValue` = the frame's time in seconds.
/// \returns the files written, relative to `dir`, the .pvd last
std::vector<std::string> write_vtk_series(const Bundle& bundle, const VtkOutput& output,
                                          const std::filesystem::path& dir);

struct LoadBundleOptions {
  bool read_validation = true;   ///< read validation/*.pos (false: trajectories left empty)
  bool read_segmentation = true; ///< read segmentation.lab when present
};

/// \brief Loads the bundle in `dir` into a Bundle (production stays nullopt).
///
/// manifest.json must say `"format": "artimate-bundle"`, `"format_version"` 1 or 2, units
/// `{"length": "m", "time": "s"}` and a finite `frame_rate_hz` > 0 equal to model.glb's
/// (and `num_frames`, when given, its frame count). Version 2 manifests name the tongue
/// part, its shape frame and the coils' seeds; for version 1 they are derived as compile
/// derives them (the part with binding "skinned"; the plane fitted to the rest tongue and
/// the armature's long axis; the seeds at the moving bones' tails).
/// \throws IoError if `dir` is not a folder or manifest.json / model.glb is missing or
///         unreadable; FormatError naming the file and what is wrong with it
Bundle load_bundle(const std::filesystem::path& dir, const LoadBundleOptions& options = {});

} // namespace artimate::pipeline
