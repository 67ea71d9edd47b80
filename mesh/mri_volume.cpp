// Volumes through VTK's image readers; isosurfaces through VTK's (discrete) flying edges,
// smoothing and decimation. See mesh/mri_volume.h.
#include "mesh/mri_volume.h"

#include "core/error.h"
#include "core/file_io.h"
#include "core/text.h"
#include "mesh/decimate.h"
#include "mesh/measures.h"
#include "mesh/volume_header.h"
#include "mesh/vtk_detail.h"

#include <vtkCellArray.h>
#include <vtkDICOMImageReader.h>
#include <vtkDataArray.h>
#include <vtkDiscreteFlyingEdges3D.h>
#include <vtkFlyingEdges3D.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkMatrix3x3.h>
#include <vtkMatrix4x4.h>
#include <vtkMetaImageReader.h>
#include <vtkNIFTIImageHeader.h>
#include <vtkNIFTIImageReader.h>
#include <vtkNew.h>
#include <vtkNrrdReader.h>
#include <vtkObject.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkType.h>
#include <vtkWindowedSincPolyDataFilter.h>
#include <vtkXMLImageDataReader.h>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numeric>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace artimate::mesh {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

using detail::SilentVtk;
using detail::from_polydata;
using detail::to_polydata;

std::string format_g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// ---- reading -------------------------------------------------------------------------------

/// Copies component `component` of VTK scalars into floats.
template <class T>
void copy_component(const T* data, std::int64_t n, int num_components, int component,
                    std::vector<float>& out) {
  out.resize(static_cast<std::size_t>(n));
  for (std::int64_t i = 0; i < n; ++i) {
    out[static_cast<std::size_t>(i)] = static_cast<float>(data[i * num_components + component]);
  }
}

/// The image's voxels and placement (VTK data coordinates: origin + D · (spacing ⊙ ijk)).
/// `pre` maps VTK data coordinates to world (file units) before the unit conversion.
Volume volume_from_image(vtkImageData* image, const std::filesystem::path& file, int component,
                         const Eigen::Matrix4d& pre, double unit_m, ReadVolumeResult& result,
                         const std::optional<Eigen::Matrix3d>& direction = std::nullopt) {
  int dims[3];
  image->GetDimensions(dims);
  vtkDataArray* scalars = image->GetPointData() ? image->GetPointData()->GetScalars() : nullptr;
  if (dims[0] <= 0 || dims[1] <= 0 || dims[2] <= 0 || scalars == nullptr ||
      scalars->GetNumberOfTuples() != vtkIdType(dims[0]) * dims[1] * dims[2]) {
    throw FormatError(file, "no voxels could be read (not a readable " +
                                to_string(result.format) + " image, or the data is missing)");
  }
  const int nc = scalars->GetNumberOfComponents();
  result.num_components = nc;
  result.scalar_type = scalars->GetDataTypeAsString();
  if (component < 0 || component >= nc) {
    throw InputError(file.string() + ": component " + std::to_string(component) +
                     " requested, the image has " + std::to_string(nc));
  }
  Volume v;
  v.name = file.filename().string();
  v.dimensions = Eigen::Vector3i(dims[0], dims[1], dims[2]);
  const std::int64_t n = v.num_voxels();
  switch (scalars->GetDataType()) {
    vtkTemplateMacro(copy_component(static_cast<const VTK_TT*>(scalars->GetVoidPointer(0)), n, nc,
                                    component, v.values));
  default:
    throw FormatError(file, std::string("unsupported voxel type ") + result.scalar_type);
  }
  for (std::size_t i = 0; i < v.values.size(); ++i) {
    if (!std::isfinite(v.values[i])) {
      const Eigen::Vector3i ijk(int(i % std::size_t(dims[0])),
                                int((i / std::size_t(dims[0])) % std::size_t(dims[1])),
                                int(i / (std::size_t(dims[0]) * std::size_t(dims[1]))));
      throw FormatError(file, "voxel (" + std::to_string(ijk[0]) + ", " + std::to_string(ijk[1]) +
                                  ", " + std::to_string(ijk[2]) + ") is not finite");
    }
  }

  double spacing[3];
  double origin[3];
  int extent[6];
  image->GetSpacing(spacing);
  image->GetOrigin(origin);
  image->GetExtent(extent);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if (direction) {
    d = *direction;
  } else if (vtkMatrix3x3* dm = image->GetDirectionMatrix()) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        d(r, c) = dm->GetElement(r, c);
      }
    }
  }
  // VTK data coordinates of index (i, j, k): origin + D · (spacing ⊙ (extent_min + ijk)).
  const Eigen::Vector3d s(spacing[0], spacing[1], spacing[2]);
  const Eigen::Vector3d e0(extent[0], extent[2], extent[4]);
  const Eigen::Matrix3d lin = pre.topLeftCorner<3, 3>() * d * s.asDiagonal();
  const Eigen::Vector3d off =
      pre.topLeftCorner<3, 3>() * (Eigen::Vector3d(origin[0], origin[1], origin[2]) +
                                   d * s.cwiseProduct(e0)) +
      pre.topRightCorner<3, 1>();
  if (!lin.allFinite() || !off.allFinite()) {
    throw FormatError(file, "the voxel-to-world transform is not finite");
  }
  const double det = lin.determinant();
  const double scale = lin.colwise().norm().prod();
  if (!(scale > 0) || !(std::abs(det) > 1e-6 * scale)) {
    throw FormatError(file, "the orientation matrix (" + result.orientation_source +
                                ") is singular: determinant " + format_g(det) +
                                " of the voxel-to-world matrix");
  }
  for (int c = 0; c < 3; ++c) {
    const double len = lin.col(c).norm();
    v.spacing[c] = len * unit_m;
    v.direction.col(c) = lin.col(c) / len;
  }
  v.origin = off * unit_m;
  return v;
}

