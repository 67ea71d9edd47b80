// Tests of mesh/mri_volume: analytic shapes voxelised at several spacings, NIfTI files
// written by VTK's NIfTI writer with flipped and oblique qform/sform and decoded here
// independently from the raw header bytes, the real MR head volume, and bad input.
#include "mesh/mri_volume.h"

#include "core/error.h"
#include "helpers.h"
#include "mesh_helpers.h"
#include "mesh/check.h"
#include "mesh/measures.h"
#include "mesh/repair.h"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <vtkImageData.h>
#include <vtkMatrix4x4.h>
#include <vtkNIFTIImageWriter.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLImageDataWriter.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

namespace artimate::mesh {
namespace {

using test::point_triangle_distance;

constexpr double kPi = 3.14159265358979323846;

/// Voxel centres (i, j, k)·spacing + origin (no rotation) inside the ellipsoid
/// ((x−c)/a)² + ... ≤ 1 get `label`, the rest 0.
Volume ellipsoid_volume(const Eigen::Vector3i& dims, const Eigen::Vector3d& spacing,
                        const Eigen::Vector3d& centre, const Eigen::Vector3d& semi_axes,
                        float label = 1.0f) {
  Volume v;
  v.name = "ellipsoid";
  v.dimensions = dims;
  v.spacing = spacing;
  v.origin = Eigen::Vector3d(0.01, -0.02, 0.005);
  v.values.assign(static_cast<std::size_t>(v.num_voxels()), 0.0f);
  for (int k = 0; k < dims[2]; ++k) {
    for (int j = 0; j < dims[1]; ++j) {
      for (int i = 0; i < dims[0]; ++i) {
        const Eigen::Vector3d p = v.index_to_world(Eigen::Vector3d(i, j, k));
        if (((p - centre).array() / semi_axes.array()).square().sum() <= 1.0) {
          v.values[static_cast<std::size_t>(v.index(i, j, k))] = label;
        }
      }
    }
  }
  return v;
}

double distance_to_mesh(const Eigen::Vector3d& p, const SurfaceMesh& m) {
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index f = 0; f < m.num_faces(); ++f) {
    const Eigen::Vector3d a = m.vertices.row(m.faces(f, 0)).transpose();
    // Cheap rejection: a face farther than `best` from p by its first vertex minus its size.
    const Eigen::Vector3d b = m.vertices.row(m.faces(f, 1)).transpose();
    const Eigen::Vector3d c = m.vertices.row(m.faces(f, 2)).transpose();
    const double reach = std::max((b - a).norm(), (c - a).norm());
    if ((p - a).norm() - reach > best) continue;
    best = std::min(best, point_triangle_distance(p, a, b, c));
  }
  return best;
}

/// First-order distance to the ellipsoid surface, F/|∇F| with F = |(p−c)/axes| − 1 (exact
/// for a sphere, second-order accurate near the surface of an ellipsoid).
double ellipsoid_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& c,
                          const Eigen::Vector3d& axes) {
  const Eigen::Vector3d q = (p - c).array() / axes.array();
  const double r = q.norm();
  const Eigen::Vector3d grad = (q.array() / axes.array()).matrix() / r;
  return std::abs(r - 1.0) / grad.norm();
}

/// Two-sided Hausdorff distance between the mesh and the analytic ellipsoid: mesh vertices
/// to the surface (the farthest point of a flat face from a convex surface's... is checked
/// at vertices and face centroids) and surface samples (Fibonacci lattice) to the mesh.
double hausdorff_to_ellipsoid(const SurfaceMesh& m, const Eigen::Vector3d& c,
                              const Eigen::Vector3d& axes, int samples = 1500) {
  double h = 0.0;
  for (Eigen::Index v = 0; v < m.num_vertices(); ++v) {
    h = std::max(h, ellipsoid_distance(m.vertices.row(v).transpose(), c, axes));
  }
  for (Eigen::Index f = 0; f < m.num_faces(); ++f) {
    const Eigen::Vector3d g = (m.vertices.row(m.faces(f, 0)) + m.vertices.row(m.faces(f, 1)) +
                               m.vertices.row(m.faces(f, 2))).transpose() / 3.0;
    h = std::max(h, ellipsoid_distance(g, c, axes));
  }
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (int s = 0; s < samples; ++s) {
    const double z = 1.0 - 2.0 * (s + 0.5) / samples;
    const double r = std::sqrt(1.0 - z * z);
    const Eigen::Vector3d u(r * std::cos(golden * s), r * std::sin(golden * s), z);
    const Eigen::Vector3d p = c + Eigen::Vector3d(u.array() * axes.array());
    h = std::max(h, distance_to_mesh(p, m));
  }
  return h;
}

struct ShapeCase {
  Eigen::Vector3d spacing_mm;
  Eigen::Vector3d axes_mm;
};

