#pragma once
/// \file
/// \brief `audit`: the tetrahedral volume audit of a bundle or a configuration
/// (`artimate audit BUNDLE_OR_CONFIG [--frames ...] [--mode ...] --out DIR`).
///
/// The rest tongue is tetrahedralised (mesh::tetrahedralize()), its interior weighted
/// harmonically from the surface weights (rig::tet_weights()), and the animation audited in
/// every requested deformation mode (compare/audit.h). The output folder is written
/// atomically — it appears complete or not at all:
///
///     <out>/report.json          what was audited, the tet mesh, the comparison table
///     <out>/frames.csv           one row per audited frame and mode (compare::frames_csv)
///     <out>/volume_ratio.png     V/V0 over time per mode, segmentation marked (when plots)
///     <out>/j_histogram.png      J over every tet and frame of the first mode (when plots)
///     <out>/vtk/<mode>.pvd       time series of the chosen frames, ParaView opens it directly
///     <out>/vtk/<mode>/frame_<n>.vtu   tets with cell data J, dominant_bone, inverted and
///                                point data displacement (mm; positions in mm)
///     <out>/vtk/worst_<mode>.vtu the frame of smallest J (the worst inversion)

#include "compare/audit.h"
#include "core/progress.h"
#include "ema/segmentation.h"
#include "mesh/tetrahedralize.h"
#include "pipeline/compile.h"
#include "rig/export.h"
#include "rig/tet_weights.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace artimate::pipeline {

/// \brief What the audit starts from, whether a bundle or a configuration.
struct AuditInput {
  std::filesystem::path source; ///< the bundle folder or configuration file (for messages)
  std::string name;             ///< bundle name
  rig::SkinnedModel model;      ///< parts, weights, armature, animation (metres, model frame)
  int tongue_part = -1;         ///< the skinned part audited
  /// Rest positions of the virtual coils (#A×3, metres): where the volume correction keeps
  /// the surface still.
  Eigen::MatrixX3d anchors;
  std::optional<ema::Segmentation> segmentation; ///< marked on the V/V0 plot
  std::vector<std::string> warnings; ///< from loading (e.g. the production path's), passed on
};

/// \brief A bundle folder (pipeline/bundle_read.h) or a configuration (.toml, run through
/// produce() in memory) as an AuditInput. A path that is a folder is a bundle.
/// \throws IoError if the path does not exist; FormatError / InputError from the bundle
///         reader or the configuration; InputError when the bundle has no skinned part or
///         its tongue does not match its weights (vertex counts, naming both)
AuditInput load_audit_input(const std::filesystem::path& bundle_or_config,
                            const ProgressCallback& progress = {});

/// \brief The AuditInput of a production already in memory.
AuditInput audit_input(const Production& production, const std::filesystem::path& source);

/// \brief Parses a frame list: comma-separated items `N`, `A-B` (inclusive) or `A-B:S`
/// (step S); "" or "all" = every frame. Order kept, repeats dropped.
/// \param num_frames frames of the animation
/// \param what names the option in messages (e.g. "--frames")
/// \throws InputError naming `what`, the item and the valid range 0..num_frames−1
std::vector<std::size_t> parse_frame_list(std::string_view spec, std::size_t num_frames,
                                          std::string_view what = "frames");

struct AuditJobOptions {
  std::filesystem::path out_dir;  ///< the output folder (required); must not exist unless replace
  bool replace = false;           ///< replace an existing output folder (CLI --force)
  std::string frames;             ///< frames audited (parse_frame_list); "" = all
  std::string modes = "all";      ///< compare::parse_modes
  /// Audited frames written as .vtu: "auto" = at most 50 evenly spaced, "none", "all", or a
  /// frame list (each must be audited).
  std::string vtk_frames = "auto";
  std::string vtk_modes;          ///< modes written as VTK (compare::parse_modes); "" = the first
  bool plots = true;              ///< volume_ratio.png and j_histogram.png (needs a display)
  int num_threads = 0;            ///< audit threads; 0 = one per core
  mesh::TetrahedralizeOptions tetrahedralize; ///< TetGen quality and size
  rig::TetWeightsOptions weights;             ///< interior weights
  rig::VolumeCorrectionOptions correction;    ///< for corrected modes
};

struct AuditJobResult {
  std::filesystem::path out_dir;     ///< the folder written
  nlohmann::json report;             ///< report.json's content
  std::string summary;               ///< one screen for the CLI
  std::vector<std::string> files;    ///< written, relative to out_dir
  std::vector<std::string> warnings; ///< sentences for the user
  compare::VolumeAudit audit;        ///< the numbers
};

/// \brief Runs the audit on `input` and writes the output folder.
/// Every check runs before anything is written: options, frames, modes, the output folder,
/// the tongue (closed, not self-intersecting), TetGen, the weights.
/// \throws InputError (frames out of range naming the frame and the count, unknown modes,
///         weights that do not fit the tongue), TopologyError (open or self-intersecting
///         tongue, naming the faces), SolverError (TetGen), IoError (output exists without
///         replace, write failures); nothing is left half-written
AuditJobResult audit(const AuditInput& input, const AuditJobOptions& options,
                     const ProgressCallback& progress = {});

/// \brief load_audit_input() then audit().
AuditJobResult audit(const std::filesystem::path& bundle_or_config, const AuditJobOptions& options,
                     const ProgressCallback& progress = {});

} // namespace artimate::pipeline