double nifti_unit_in_metres(int xyzt_units, const std::filesystem::path& file,
                            std::vector<std::string>& warnings) {
  switch (xyzt_units & 0x07) {
  case 1: return 1.0;  // NIFTI_UNITS_METER
  case 2: return 1e-3; // NIFTI_UNITS_MM
  case 3: return 1e-6; // NIFTI_UNITS_MICRON
  default:
    warnings.push_back(file.string() + ": no spatial unit in the header (xyzt_units " +
                       std::to_string(xyzt_units) + "); millimetres assumed");
    return 1e-3;
  }
}

Eigen::Matrix4d to_eigen(vtkMatrix4x4* m) {
  Eigen::Matrix4d out;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      out(r, c) = m->GetElement(r, c);
    }
  }
  return out;
}

ReadVolumeResult read_nifti(const std::filesystem::path& file, const ReadVolumeOptions& options) {
  ReadVolumeResult result;
  result.format = VolumeFormat::nifti;
  SilentVtk silent;
  vtkNew<vtkNIFTIImageReader> reader;
  if (!reader->CanReadFile(file.string().c_str())) {
    throw FormatError(file, "not a NIfTI-1/2 or Analyze 7.5 file (no valid header)");
  }
  reader->SetFileName(file.string().c_str());
  reader->Update();
  if (reader->GetErrorCode() != 0) {
    throw FormatError(file, "VTK's NIfTI reader failed (truncated or corrupted voxel data?)");
  }
  vtkNIFTIImageHeader* header = reader->GetNIFTIHeader();
  result.qfac = reader->GetQFac();
  const int sform_code = header ? header->GetSFormCode() : 0;
  const int qform_code = header ? header->GetQFormCode() : 0;
  Eigen::Matrix4d pre = Eigen::Matrix4d::Identity();
  NiftiTransform choice = options.nifti_transform;
  if (choice == NiftiTransform::automatic) {
    choice = sform_code > 0   ? NiftiTransform::sform
             : qform_code > 0 ? NiftiTransform::qform
                              : NiftiTransform::pixdim;
  }
  switch (choice) {
  case NiftiTransform::sform:
    if (sform_code <= 0 || reader->GetSFormMatrix() == nullptr) {
      throw FormatError(file, "no sform in the header (sform_code 0)");
    }
    pre = to_eigen(reader->GetSFormMatrix());
    result.orientation_source = "sform";
    break;
  case NiftiTransform::qform:
    if (qform_code <= 0 || reader->GetQFormMatrix() == nullptr) {
      throw FormatError(file, "no qform in the header (qform_code 0)");
    }
    pre = to_eigen(reader->GetQFormMatrix());
    result.orientation_source = "qform";
    break;
  default:
    result.orientation_source = "pixdim";
    break;
  }
  const double unit = nifti_unit_in_metres(header ? header->GetXYZTUnits() : 0, file, result.warnings);
  result.file_unit_in_metres = unit;
  result.volume = volume_from_image(reader->GetOutput(), file, options.component, pre, unit, result);
  const double slope = reader->GetRescaleSlope();
  const double inter = reader->GetRescaleIntercept();
  if (std::isfinite(slope) && std::isfinite(inter) && slope != 0.0 && (slope != 1.0 || inter != 0.0)) {
    for (float& x : result.volume.values) {
      x = static_cast<float>(x * slope + inter);
    }
  }
  return result;
}