TEST(MriVolumeTest, label_surfaces_of_voxelised_ellipsoids_match_analytic_volume_and_shape) {
  const std::vector<ShapeCase> cases = {
      {{1.0, 1.0, 1.0}, {12.0, 12.0, 12.0}}, // sphere, isotropic
      {{0.7, 0.7, 0.7}, {9.0, 9.0, 9.0}},    // sphere, finer
      {{0.8, 1.0, 1.5}, {12.0, 12.0, 12.0}}, // sphere, anisotropic voxels
      {{1.0, 1.0, 1.0}, {16.0, 11.0, 8.0}},  // ellipsoid, isotropic
      {{0.6, 0.9, 2.0}, {16.0, 11.0, 9.0}},  // ellipsoid, strongly anisotropic (slices 2 mm)
  };
  for (const ShapeCase& sc : cases) {
    const Eigen::Vector3d spacing = sc.spacing_mm * 1e-3;
    const Eigen::Vector3d axes = sc.axes_mm * 1e-3;
    Eigen::Vector3i dims;
    for (int a = 0; a < 3; ++a) {
      dims[a] = int(std::ceil(2.0 * axes[a] / spacing[a])) + 6;
    }
    // Off-grid centre so that the voxelisation is not symmetric.
    const Eigen::Vector3d origin(0.01, -0.02, 0.005);
    const Eigen::Vector3d centre =
        origin + Eigen::Vector3d(dims.cast<double>().array() * spacing.array() * 0.5) +
        Eigen::Vector3d(0.31, 0.17, -0.23).cwiseProduct(spacing);
    const Volume vol = ellipsoid_volume(dims, spacing, centre, axes);
    const Volume copy = vol;
    ExtractOptions opt;
    const ExtractedSurface s = extract_label_surface(vol, 1, opt);
    EXPECT_EQ(vol.values, copy.values);

    const double exact = 4.0 / 3.0 * kPi * axes.prod();
    const double voxel = spacing.maxCoeff();
    SCOPED_TRACE("spacing " + std::to_string(sc.spacing_mm[0]) + "x" +
                 std::to_string(sc.spacing_mm[1]) + "x" + std::to_string(sc.spacing_mm[2]) +
                 " axes " + std::to_string(sc.axes_mm[0]) + "," + std::to_string(sc.axes_mm[1]) +
                 "," + std::to_string(sc.axes_mm[2]));
    EXPECT_NEAR(signed_volume(s.mesh) / exact, 1.0, 0.02);
    EXPECT_LT(hausdorff_to_ellipsoid(s.mesh, centre, axes), voxel);
    // The raw discrete surface also lies within a voxel of the analytic one.
    EXPECT_LT(hausdorff_to_ellipsoid(s.raw, centre, axes, 300), voxel);
    EXPECT_EQ(s.num_components, 1);
    EXPECT_EQ(s.num_components_kept, 1);
    EXPECT_GT(s.num_voxels_inside, 0);
    const MeshCheck check = check_mesh(s.mesh);
    EXPECT_TRUE(check.is_closed) << check.summary;
    EXPECT_TRUE(check.is_outward_oriented) << check.summary;
  }
}

TEST(MriVolumeTest, threshold_surface_of_a_smooth_intensity_ball_has_the_iso_radius) {
  // Intensity 100·(1 − |p − c|/R): the iso-surface at 50 is the sphere of radius r = R/2.
  // Flying edges interpolates linearly along voxel edges, so a vertex is off the sphere by at
  // most the linear-interpolation error of |p − c| along an edge of length h: h²/8 · max|g''|
  // with |g''| ≤ 1/(r − h).
  Volume v;
  v.name = "ball";
  v.dimensions = {40, 36, 30};
  v.spacing = Eigen::Vector3d(1.0, 1.1, 1.3) * 1e-3;
  v.values.resize(static_cast<std::size_t>(v.num_voxels()));
  const Eigen::Vector3d c(0.0195, 0.0201, 0.0188);
  const double R = 0.024;
  for (int k = 0; k < 30; ++k)
    for (int j = 0; j < 36; ++j)
      for (int i = 0; i < 40; ++i)
        v.values[std::size_t(v.index(i, j, k))] =
            float(100.0 * (1.0 - (v.index_to_world({double(i), double(j), double(k)}) - c).norm() / R));
  ExtractOptions opt;
  opt.smooth_iterations = 0;
  const ExtractedSurface s = extract_threshold_surface(v, 50.0, opt);
  double worst = 0.0;
  for (Eigen::Index i = 0; i < s.mesh.num_vertices(); ++i) {
    worst = std::max(worst, std::abs((s.mesh.vertices.row(i).transpose() - c).norm() - R / 2));
  }
  const double h = v.spacing.maxCoeff();
  EXPECT_LT(worst, h * h / (8.0 * (R / 2 - h)) + 1e-7); // + float voxel values
  EXPECT_GT(worst, 0.0);
  EXPECT_NEAR(signed_volume(s.mesh) / (4.0 / 3.0 * kPi * std::pow(R / 2, 3)), 1.0, 0.02);
  EXPECT_TRUE(check_mesh(s.mesh).is_ok()) << check_mesh(s.mesh).summary;
}

