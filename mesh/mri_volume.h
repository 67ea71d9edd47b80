#pragma once
/// \file
/// \brief MRI volumes and segmentations → surfaces: reading NIfTI, MetaImage, NRRD, VTK
/// image (.vti) and DICOM folders through VTK, and extracting label or threshold
/// isosurfaces (discrete flying edges / flying edges), with one-voxel padding, connected
/// component selection, windowed-sinc smoothing and decimation.
///
/// Volumes are placed in the world frame of their file: voxel index (i, j, k) maps to
/// `origin + direction · diag(spacing) · (i, j, k)` in metres (NIfTI: RAS+ scanner or
/// template space, from the sform or qform; MetaImage: Offset, ElementSpacing and
/// TransformMatrix; NRRD, .vti and DICOM: the origin and spacing VTK reads). VTK's messages
/// are kept off stderr; failures are explained in the exceptions.

#include "mesh/decimate.h"
#include "mesh/surface_mesh.h"

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace artimate::mesh {

enum class VolumeFormat { nifti, metaimage, nrrd, vti, dicom };

/// "nifti", "metaimage", "nrrd", "vti", "dicom".
std::string to_string(VolumeFormat format);

/// \brief A scalar volume on a regular grid, placed in the world frame.
struct Volume {
  std::string name;                                          ///< the file's stem
  Eigen::Vector3i dimensions = Eigen::Vector3i::Zero();      ///< voxels along i, j, k
  Eigen::Vector3d spacing = Eigen::Vector3d::Ones();         ///< metres along i, j, k (> 0)
  Eigen::Matrix3d direction = Eigen::Matrix3d::Identity();   ///< world unit vectors of i, j, k (columns)
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();          ///< world position of voxel (0,0,0), metres
  std::vector<float> values; ///< dimensions.prod() values, i fastest, then j, then k

  std::int64_t num_voxels() const {
    return std::int64_t(dimensions[0]) * dimensions[1] * dimensions[2];
  }
  /// Linear index of voxel (i, j, k).
  std::int64_t index(int i, int j, int k) const {
    return (std::int64_t(k) * dimensions[1] + j) * dimensions[0] + i;
  }
  float at(int i, int j, int k) const { return values[static_cast<std::size_t>(index(i, j, k))]; }
  /// The 3×3 linear part of the index → world map: direction · diag(spacing).
  Eigen::Matrix3d index_to_world_linear() const { return direction * spacing.asDiagonal(); }
  /// World position (metres) of a (fractional) voxel index.
  Eigen::Vector3d index_to_world(const Eigen::Vector3d& ijk) const {
    return origin + index_to_world_linear() * ijk;
  }
};

/// \brief Throws unless the volume is usable: positive dimensions, values.size() matching,
/// finite positive spacing, finite origin, a direction matrix with unit, linearly independent
/// columns (a rotation, a reflection, or the shear of an sform).
/// \throws InputError naming the volume and the offending field
void require_valid_volume(const Volume& volume);

/// How a NIfTI file's voxel → world transform is chosen.
enum class NiftiTransform {
  automatic, ///< sform when sform_code > 0, else qform when qform_code > 0, else pixdim only
  sform,     ///< the sform (error if sform_code is 0)
  qform,     ///< the qform (error if qform_code is 0)
  pixdim,    ///< spacing only, origin 0, no rotation (the Analyze 7.5 convention)
};

struct ReadVolumeOptions {
  std::optional<VolumeFormat> format; ///< force a format instead of the extension / content
  NiftiTransform nifti_transform = NiftiTransform::automatic;
  int component = 0; ///< which scalar component of a multi-component image to keep
};

struct ReadVolumeResult {
  Volume volume;
  VolumeFormat format = VolumeFormat::nifti;
  /// Where the placement came from: "sform", "qform", "pixdim" (NIfTI), "header"
  /// (MetaImage, NRRD, .vti) or "slices" (DICOM).
  std::string orientation_source;
  double qfac = 1.0;               ///< NIfTI qfac (−1: VTK reversed the slices), else 1
  std::string scalar_type;         ///< as stored: "unsigned char", "short", "float", ...
  int num_components = 1;          ///< scalar components in the file
  double file_unit_in_metres = 1e-3; ///< the unit of the file's lengths (mm for all of these)
  std::vector<std::string> warnings; ///< "<file>: ..." sentences for the user
};

/// \brief Format of a volume path: a folder is DICOM; else by extension (.nii, .nii.gz,
/// .hdr, .img → NIfTI; .mha, .mhd → MetaImage; .nrrd, .nhdr → NRRD; .vti; .dcm → DICOM
/// folder of the file).
/// \throws InputError for other extensions, naming the accepted ones
VolumeFormat volume_format_from_path(const std::filesystem::path& path);

/// \brief True if `path` names something read_volume() would try (a folder or a known
/// volume extension).
bool is_volume_path(const std::filesystem::path& path);

/// \brief Reads a volume into metres and the file's world frame.
///
/// NIfTI: VTK's reader reverses the slices when qfac = −1 and adjusts its qform/sform
/// matrices to match; the matrix chosen by options.nifti_transform is applied here, with
/// xyzt_units (mm when unset). A singular or non-finite orientation matrix is an error.
/// \param path a file, or a folder of DICOM slices
/// \throws IoError if the file or folder does not exist or cannot be read; FormatError
/// naming the file if it is empty, not an image of that format, has no voxels, or its
/// orientation matrix is singular; InputError for bad options
ReadVolumeResult read_volume(const std::filesystem::path& path, const ReadVolumeOptions& options = {});

/// \brief Options of the isosurface extraction (extract_label_surface(),
/// extract_threshold_surface()).
struct ExtractOptions {
  bool pad = true;          ///< one voxel of background around the volume, so surfaces close
  int keep_components = 1;  ///< keep the K largest components by enclosed volume; 0 keeps all
  int smooth_iterations = 20;   ///< windowed-sinc iterations; 0 disables smoothing
  double smooth_passband = 0.1; ///< windowed-sinc pass band in (0, 2]; lower is smoother
  std::optional<Eigen::Index> target_faces; ///< quadric decimation down to about this many faces
  /// The decimater (method and OpenMesh's guards; its target is target_faces), mesh/decimate.h.
  DecimateOptions decimation;
};

/// \brief One extracted surface and what the extraction did.
struct ExtractedSurface {
  SurfaceMesh mesh;  ///< smoothed and decimated, metres, world frame, outward (volume > 0)
  SurfaceMesh raw;   ///< the kept components' isosurface before smoothing and decimation
  int num_components = 0;          ///< components of the raw isosurface
  int num_components_kept = 0;     ///< components in `mesh`
  Eigen::Index num_voxels_inside = 0; ///< voxels with the label / at or above the threshold
  Eigen::Index num_raw_faces = 0;    ///< faces of the whole isosurface (all components)
  double seconds_isosurface = 0.0; ///< wall time of the stages, for reports and benchmarks
  double seconds_components = 0.0;
  double seconds_smoothing = 0.0;
  double seconds_decimation = 0.0;
  /// Why the decimation stopped, when it ran (OpenMesh's guards may stop it above the target).
  std::optional<DecimateStop> decimation_stop;
};

/// \brief Surface of the voxels whose value equals `label` (discrete flying edges; the
/// surface passes half-way between voxel centres).
/// \throws InputError if the volume is invalid or the options are out of range;
/// FormatError naming the volume ("label 7 is absent (labels present: 0, 1, 2)") if no voxel
/// has the label
ExtractedSurface extract_label_surface(const Volume& volume, int label,
                                       const ExtractOptions& options = {});

/// \brief Iso-surface of an intensity volume at `threshold` (flying edges), enclosing the
/// voxels at or above it.
/// \throws InputError for an invalid volume or options; FormatError naming the volume if no
/// voxel reaches the threshold or every voxel does (with the value range)
ExtractedSurface extract_threshold_surface(const Volume& volume, double threshold,
                                           const ExtractOptions& options = {});

/// \brief The distinct values of a label volume in increasing order (at most `max_count`).
std::vector<int> volume_labels(const Volume& volume, std::size_t max_count = 64);

} // namespace artimate::mesh