/// MetaImage headers may carry a TransformMatrix (axis directions, one axis per triple),
/// which VTK 9.1's reader ignores.
std::optional<Eigen::Matrix3d> metaimage_transform(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::string line;
  for (int n = 0; n < 64 && std::getline(in, line); ++n) {
    const auto eq = line.find('=');
    if (eq == std::string::npos) {
      continue;
    }
    const std::string key = std::string(trim(std::string_view(line).substr(0, eq)));
    if (key == "ElementDataFile") {
      break;
    }
    if (key != "TransformMatrix" && key != "Rotation" && key != "Orientation") {
      continue;
    }
    const auto fields = split_whitespace(std::string_view(line).substr(eq + 1));
    if (fields.size() != 9) {
      throw FormatError::at_line(file, n + 1, key + " has " + std::to_string(fields.size()) +
                                                  " values, expected 9");
    }
    Eigen::Matrix3d m;
    for (int i = 0; i < 9; ++i) {
      m(i % 3, i / 3) = parse_double_or_throw(fields[static_cast<std::size_t>(i)], file, n + 1, key);
    }
    return m;
  }
  return std::nullopt;
}

ReadVolumeResult read_with_vtk(const std::filesystem::path& file, VolumeFormat format,
                               const ReadVolumeOptions& options) {
  ReadVolumeResult result;
  result.format = format;
  result.orientation_source = format == VolumeFormat::dicom ? "slices" : "header";
  Eigen::Matrix4d pre = Eigen::Matrix4d::Identity();
  std::optional<Eigen::Matrix3d> direction;
  SilentVtk silent;
  vtkSmartPointer<vtkImageData> image;
  auto run = [&](auto reader, bool ok, const std::string& what) {
    if (!ok) {
      throw FormatError(file, "not a " + what + " file (VTK's reader does not recognise it)");
    }
    reader->Update();
    if (reader->GetErrorCode() != 0) {
      throw FormatError(file, "VTK's " + what + " reader failed (truncated or corrupted data?)");
    }
    image = reader->GetOutput();
  };
  switch (format) {
  case VolumeFormat::metaimage: {
    auto reader = vtkSmartPointer<vtkMetaImageReader>::New();
    const bool ok = reader->CanReadFile(file.string().c_str()) != 0;
    reader->SetFileName(file.string().c_str());
    if (ok) {
      // Offset is the world position of the first voxel; the matrix turns the grid only.
      direction = metaimage_transform(file);
    }
    run(reader, ok, "MetaImage");
    break;
  }
  case VolumeFormat::nrrd: {
    auto reader = vtkSmartPointer<vtkNrrdReader>::New();
    const bool ok = reader->CanReadFile(file.string().c_str()) != 0;
    reader->SetFileName(file.string().c_str());
    run(reader, ok, "NRRD");
    break;
  }
  case VolumeFormat::vti: {
    auto reader = vtkSmartPointer<vtkXMLImageDataReader>::New();
    const bool ok = reader->CanReadFile(file.string().c_str()) != 0;
    reader->SetFileName(file.string().c_str());
    run(reader, ok, "VTK image (.vti)");
    break;
  }
  case VolumeFormat::dicom: {
    auto reader = vtkSmartPointer<vtkDICOMImageReader>::New();
    reader->SetDirectoryName(file.string().c_str());
    run(reader, true, "DICOM");
    result.warnings.push_back(file.string() +
                              ": DICOM slice orientation (ImageOrientationPatient) is not "
                              "applied; the volume is placed axis-aligned at the first slice");
    break;
  }
  case VolumeFormat::nifti: break;
  }
  result.volume = volume_from_image(image, file, options.component, pre, 1e-3, result, direction);
  return result;
}