TEST(MriVolumeTest, padding_closes_a_label_touching_the_volume_edge) {
  Volume v;
  v.name = "edge";
  v.dimensions = {6, 5, 4};
  v.spacing = Eigen::Vector3d::Constant(1e-3);
  v.values.assign(static_cast<std::size_t>(v.num_voxels()), 1.0f); // every voxel labelled
  ExtractOptions opt;
  opt.smooth_iterations = 0;
  const ExtractedSurface s = extract_label_surface(v, 1, opt);
  // The surface lies half-way to the padding: a box of a × b × c = 6 × 5 × 4 voxels whose 12
  // edges discrete flying edges chamfers (a right triangle of legs ½: ⅛ voxel² along each
  // edge) and whose 8 corners give back 1/12 voxel³ each where two chamfers overlap:
  // V = abc − (a + b + c)/2 + 2/3.
  EXPECT_NEAR(signed_volume(s.mesh), (6 * 5 * 4 - (6 + 5 + 4) / 2.0 + 2.0 / 3.0) * 1e-9,
              1e-6 * 120e-9); // VTK's isosurface points are float
  EXPECT_TRUE(check_mesh(s.mesh).is_closed);
  opt.pad = false;
  EXPECT_THROW(extract_label_surface(v, 1, opt), InputError);
}

TEST(MriVolumeTest, keeps_the_largest_components_and_reports_the_count) {
  const Eigen::Vector3d spacing = Eigen::Vector3d::Constant(1e-3);
  Volume v = ellipsoid_volume({50, 30, 30}, spacing, {0.025, 0.0, 0.02}, {0.006, 0.006, 0.006});
  // A second, smaller ball with the same label, and a third one.
  const Volume b = ellipsoid_volume({50, 30, 30}, spacing, {0.050, 0.0, 0.02}, {0.004, 0.004, 0.004});
  const Volume c = ellipsoid_volume({50, 30, 30}, spacing, {0.040, 0.0, 0.012}, {0.002, 0.002, 0.002});
  for (std::size_t i = 0; i < v.values.size(); ++i) {
    v.values[i] = std::max({v.values[i], b.values[i], c.values[i]});
  }
  ExtractOptions opt;
  opt.smooth_iterations = 0;
  const ExtractedSurface one = extract_label_surface(v, 1, opt);
  EXPECT_EQ(one.num_components, 3);
  EXPECT_EQ(one.num_components_kept, 1);
  EXPECT_EQ(connected_components(one.mesh).count, 1);
  EXPECT_EQ(connected_components(one.raw).count, 1); // the raw surface of the kept part only
  EXPECT_GT(bounding_box(one.mesh).centre().x(), 0.0); // the big ball about x = 0.025 + 0.01
  EXPECT_NEAR(bounding_box(one.mesh).extent().x(), 0.012, 0.002);
  opt.keep_components = 2;
  EXPECT_EQ(connected_components(extract_label_surface(v, 1, opt).mesh).count, 2);
  opt.keep_components = 0;
  EXPECT_EQ(connected_components(extract_label_surface(v, 1, opt).mesh).count, 3);
}

TEST(MriVolumeTest, separate_labels_give_separate_parts_and_decimation_reaches_the_target) {
  const Eigen::Vector3d spacing = Eigen::Vector3d::Constant(0.8e-3);
  Volume v = ellipsoid_volume({40, 40, 40}, spacing, {0.02, -0.005, 0.02}, {0.008, 0.008, 0.008}, 3.0f);
  const Volume w = ellipsoid_volume({40, 40, 40}, spacing, {0.034, 0.002, 0.02}, {0.005, 0.006, 0.007}, 5.0f);
  for (std::size_t i = 0; i < v.values.size(); ++i) {
    if (w.values[i] != 0.0f) v.values[i] = 5.0f;
  }
  EXPECT_EQ(volume_labels(v), (std::vector<int>{0, 3, 5}));
  ExtractOptions opt;
  const ExtractedSurface a = extract_label_surface(v, 3, opt);
  const ExtractedSurface b = extract_label_surface(v, 5, opt);
  EXPECT_NEAR(signed_volume(a.mesh) / (4.0 / 3.0 * kPi * 512e-9), 1.0, 0.03);
  EXPECT_NEAR(signed_volume(b.mesh) / (4.0 / 3.0 * kPi * 210e-9), 1.0, 0.05);
  opt.target_faces = 500;
  const ExtractedSurface d = extract_label_surface(v, 3, opt);
  EXPECT_LE(d.mesh.num_faces(), 520);
  EXPECT_GE(d.mesh.num_faces(), 400);
  EXPECT_NEAR(signed_volume(d.mesh) / signed_volume(a.mesh), 1.0, 0.02);
}

// ---- NIfTI with flipped and oblique qform/sform ----------------------------------------------

/// Independent NIfTI-1 decoding: header fields at their offsets (little-endian host).
struct RawNifti {
  int dims[3] = {0, 0, 0};
  float pixdim[4] = {0, 0, 0, 0};
  float vox_offset = 0;
  short qform_code = 0, sform_code = 0;
  float quatern[3] = {0, 0, 0}, qoffset[3] = {0, 0, 0};
  float srow[3][4] = {};
  std::vector<unsigned char> voxels; ///< uint8 data in file order

