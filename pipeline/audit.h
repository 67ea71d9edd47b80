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
#include "mesh/tetrahedralize.h"
#include "pipeline/bundle.h"
#include "pipeline/frames.h"
#include "pipeline/tongue_tets.h"
#include "rig/tet_weights.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace artimate::pipeline {

/// \brief A bundle folder (load_bundle()) or a configuration (.toml, run through produce()
/// in memory), as a Bundle. A path that is a folder is a bundle.
/// \throws IoError if the path does not exist; FormatError / InputError from the bundle
///         reader or the configuration
Bundle load_bundle_or_config(const std::filesystem::path& bundle_or_config,
                             const ProgressCallback& progress = {});

struct AuditJobOptions {
  std::filesystem::path out_dir;  ///< the output folder (required); must not exist unless replace
  bool replace = false;           ///< replace an existing output folder
  FrameSelection frames;          ///< frames audited (default all)
  std::vector<compare::AuditMode> modes = compare::parse_modes("all"); ///< at least one
  VtkFrameChoice vtk;             ///< audited frames written as .vtu
  /// Modes written as VTK (each must be audited); empty = the first of `modes`.
  std::vector<compare::AuditMode> vtk_modes;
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

/// \brief Runs the audit on the bundle's tongue and writes the output folder.
/// Every check runs before anything is written: options, frames, modes, the output folder,
/// the tongue (closed, not self-intersecting), TetGen, the weights. The corrected modes
/// anchor at the bundle's virtual coils (Bundle::virtual_coil_binding).
/// \throws InputError (frames out of range naming the frame and the count, modes not
///         audited, weights that do not fit the tongue), TopologyError (open or
///         self-intersecting tongue, naming the faces), SolverError (TetGen), IoError (output
///         exists without replace, write failures); nothing is left half-written
AuditJobResult audit(const Bundle& bundle, const AuditJobOptions& options,
                     const ProgressCallback& progress = {});

/// \brief load_bundle_or_config() then audit().
AuditJobResult audit(const std::filesystem::path& bundle_or_config, const AuditJobOptions& options,
                     const ProgressCallback& progress = {});

} // namespace artimate::pipeline