// ---- extraction ----------------------------------------------------------------------------

/// Keeps the given faces and the vertices they use (in their original order).
SurfaceMesh subset(const SurfaceMesh& mesh, const std::vector<Eigen::Index>& faces) {
  std::vector<int> remap(static_cast<std::size_t>(mesh.num_vertices()), -1);
  for (Eigen::Index f : faces) {
    for (int k = 0; k < 3; ++k) {
      remap[static_cast<std::size_t>(mesh.faces(f, k))] = 0;
    }
  }
  int next = 0;
  for (int& r : remap) {
    if (r == 0) {
      r = next++;
    }
  }
  SurfaceMesh out;
  out.name = mesh.name;
  out.vertices.resize(next, 3);
  for (Eigen::Index v = 0; v < mesh.num_vertices(); ++v) {
    if (remap[static_cast<std::size_t>(v)] >= 0) {
      out.vertices.row(remap[static_cast<std::size_t>(v)]) = mesh.vertices.row(v);
    }
  }
  out.faces.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t i = 0; i < faces.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      out.faces(static_cast<Eigen::Index>(i), k) =
          remap[static_cast<std::size_t>(mesh.faces(faces[i], k))];
    }
  }
  return out;
}

/// Maps local points (VTK's spacing-scaled index space, padding removed) to world metres and
/// makes the enclosed volume positive (the direction matrix may be a reflection).
void place_in_world(SurfaceMesh& m, const Volume& volume) {
  const Eigen::Matrix3d& d = volume.direction;
  for (Eigen::Index v = 0; v < m.num_vertices(); ++v) {
    const Eigen::Vector3d p = m.vertices.row(v).transpose();
    m.vertices.row(v) = (volume.origin + d * p).transpose();
  }
  if (m.num_faces() > 0 && signed_volume(m) < 0) {
    m.faces.col(1).swap(m.faces.col(2));
  }
}

void check_extract_options(const ExtractOptions& o, const Volume& volume) {
  require_valid_volume(volume);
  if (o.keep_components < 0) {
    throw InputError("keep_components must be ≥ 0 (0 keeps all), got " +
                     std::to_string(o.keep_components));
  }
  if (o.smooth_iterations < 0 || o.smooth_iterations > 1000) {
    throw InputError("smooth_iterations must be in [0, 1000], got " +
                     std::to_string(o.smooth_iterations));
  }
  if (o.smooth_iterations > 0 && !(o.smooth_passband > 0.0 && o.smooth_passband <= 2.0)) {
    throw InputError("smooth_passband must be in (0, 2], got " + format_g(o.smooth_passband));
  }
  if (o.target_faces && *o.target_faces < 4) {
    throw InputError("target_faces must be ≥ 4, got " + std::to_string(*o.target_faces));
  }
}

/// Builds the (padded) VTK image in spacing-scaled index space: origin at voxel (0,0,0)
/// (the padding lies at −spacing), no rotation (applied afterwards).
vtkSmartPointer<vtkImageData> make_image(const Volume& volume, bool pad, float pad_value) {
  const int p = pad ? 1 : 0;
  const Eigen::Vector3i d = volume.dimensions;
  const Eigen::Vector3i n = d + Eigen::Vector3i::Constant(2 * p);
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(n[0], n[1], n[2]);
  image->SetSpacing(volume.spacing[0], volume.spacing[1], volume.spacing[2]);
  image->SetOrigin(-p * volume.spacing[0], -p * volume.spacing[1], -p * volume.spacing[2]);
  vtkNew<vtkFloatArray> values;
  values->SetName("values");
  values->SetNumberOfTuples(vtkIdType(n[0]) * n[1] * n[2]);
  float* out = values->GetPointer(0);
  if (pad) {
    std::fill(out, out + values->GetNumberOfTuples(), pad_value);
  }
  for (int k = 0; k < d[2]; ++k) {
    for (int j = 0; j < d[1]; ++j) {
      const float* src = volume.values.data() + volume.index(0, j, k);
      float* dst = out + ((std::int64_t(k + p) * n[1] + (j + p)) * n[0] + p);
      std::copy(src, src + d[0], dst);
    }
  }
  image->GetPointData()->SetScalars(values);
  return image;
}