  /// NIfTI method 2 (qform) or 3 (sform): file voxel index → world, mm.
  Eigen::Vector3d world(const Eigen::Vector3d& ijk, bool sform) const {
    if (sform) {
      Eigen::Vector3d x;
      for (int r = 0; r < 3; ++r) x[r] = srow[r][0] * ijk[0] + srow[r][1] * ijk[1] + srow[r][2] * ijk[2] + srow[r][3];
      return x;
    }
    const double b = quatern[0], c = quatern[1], d = quatern[2];
    const double a = std::sqrt(std::max(0.0, 1.0 - (b * b + c * c + d * d)));
    Eigen::Matrix3d R;
    R << a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (b * d + a * c),
        2 * (b * c + a * d), a * a + c * c - b * b - d * d, 2 * (c * d - a * b),
        2 * (b * d - a * c), 2 * (c * d + a * b), a * a + d * d - c * c - b * b;
    const double qfac = pixdim[0] == 0.0f ? 1.0 : pixdim[0];
    return R * Eigen::Vector3d(pixdim[1] * ijk[0], pixdim[2] * ijk[1], qfac * pixdim[3] * ijk[2]) +
           Eigen::Vector3d(qoffset[0], qoffset[1], qoffset[2]);
  }
  unsigned char at(int i, int j, int k) const {
    if (i < 0 || j < 0 || k < 0 || i >= dims[0] || j >= dims[1] || k >= dims[2]) return 0;
    return voxels[std::size_t((k * dims[1] + j) * dims[0] + i)];
  }
};

RawNifti read_raw_nifti(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  RawNifti h;
  auto i16 = [&](std::size_t off) { short v; std::memcpy(&v, bytes.data() + off, 2); return v; };
  auto f32 = [&](std::size_t off) { float v; std::memcpy(&v, bytes.data() + off, 4); return v; };
  for (int a = 0; a < 3; ++a) h.dims[a] = i16(42 + 2 * a);
  for (int a = 0; a < 4; ++a) h.pixdim[a] = f32(76 + 4 * a);
  h.vox_offset = f32(108);
  h.qform_code = i16(252);
  h.sform_code = i16(254);
  for (int a = 0; a < 3; ++a) {
    h.quatern[a] = f32(256 + 4 * a);
    h.qoffset[a] = f32(268 + 4 * a);
    for (int c = 0; c < 4; ++c) h.srow[a][c] = f32(280 + 16 * a + 4 * c);
  }
  EXPECT_EQ(i16(70), 2) << "expected DT_UNSIGNED_CHAR";
  const std::size_t n = std::size_t(h.dims[0]) * h.dims[1] * h.dims[2];
  h.voxels.assign(bytes.begin() + std::size_t(h.vox_offset), bytes.begin() + std::size_t(h.vox_offset) + n);
  return h;
}

vtkSmartPointer<vtkImageData> ellipsoid_image(const Eigen::Vector3i& dims, const Eigen::Vector3d& spacing_mm,
                                              const Eigen::Vector3d& centre_idx,
                                              const Eigen::Vector3d& axes_mm) {
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(dims[0], dims[1], dims[2]);
  image->SetSpacing(spacing_mm[0], spacing_mm[1], spacing_mm[2]);
  image->AllocateScalars(VTK_UNSIGNED_CHAR, 1);
  auto* p = static_cast<unsigned char*>(image->GetScalarPointer());
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i) {
        const Eigen::Vector3d d = (Eigen::Vector3d(i, j, k) - centre_idx).cwiseProduct(spacing_mm);
        p[(k * dims[1] + j) * dims[0] + i] = ((d.array() / axes_mm.array()).square().sum() <= 1.0) ? 7 : 0;
      }
  return image;
}

vtkSmartPointer<vtkMatrix4x4> vtk_matrix(const Eigen::Matrix4d& m) {
  auto out = vtkSmartPointer<vtkMatrix4x4>::New();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out->SetElement(r, c, m(r, c));
  return out;
}

Eigen::Matrix4d rigid_mm(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = R;
  m.topRightCorner<3, 1>() = t;
  return m;
}

