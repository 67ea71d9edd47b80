#pragma once
/// \file
/// \brief `mri-import`: an MRI volume (label map or intensity image) or an MRI-derived
/// surface in, clean static models out — closed, manifold, outward-oriented, free of
/// self-intersections, optionally remeshed to an edge length, in metres, in the file's
/// world frame — with a report.
///
/// Volume: read (mesh/mri_volume.h) → per label (or the threshold) an isosurface with
/// padding → largest component(s) → windowed-sinc smoothing → decimation → repair
/// (mesh/repair.h) → isotropic remeshing → final check → Hausdorff distances to the raw
/// isosurface (compare/hausdorff.h). Surface (.stl, .obj, .ply, .off, .vtp, .vtk): read in
/// the given or inferred unit → weld → repair → remeshing → check → Hausdorff to the input.

#include "core/progress.h"
#include "core/units.h"
#include "mesh/io.h"
#include "mesh/mri_volume.h"
#include "mesh/surface_mesh.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace artimate::pipeline {

struct MriImportOptions {
  std::vector<int> labels;         ///< label values, one part each (volumes: this or threshold)
  std::optional<double> threshold; ///< intensity iso-value, in the volume's value units
  mesh::ExtractOptions extract;    ///< padding, components, smoothing, decimation
  std::optional<double> edge_length_m; ///< isotropic remeshing target, metres; unset: none
  std::optional<LengthUnit> surface_unit; ///< unit of a surface file; inferred when unset
  mesh::ReadVolumeOptions volume;  ///< NIfTI transform choice, component
  bool compute_hausdorff = true;   ///< final mesh vs raw isosurface (or input surface)
  ProgressCallback progress;       ///< stage names and fractions; may be empty
};

/// \brief Wall time of one stage, seconds.
struct StageTime {
  std::string stage;
  double seconds = 0.0;
};

/// \brief One output model.
struct MriImportPart {
  std::string name;         ///< "label 3", "threshold 50" or the surface file's stem
  std::optional<int> label; ///< the label it came from, if any
  mesh::SurfaceMesh mesh;   ///< the clean model, metres, world frame
  nlohmann::json report;    ///< this part's entry of MriImportResult::report["parts"]
};

struct MriImportResult {
  std::vector<MriImportPart> parts; ///< one per label, or one
  /// Report: input, kind ("volume"/"surface"), volume geometry (dimensions, voxel size and
  /// origin in mm, direction, orientation source, qfac) or surface reading (format, unit,
  /// whether inferred, welded vertices), per part: component counts, repair, remeshing,
  /// check, vertices, faces, volume (mm³), area (mm²), genus, bounding box (mm), Hausdorff
  /// distances (mm) to the raw isosurface, and stage timings (s).
  nlohmann::json report;
  std::vector<StageTime> timings; ///< every stage of every part, in order
  std::vector<std::string> warnings;
};

/// \brief True if `input` will be read as a volume (a folder or a volume extension).
bool is_volume_input(const std::filesystem::path& input);

/// \brief Runs the import on a file (a volume, a DICOM folder or a surface).
/// \throws InputError for inconsistent options (a volume without labels or threshold, both,
/// a surface with labels, a non-positive edge length), and the errors of the readers,
/// extraction, repair and remeshing, each prefixed with the input path: IoError,
/// FormatError, InputError ("label 9 is absent ..."), TopologyError ("... cannot be
/// repaired ...")
MriImportResult mri_import(const std::filesystem::path& input, const MriImportOptions& options);

/// \brief The same on a volume in memory (name used in messages and the report).
MriImportResult mri_import_volume(const mesh::Volume& volume, const MriImportOptions& options);

/// \brief The same on a surface in memory, already in metres.
MriImportResult mri_import_surface(const mesh::SurfaceMesh& surface, const MriImportOptions& options);

/// \brief Where each part is written for the output path `out`: `out` itself for one
/// part, else `<stem>_label<N><ext>` (or `<stem>_<i><ext>`) beside it.
std::vector<std::filesystem::path> part_output_paths(const std::filesystem::path& out,
                                                     const MriImportResult& result);

/// \brief Writes every part (atomically each) with mesh::write_mesh.
/// \throws as mesh::write_mesh
void write_parts(const MriImportResult& result, const std::filesystem::path& out,
                 const mesh::WriteMeshOptions& options = {});

} // namespace artimate::pipeline