/// Component selection, smoothing and decimation of the local-space isosurface.
ExtractedSurface finish_surface(SurfaceMesh local, const Volume& volume,
                                const ExtractOptions& options, Eigen::Index inside,
                                double seconds_isosurface) {
  ExtractedSurface out;
  out.seconds_isosurface = seconds_isosurface;
  auto t0 = std::chrono::steady_clock::now();
  out.num_voxels_inside = inside;
  out.num_raw_faces = local.num_faces();

  // Components (faces sharing a vertex) ranked by enclosed volume; the sign is irrelevant
  // here (cavities are inner shells, dropped unless kept explicitly).
  const MeshComponents comps = connected_components(local);
  out.num_components = comps.count;
  std::vector<double> vol(static_cast<std::size_t>(comps.count), 0.0);
  const Eigen::Vector3d c = bounding_box(local).centre();
  for (Eigen::Index f = 0; f < local.num_faces(); ++f) {
    const Eigen::Vector3d a = local.vertices.row(local.faces(f, 0)).transpose() - c;
    const Eigen::Vector3d b = local.vertices.row(local.faces(f, 1)).transpose() - c;
    const Eigen::Vector3d e = local.vertices.row(local.faces(f, 2)).transpose() - c;
    vol[static_cast<std::size_t>(comps.face_label[f])] += a.dot(b.cross(e)) / 6.0;
  }
  std::vector<int> order(vol.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int x, int y) { return std::abs(vol[x]) > std::abs(vol[y]); });
  const int keep = options.keep_components == 0
                       ? comps.count
                       : std::min(options.keep_components, comps.count);
  std::vector<char> kept(vol.size(), 0);
  for (int i = 0; i < keep; ++i) {
    kept[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])] = 1;
  }
  out.num_components_kept = keep;
  SurfaceMesh selected = local;
  if (keep < comps.count) {
    std::vector<Eigen::Index> faces;
    for (Eigen::Index f = 0; f < local.num_faces(); ++f) {
      if (kept[static_cast<std::size_t>(comps.face_label[f])]) {
        faces.push_back(f);
      }
    }
    selected = subset(local, faces);
  }
  out.raw = selected;
  place_in_world(out.raw, volume);

  out.seconds_components = seconds_since(t0);
  if (options.smooth_iterations > 0 || options.target_faces) {
    SilentVtk silent;
    t0 = std::chrono::steady_clock::now();
    vtkSmartPointer<vtkPolyData> data = to_polydata(selected);
    if (options.smooth_iterations > 0) {
      vtkNew<vtkWindowedSincPolyDataFilter> smooth;
      smooth->SetInputData(data);
      smooth->SetNumberOfIterations(options.smooth_iterations);
      smooth->SetPassBand(options.smooth_passband);
      smooth->BoundarySmoothingOff();
      smooth->FeatureEdgeSmoothingOff();
      smooth->NonManifoldSmoothingOn();
      smooth->NormalizeCoordinatesOn(); // the pass band is defined on unit-cube coordinates
      smooth->Update();
      data = smooth->GetOutput();
    }
    selected = from_polydata(data, local.name);
    out.seconds_smoothing = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    if (options.target_faces && selected.num_faces() > *options.target_faces) {
      DecimateOptions d = options.decimation;
      d.target_faces = *options.target_faces;
      d.ratio.reset();
      DecimateResult decimated = decimate(selected.vertices, selected.faces, d);
      out.decimation_stop = decimated.stopped_by;
      selected = std::move(decimated.mesh);
      selected.name = local.name;
    }
    out.seconds_decimation = seconds_since(t0);
  }
  place_in_world(selected, volume);
  out.mesh = std::move(selected);
  return out;
}

std::string list_values(const std::vector<int>& v, std::size_t max_shown) {
  std::string s;
  for (std::size_t i = 0; i < v.size() && i < max_shown; ++i) {
    s += (i ? ", " : "") + std::to_string(v[i]);
  }
  if (v.size() > max_shown) {
    s += ", ...";
  }
  return s;
}

} // namespace

std::string to_string(VolumeFormat format) {
  switch (format) {
  case VolumeFormat::nifti: return "nifti";
  case VolumeFormat::metaimage: return "metaimage";
  case VolumeFormat::nrrd: return "nrrd";
  case VolumeFormat::vti: return "vti";
  case VolumeFormat::dicom: return "dicom";
  }
  return "?";
}