/// Checks that the extracted surface lies where the raw header puts the labelled voxels:
/// the centroid of the labelled voxels (world, from the file's own bytes and matrix) equals
/// the enclosed-volume centroid, and every unsmoothed vertex lies between a labelled and an
/// unlabelled voxel in file index space.
void expect_placed_like_the_header(const ReadVolumeResult& r, const RawNifti& h, bool sform) {
  ExtractOptions opt;
  opt.smooth_iterations = 0;
  const ExtractedSurface s = extract_label_surface(r.volume, 7, opt);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double n = 0;
  for (int k = 0; k < h.dims[2]; ++k)
    for (int j = 0; j < h.dims[1]; ++j)
      for (int i = 0; i < h.dims[0]; ++i)
        if (h.at(i, j, k) == 7) {
          sum += h.world(Eigen::Vector3d(i, j, k), sform);
          n += 1;
        }
  const Eigen::Vector3d expected_mm = sum / n;
  const Eigen::Vector3d got_mm = volume_centroid(s.mesh) * 1e3;
  EXPECT_LT((got_mm - expected_mm).norm(), 0.05) << got_mm.transpose() << " vs " << expected_mm.transpose();

  // World → file index through the header's affine (inverted numerically).
  Eigen::Matrix3d A;
  const Eigen::Vector3d o = h.world(Eigen::Vector3d::Zero(), sform);
  for (int c = 0; c < 3; ++c) A.col(c) = h.world(Eigen::Vector3d::Unit(c), sform) - o;
  const Eigen::Matrix3d Ainv = A.inverse();
  int bad = 0;
  for (Eigen::Index v = 0; v < s.mesh.num_vertices(); ++v) {
    const Eigen::Vector3d q = Ainv * (s.mesh.vertices.row(v).transpose() * 1e3 - o);
    const int i0 = int(std::floor(q[0] + 1e-6)), j0 = int(std::floor(q[1] + 1e-6)), k0 = int(std::floor(q[2] + 1e-6));
    bool in = false, out = false;
    for (int dk = -1; dk <= 1; ++dk)
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          const bool lab = h.at(i0 + di, j0 + dj, k0 + dk) == 7;
          in = in || lab;
          out = out || !lab;
        }
    bad += (in && out) ? 0 : 1;
  }
  EXPECT_EQ(bad, 0);
  EXPECT_TRUE(check_mesh(s.mesh).is_outward_oriented);
}

TEST(MriVolumeTest, nifti_with_flipped_and_oblique_qform_and_sform_is_placed_at_world_coordinates) {
  test::ScratchDir dir;
  const Eigen::Vector3i dims(30, 26, 20);
  const Eigen::Vector3d spacing(1.0, 1.2, 1.5);
  const auto image = ellipsoid_image(dims, spacing, {13.3, 11.8, 8.6}, {9.0, 7.0, 6.0});
  const Eigen::Matrix3d oblique =
      (Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 2, 3).normalized()) *
       Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitZ())).toRotationMatrix();
  Eigen::Matrix3d flip_y = Eigen::Matrix3d::Identity();
  flip_y(1, 1) = -1;
  flip_y(2, 2) = -1; // a proper rotation (180° about x): the usual LPS ↔ RAS-type flip
  struct Case {
    std::string name;
    Eigen::Matrix4d qform;
    double qfac;
    bool with_sform;
    Eigen::Matrix4d sform;
  };
  Eigen::Matrix4d shear = rigid_mm(oblique, {-40.5, 12.25, 30.0});
  shear(0, 1) += 0.2; // an sform may shear
  const std::vector<Case> cases = {
      {"identity", rigid_mm(Eigen::Matrix3d::Identity(), {0, 0, 0}), 1.0, false, {}},
      {"flipped_qfac", rigid_mm(flip_y, {10.0, -20.0, 5.0}), -1.0, false, {}},
      {"oblique_qform", rigid_mm(oblique, {-35.0, 80.0, -12.5}), 1.0, false, {}},
      {"oblique_qform_qfac", rigid_mm(oblique, {-35.0, 80.0, -12.5}), -1.0, false, {}},
      {"oblique_sform", rigid_mm(flip_y, {1, 2, 3}), 1.0, true, shear},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::filesystem::path file = dir / (c.name + ".nii");
    vtkNew<vtkNIFTIImageWriter> writer;
    writer->SetInputData(image);
    writer->SetFileName(file.string().c_str());
    writer->SetQFac(c.qfac);
    writer->SetQFormMatrix(vtk_matrix(c.qform));
    if (c.with_sform) writer->SetSFormMatrix(vtk_matrix(c.sform));
    writer->Write();
    const RawNifti h = read_raw_nifti(file);
    ASSERT_EQ(h.dims[0], 30);
    if (c.qfac < 0) {
      EXPECT_EQ(h.pixdim[0], -1.0f); // the file really is left-handed
    }
    const ReadVolumeResult r = read_volume(file);
    EXPECT_EQ(r.format, VolumeFormat::nifti);
    EXPECT_DOUBLE_EQ(r.qfac, c.qfac);
    if (c.with_sform) {
      ASSERT_GT(h.sform_code, 0);
      EXPECT_EQ(r.orientation_source, "sform");
      expect_placed_like_the_header(r, h, true);
      ReadVolumeOptions q;
      q.nifti_transform = NiftiTransform::qform;
      const ReadVolumeResult rq = read_volume(file, q);
      EXPECT_EQ(rq.orientation_source, "qform");
      expect_placed_like_the_header(rq, h, false);
    } else {
      ASSERT_GT(h.qform_code, 0);
      EXPECT_EQ(r.orientation_source, h.sform_code > 0 ? "sform" : "qform");
      expect_placed_like_the_header(r, h, h.sform_code > 0);
    }
    // Spacing in metres whatever the orientation.
    EXPECT_NEAR(r.volume.spacing[0], 1.0e-3, 1e-9);
    EXPECT_NEAR(r.volume.spacing[2], 1.5e-3, 1e-9);
  }
}

TEST(MriVolumeTest, nifti_gz_and_pixdim_only_are_read) {
  test::ScratchDir dir;
  const auto image = ellipsoid_image({20, 20, 20}, {1, 1, 1}, {9.5, 9.5, 9.5}, {6, 6, 6});
  const std::filesystem::path file = dir / "ball.nii.gz";
  vtkNew<vtkNIFTIImageWriter> writer;
  writer->SetInputData(image);
  writer->SetFileName(file.string().c_str());
  writer->Write();
  const ReadVolumeResult r = read_volume(file);
  EXPECT_EQ(r.volume.dimensions, Eigen::Vector3i(20, 20, 20));
  EXPECT_EQ(r.volume.name, "ball.nii.gz");
  ReadVolumeOptions o;
  o.nifti_transform = NiftiTransform::pixdim;
  const ReadVolumeResult p = read_volume(file, o);
  EXPECT_EQ(p.orientation_source, "pixdim");
  EXPECT_TRUE(p.volume.origin.isZero());
  EXPECT_TRUE(p.volume.direction.isIdentity());
  const ExtractedSurface s = extract_label_surface(p.volume, 7);
  EXPECT_NEAR((volume_centroid(s.mesh) - Eigen::Vector3d::Constant(9.5e-3)).norm(), 0.0, 1e-4);
}

TEST(MriVolumeTest, nifti_with_singular_sform_is_a_format_error) {
  test::ScratchDir dir;
  const auto image = ellipsoid_image({10, 10, 10}, {1, 1, 1}, {5, 5, 5}, {3, 3, 3});
  const std::filesystem::path file = dir / "singular.nii";
  vtkNew<vtkNIFTIImageWriter> writer;
  writer->SetInputData(image);
  writer->SetFileName(file.string().c_str());
  writer->SetSFormMatrix(vtk_matrix(Eigen::Matrix4d::Identity()));
  writer->Write();
  // Zero the sform's rotation rows in place: sform_code stays set.
  std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
  const float zeros[12] = {0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3};
  f.seekp(280);
  f.write(reinterpret_cast<const char*>(zeros), sizeof zeros);
  const short one = 1;
  f.seekp(254);
  f.write(reinterpret_cast<const char*>(&one), 2);
  f.close();
  try {
    read_volume(file);
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("singular.nii"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("singular"), std::string::npos) << e.what();
  }
}

TEST(MriVolumeTest, vti_with_origin_spacing_and_direction_and_a_hand_written_nrrd_are_placed) {
  test::ScratchDir dir;
  // .vti through VTK's XML writer, with a rotated direction matrix.
  auto image = ellipsoid_image({24, 22, 20}, {1.0, 0.8, 1.2}, {11.2, 10.6, 9.4}, {7, 6, 5});
  image->SetOrigin(5.0, -3.0, 12.0);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.4, Eigen::Vector3d(0, 1, 1).normalized()).toRotationMatrix();
  image->SetDirectionMatrix(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2));
  vtkNew<vtkXMLImageDataWriter> writer;
  writer->SetInputData(image);
  writer->SetFileName((dir / "ball.vti").string().c_str());
  ASSERT_EQ(writer->Write(), 1);
  const ReadVolumeResult v = read_volume(dir / "ball.vti");
  EXPECT_EQ(v.format, VolumeFormat::vti);
  EXPECT_TRUE(v.volume.direction.isApprox(R, 1e-12));
  const Eigen::Vector3d centre_mm =
      Eigen::Vector3d(5, -3, 12) + R * Eigen::Vector3d(11.2 * 1.0, 10.6 * 0.8, 9.4 * 1.2);
  ExtractOptions opt;
  opt.smooth_iterations = 0;
  // The voxelised ellipsoid's centroid is within a small fraction of a voxel of the centre.
  EXPECT_LT((volume_centroid(extract_label_surface(v.volume, 7, opt).mesh) * 1e3 - centre_mm).norm(), 0.1);

  // NRRD written by hand: text header, blank line, raw bytes.
  const Eigen::Vector3i d(16, 14, 12);
  std::string nrrd = "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 16 14 12\nspacings: 0.5 0.75 2\n"
                     "encoding: raw\n\n";
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i)
        nrrd.push_back((i >= 4 && i < 10 && j >= 3 && j < 9 && k >= 2 && k < 6) ? char(1) : char(0));
  {
    std::ofstream(dir / "box.nrrd", std::ios::binary) << nrrd;
  }
  const ReadVolumeResult n = read_volume(dir / "box.nrrd");
  EXPECT_EQ(n.format, VolumeFormat::nrrd);
  EXPECT_EQ(n.volume.dimensions, d);
  EXPECT_NEAR(n.volume.spacing[1], 0.75e-3, 1e-12);
  EXPECT_NEAR(n.volume.spacing[2], 2e-3, 1e-12);
  // 6 × 6 × 4 voxels: the chamfered-box volume V = abc − (a + b + c)/2 + 2/3 in voxel units
  // holds for any spacing (the chamfers scale with it).
  const double voxel = 0.5 * 0.75 * 2.0 * 1e-9;
  EXPECT_NEAR(signed_volume(extract_label_surface(n.volume, 1, opt).mesh),
              (6 * 6 * 4 - (6 + 6 + 4) / 2.0 + 2.0 / 3.0) * voxel, 1e-6 * 144 * voxel); // float points
}