void require_valid_volume(const Volume& v) {
  const std::string what = "volume '" + v.name + "': ";
  if ((v.dimensions.array() <= 0).any()) {
    throw InputError(what + "dimensions must be positive, got " + std::to_string(v.dimensions[0]) +
                     "x" + std::to_string(v.dimensions[1]) + "x" + std::to_string(v.dimensions[2]));
  }
  if (std::int64_t(v.values.size()) != v.num_voxels()) {
    throw InputError(what + std::to_string(v.values.size()) + " values for " +
                     std::to_string(v.num_voxels()) + " voxels");
  }
  for (int c = 0; c < 3; ++c) {
    if (!(std::isfinite(v.spacing[c]) && v.spacing[c] > 0)) {
      throw InputError(what + "spacing must be finite and positive, got " + format_g(v.spacing[c]) +
                       " along axis " + std::to_string(c));
    }
  }
  if (!v.origin.allFinite() || !v.direction.allFinite()) {
    throw InputError(what + "origin and direction must be finite");
  }
  const double det = v.direction.determinant();
  if (!(std::abs(det) > 1e-6) || ((v.direction.colwise().norm().array() - 1.0).abs() > 1e-6).any()) {
    throw InputError(what + "direction must have unit, linearly independent columns (determinant " +
                     format_g(det) + ")");
  }
}

VolumeFormat volume_format_from_path(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    return VolumeFormat::dicom;
  }
  const std::string name = ascii_lower(path.filename().string());
  for (const char* ext : {".nii", ".nii.gz", ".hdr", ".img", ".hdr.gz", ".img.gz"}) {
    if (ends_with(name, ext)) {
      return VolumeFormat::nifti;
    }
  }
  if (ends_with(name, ".mha") || ends_with(name, ".mhd")) {
    return VolumeFormat::metaimage;
  }
  if (ends_with(name, ".nrrd") || ends_with(name, ".nhdr")) {
    return VolumeFormat::nrrd;
  }
  if (ends_with(name, ".vti")) {
    return VolumeFormat::vti;
  }
  if (ends_with(name, ".dcm")) {
    return VolumeFormat::dicom;
  }
  throw InputError(path.string() + ": unknown volume extension (expected .nii, .nii.gz, .mha, "
                                   ".mhd, .nrrd, .nhdr, .vti, or a folder of DICOM slices)");
}

bool is_volume_path(const std::filesystem::path& path) {
  try {
    volume_format_from_path(path);
    return true;
  } catch (const InputError&) {
    return false;
  }
}

ReadVolumeResult read_volume(const std::filesystem::path& path, const ReadVolumeOptions& options) {
  if (options.component < 0) {
    throw InputError("component must be ≥ 0, got " + std::to_string(options.component));
  }
  const VolumeFormat format = options.format ? *options.format : volume_format_from_path(path);
  std::error_code ec;
  std::filesystem::path file = path;
  if (format == VolumeFormat::dicom) {
    if (!std::filesystem::is_directory(file, ec)) {
      file = file.parent_path().empty() ? std::filesystem::path(".") : file.parent_path();
    }
    if (!std::filesystem::is_directory(file, ec)) {
      throw IoError(path.string() + ": no such folder");
    }
    bool any = false;
    for (const auto& entry : std::filesystem::directory_iterator(file, ec)) {
      if (entry.is_regular_file(ec)) {
        any = true;
        break;
      }
    }
    if (!any) {
      throw FormatError(file, "the folder holds no DICOM slices (no files)");
    }
    ReadVolumeResult r = read_with_vtk(file, format, options);
    r.volume.name = file.filename().empty() ? file.parent_path().filename().string()
                                            : file.filename().string();
    return r;
  }
  if (!std::filesystem::exists(file, ec)) {
    throw IoError(file.string() + ": no such file");
  }
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw IoError(file.string() + ": not a regular file");
  }
  if (std::filesystem::file_size(file, ec) == 0) {
    throw FormatError(file, "the file is empty");
  }
  {
    std::ifstream probe(file, std::ios::binary);
    if (!probe) {
      throw IoError(file.string() + ": cannot be opened");
    }
  }
  // Declared sizes against the file and the memory limit before VTK allocates them.
  check_volume_file(file, format);
  return format == VolumeFormat::nifti ? read_nifti(file, options)
                                       : read_with_vtk(file, format, options);
}