/// One DICOM slice, explicit VR little endian, written by hand: preamble, "DICM", the file
/// meta group, then the image tags VTK's DICOM reader uses and 16-bit pixel data.
std::string dicom_slice(int rows, int cols, double pixel_mm, double thickness_mm, double z_mm,
                        int instance, const std::vector<std::uint16_t>& pixels) {
  auto element = [](std::uint16_t group, std::uint16_t elem, const char* vr, std::string value) {
    if (value.size() % 2 == 1) value.push_back(std::strcmp(vr, "UI") == 0 ? '\0' : ' ');
    std::string out;
    auto put16 = [&](std::uint16_t v) { out.push_back(char(v & 0xff)); out.push_back(char(v >> 8)); };
    auto put32 = [&](std::uint32_t v) { for (int i = 0; i < 4; ++i) out.push_back(char((v >> (8 * i)) & 0xff)); };
    put16(group);
    put16(elem);
    out += vr;
    if (std::strcmp(vr, "OW") == 0 || std::strcmp(vr, "OB") == 0) {
      put16(0);
      put32(std::uint32_t(value.size()));
    } else {
      put16(std::uint16_t(value.size()));
    }
    return out + value;
  };
  auto us = [](std::uint16_t v) { return std::string{char(v & 0xff), char(v >> 8)}; };
  std::string meta = element(0x0002, 0x0010, "UI", "1.2.840.10008.1.2.1");
  std::string ul(4, '\0');
  const auto n = std::uint32_t(meta.size());
  for (int i = 0; i < 4; ++i) ul[std::size_t(i)] = char((n >> (8 * i)) & 0xff);
  std::string f(128, '\0');
  f += "DICM";
  f += element(0x0002, 0x0000, "UL", ul) + meta;
  f += element(0x0008, 0x0060, "CS", "MR");
  f += element(0x0018, 0x0050, "DS", std::to_string(thickness_mm));
  f += element(0x0020, 0x000d, "UI", "1.2.826.0.1.3680043.9.1"); // study: the reader groups
  f += element(0x0020, 0x000e, "UI", "1.2.826.0.1.3680043.9.1.1"); // slices by series
  f += element(0x0020, 0x0013, "IS", std::to_string(instance));
  f += element(0x0020, 0x0032, "DS", "0\\0\\" + std::to_string(z_mm));
  f += element(0x0020, 0x0037, "DS", "1\\0\\0\\0\\1\\0");
  f += element(0x0028, 0x0002, "US", us(1));
  f += element(0x0028, 0x0004, "CS", "MONOCHROME2");
  f += element(0x0028, 0x0010, "US", us(std::uint16_t(rows)));
  f += element(0x0028, 0x0011, "US", us(std::uint16_t(cols)));
  f += element(0x0028, 0x0030, "DS", std::to_string(pixel_mm) + "\\" + std::to_string(pixel_mm));
  f += element(0x0028, 0x0100, "US", us(16));
  f += element(0x0028, 0x0101, "US", us(16));
  f += element(0x0028, 0x0102, "US", us(15));
  f += element(0x0028, 0x0103, "US", us(0));
  std::string data;
  for (std::uint16_t p : pixels) data += us(p);
  f += element(0x7fe0, 0x0010, "OW", data);
  return f;
}

TEST(MriVolumeTest, folder_of_dicom_slices_is_read_with_its_spacing) {
  test::ScratchDir dir;
  const int rows = 18, cols = 20, slices = 8;
  const double pixel = 0.8, thickness = 1.5;
  for (int k = 0; k < slices; ++k) {
    std::vector<std::uint16_t> px(std::size_t(rows * cols), 0);
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c)
        if (k >= 2 && k < 6 && r >= 4 && r < 12 && c >= 5 && c < 15) px[std::size_t(r * cols + c)] = 300;
    std::ofstream(dir / ("slice" + std::to_string(k) + ".dcm"), std::ios::binary)
        << dicom_slice(rows, cols, pixel, thickness, k * thickness, k + 1, px);
  }
  const ReadVolumeResult r = read_volume(dir.path());
  EXPECT_EQ(r.format, VolumeFormat::dicom);
  EXPECT_EQ(r.orientation_source, "slices");
  ASSERT_EQ(r.volume.dimensions, Eigen::Vector3i(cols, rows, slices));
  EXPECT_NEAR(r.volume.spacing[0], pixel * 1e-3, 1e-9);
  EXPECT_NEAR(r.volume.spacing[2], thickness * 1e-3, 1e-6);
  EXPECT_FALSE(r.warnings.empty()); // orientation not applied
  ExtractOptions opt;
  opt.smooth_iterations = 0;
  // 10 × 8 × 4 voxels above 150: the chamfered box of the padding test, in voxel units.
  const double voxel = pixel * pixel * thickness * 1e-9;
  EXPECT_NEAR(signed_volume(extract_threshold_surface(r.volume, 150.0, opt).mesh),
              (10 * 8 * 4 - (10 + 8 + 4) / 2.0 + 2.0 / 3.0) * voxel, 1e-4 * 320 * voxel);
}

// ---- the real MR head volume ------------------------------------------------------------------

TEST(MriVolumeTest, head_mr_volume_gives_a_closed_oriented_surface_of_plausible_size) {
  ARTIMATE_REQUIRE_SHARED_DATA(data);
  const ReadVolumeResult r = read_volume(data / "mri/vtk-headmr/HeadMRVolume.mhd");
  EXPECT_EQ(r.format, VolumeFormat::metaimage);
  EXPECT_EQ(r.volume.dimensions, Eigen::Vector3i(48, 62, 42));
  EXPECT_NEAR(r.volume.spacing[0], 4e-3, 1e-12);
  EXPECT_EQ(r.scalar_type, "unsigned char");
  ExtractOptions opt;
  const ExtractedSurface s = extract_threshold_surface(r.volume, 50.0, opt);
  const RepairResult repaired = repair_mesh(s.mesh);
  EXPECT_TRUE(repaired.report.check.is_ok()) << repaired.report.check.summary;
  const BoundingBox box = bounding_box(repaired.mesh);
  // A head: 12–26 cm in each direction, within the 19 × 25 × 17 cm field of view.
  for (int a = 0; a < 3; ++a) {
    EXPECT_GT(box.extent()[a], 0.12) << a;
    EXPECT_LT(box.extent()[a], 0.26) << a;
  }
  const double litres = signed_volume(repaired.mesh) * 1e3;
  // The field of view crops the head (48 × 62 × 42 voxels of 4 mm): 1–6 litres.
  EXPECT_GT(litres, 1.0);
  EXPECT_LT(litres, 6.0);
}

// ---- bad input --------------------------------------------------------------------------------

TEST(MriVolumeTest, absent_label_and_empty_threshold_name_the_volume_and_what_is_there) {
  const Volume v = ellipsoid_volume({12, 12, 12}, Eigen::Vector3d::Constant(1e-3), {0.016, -0.014, 0.011},
                                    {0.003, 0.003, 0.003}, 2.0f);
  const Volume copy = v;
  try {
    extract_label_surface(v, 9);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ellipsoid: label 9 is absent (labels present: 0, 2)"),
              std::string::npos) << e.what();
  }
  try {
    extract_threshold_surface(v, 3.0);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("threshold 3 yields nothing"), std::string::npos) << e.what();
  }
  EXPECT_THROW(extract_threshold_surface(v, -1.0), InputError); // everything
  EXPECT_THROW(extract_threshold_surface(v, std::nan("")), InputError);
  ExtractOptions bad;
  bad.keep_components = -1;
  EXPECT_THROW(extract_label_surface(v, 2, bad), InputError);
  bad = {};
  bad.smooth_passband = 0.0;
  EXPECT_THROW(extract_label_surface(v, 2, bad), InputError);
  bad = {};
  bad.target_faces = 2;
  EXPECT_THROW(extract_label_surface(v, 2, bad), InputError);
  Volume broken = v;
  broken.values.pop_back();
  EXPECT_THROW(extract_label_surface(broken, 2), InputError);
  broken = v;
  broken.spacing[1] = 0;
  EXPECT_THROW(extract_label_surface(broken, 2), InputError);
  EXPECT_EQ(v.values, copy.values);
}

TEST(MriVolumeTest, empty_missing_and_non_image_files_are_errors_naming_the_file) {
  test::ScratchDir dir;
  {
    std::ofstream(dir / "empty.nii");
    std::ofstream(dir / "text.mha") << "this is not an image\n";
    std::ofstream(dir / "text.nii") << std::string(400, 'x');
    std::ofstream(dir / "vol.xyz") << "x";
  }
  auto expect_format_error = [](const std::filesystem::path& f) {
    try {
      read_volume(f);
      ADD_FAILURE() << "no error for " << f;
    } catch (const FormatError& e) {
      EXPECT_NE(std::string(e.what()).find(f.filename().string()), std::string::npos) << e.what();
    }
  };
  expect_format_error(dir / "empty.nii");
  expect_format_error(dir / "text.mha");
  expect_format_error(dir / "text.nii");
  EXPECT_THROW(read_volume(dir / "missing.nii"), IoError);
  EXPECT_THROW(read_volume(dir / "vol.xyz"), InputError);
  std::filesystem::create_directories(dir / "empty_dicom");
  EXPECT_THROW(read_volume(dir / "empty_dicom"), FormatError);
  ReadVolumeOptions o;
  o.component = -1;
  EXPECT_THROW(read_volume(dir / "empty.nii", o), InputError);
  EXPECT_EQ(volume_format_from_path("a/b.NII.GZ"), VolumeFormat::nifti);
  EXPECT_EQ(volume_format_from_path("a/b.mhd"), VolumeFormat::metaimage);
  EXPECT_EQ(volume_format_from_path("a/b.nrrd"), VolumeFormat::nrrd);
  EXPECT_EQ(volume_format_from_path("a/b.vti"), VolumeFormat::vti);
  EXPECT_TRUE(is_volume_path("x.nii"));
  EXPECT_FALSE(is_volume_path("x.stl"));
}

} // namespace
} // namespace artimate::mesh