std::vector<int> volume_labels(const Volume& volume, std::size_t max_count) {
  std::set<int> seen;
  for (float x : volume.values) {
    seen.insert(static_cast<int>(std::lround(x)));
    if (seen.size() > max_count) {
      break;
    }
  }
  std::vector<int> out(seen.begin(), seen.end());
  if (out.size() > max_count) {
    out.resize(max_count);
  }
  return out;
}

ExtractedSurface extract_label_surface(const Volume& volume, int label,
                                       const ExtractOptions& options) {
  check_extract_options(options, volume);
  const float target = static_cast<float>(label);
  Eigen::Index inside = 0;
  for (float x : volume.values) {
    inside += (x == target) ? 1 : 0;
  }
  if (inside == 0) {
    throw InputError(volume.name + ": label " + std::to_string(label) +
                     " is absent (labels present: " + list_values(volume_labels(volume, 33), 32) +
                     ")");
  }
  if (inside == volume.num_voxels() && !options.pad) {
    throw InputError(volume.name + ": every voxel has label " + std::to_string(label) +
                     " and padding is off: there is no surface");
  }
  SurfaceMesh local;
  const auto t0 = std::chrono::steady_clock::now();
  {
    SilentVtk silent;
    vtkSmartPointer<vtkImageData> image =
        make_image(volume, options.pad, label == 0 ? 1.0f : 0.0f);
    vtkNew<vtkDiscreteFlyingEdges3D> iso;
    iso->SetInputData(image);
    iso->SetValue(0, label);
    iso->ComputeNormalsOff();
    iso->ComputeGradientsOff();
    iso->ComputeScalarsOff();
    iso->Update();
    local = from_polydata(iso->GetOutput(), volume.name + " label " + std::to_string(label));
  }
  if (local.num_faces() == 0) {
    throw InputError(volume.name + ": label " + std::to_string(label) + " gives no surface");
  }
  return finish_surface(std::move(local), volume, options, inside, seconds_since(t0));
}

ExtractedSurface extract_threshold_surface(const Volume& volume, double threshold,
                                           const ExtractOptions& options) {
  check_extract_options(options, volume);
  if (!std::isfinite(threshold)) {
    throw InputError(volume.name + ": threshold must be finite");
  }
  Eigen::Index inside = 0;
  double vmin = std::numeric_limits<double>::infinity();
  double vmax = -vmin;
  for (float x : volume.values) {
    inside += (x >= threshold) ? 1 : 0;
    vmin = std::min(vmin, double(x));
    vmax = std::max(vmax, double(x));
  }
  const std::string range = " (values range from " + format_g(vmin) + " to " + format_g(vmax) + ")";
  if (inside == 0) {
    throw InputError(volume.name + ": threshold " + format_g(threshold) +
                     " yields nothing: no voxel reaches it" + range);
  }
  if (inside == volume.num_voxels()) {
    throw InputError(volume.name + ": threshold " + format_g(threshold) +
                     " yields the whole volume: every voxel reaches it" + range);
  }
  SurfaceMesh local;
  const auto t0 = std::chrono::steady_clock::now();
  {
    SilentVtk silent;
    // The padding lies far enough below the threshold that the surface crosses into it
    // within half a voxel of the outermost voxels that reach the threshold.
    const double pad_value = std::min(vmin, threshold) - std::max(vmax - vmin, 1.0);
    vtkSmartPointer<vtkImageData> image = make_image(volume, options.pad, float(pad_value));
    vtkNew<vtkFlyingEdges3D> iso;
    iso->SetInputData(image);
    iso->SetValue(0, threshold);
    iso->ComputeNormalsOff();
    iso->ComputeGradientsOff();
    iso->ComputeScalarsOff();
    iso->Update();
    local = from_polydata(iso->GetOutput(), volume.name + " threshold " + format_g(threshold));
  }
  if (local.num_faces() == 0) {
    throw InputError(volume.name + ": threshold " + format_g(threshold) + " gives no surface" + range);
  }
  return finish_surface(std::move(local), volume, options, inside, seconds_since(t0));
}

} // namespace artimate::mesh
