#pragma once
/// \file
/// \brief Shape measures of a posed tongue: left–right asymmetry about the midsagittal
/// plane, groove depth per coronal slice, displacement from rest and mean curvature — per
/// vertex (the `.vtp` point-data arrays `asymmetry_mm`, `groove_depth_mm`, `displacement_mm`,
/// `mean_curvature`) and per frame (a summary row of the shape CSV).
///
/// **Frames.** Everything is in the model frame (metres in, millimetres out). The slice
/// frame is built from the midsagittal plane: `lateral` is the plane's unit normal (towards
/// the speaker's left, +y in the default model), `axis` the long axis (root → tip, +x)
/// projected into the plane, `up` = axis × lateral (+z). A coronal slice is a plane
/// perpendicular to `axis`.
///
/// **Asymmetry** of a vertex v of the posed surface S is the signed distance from v to the
/// mirror image M(S) of S in the midsagittal plane: positive when v lies outside M(S) (its
/// side bulges further than the other side), negative inside, 0 on a symmetric surface.
/// Signs come from angle-weighted pseudo-normals (Bærentzen & Aanæs 2005), exact for a
/// closed, outward-oriented surface.
///
/// **Groove depth** of a coronal slice: the cross-section's upper outline (the dorsum),
/// its height at the midline (lateral = 0) and its highest points on each side at
/// |lateral| ≥ `lateral_fraction` × that side's half-width; the depth is the height of the
/// line joining those two lateral maxima above the midline point, at the midline (positive:
/// grooved; negative: convex, bunched).
///
/// Typical use, once per animation (the reference precomputes the plane and the rest pose):
///
///     compare::ShapeReference ref(rest_tongue, {});      // plane fitted to the rest tongue
///     for (frame ...) {
///       compare::ShapeFrame s = compare::shape_measures(ref, posed_vertices);
///       // s.asymmetry_mm, s.groove_depth_mm, s.displacement_mm, s.mean_curvature: #V each
///       rows.push_back(s.summary);
///     }
///     write_file_atomic(csv, compare::shape_summary_csv(rows));

#include "mesh/surface_mesh.h"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace artimate::compare {

/// Point-data array names (ParaView users find the measures by these names).
inline constexpr const char* kAsymmetryArray = "asymmetry_mm";
inline constexpr const char* kGrooveDepthArray = "groove_depth_mm";
inline constexpr const char* kDisplacementArray = "displacement_mm";
inline constexpr const char* kMeanCurvatureArray = "mean_curvature";

/// \brief The four measure names in the order above.
std::vector<std::string> shape_measure_names();

/// \brief The unit of a measure for labels ("mm" for the three lengths, "1/mm" for
/// mean_curvature). \throws InputError naming the measure and the known names if unknown
std::string shape_measure_unit(const std::string& name);

/// \brief A plane, model frame.
struct MidsagittalPlane {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   ///< a point on the plane, metres
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY(); ///< unit normal, towards the speaker's left
  /// Signed distance of `p` (metres) to the plane, metres, positive on the normal's side.
  double signed_distance(const Eigen::Vector3d& p) const { return normal.dot(p - point); }
  /// Mirror image of `p` (metres) in the plane.
  Eigen::Vector3d reflect(const Eigen::Vector3d& p) const {
    return p - 2.0 * signed_distance(p) * normal;
  }
};

struct PlaneFitOptions {
  Eigen::Vector3d initial_normal = Eigen::Vector3d::UnitY(); ///< start (and sign) of the normal
  int max_iterations = 200;        ///< mirror-ICP iterations per round (up to 5 rounds)
  double tolerance_m = 1e-10;      ///< stop when the plane moves less than this (metres)
};

/// \brief A fitted plane and how symmetric the surface is about it.
struct PlaneFit {
  MidsagittalPlane plane;
  double rms_m = 0.0; ///< RMS distance of the mirrored vertices to the surface, metres
  int iterations = 0;
};

/// \brief Fits the midsagittal plane to a (rest) surface by mirror ICP: starting from the
/// plane through the vertex centroid with `initial_normal`, the reflected vertices are
/// registered rigidly onto the surface (closest points + Kabsch, iterated); the reflection
/// followed by that motion is the surface's symmetry, whose −1 eigenvector is the new normal
/// and whose mirror pairs' midpoints give the plane's point. Repeated until the plane stops
/// moving. Converges from starts within about 20° of the plane.
/// \param surface closed triangle surface, metres, model frame
/// \throws InputError if the surface has fewer than 4 vertices or no faces, is not well formed,
///   or `initial_normal` is zero or not finite
PlaneFit fit_midsagittal_plane(const mesh::SurfaceMesh& surface, const PlaneFitOptions& options = {});

struct ShapeOptions {
  std::optional<MidsagittalPlane> plane;               ///< given plane; nullopt: fitted to the rest
  PlaneFitOptions plane_fit;                           ///< used when `plane` is nullopt
  Eigen::Vector3d long_axis = Eigen::Vector3d::UnitX(); ///< root → tip, projected into the plane
  int num_slices = 24;          ///< coronal slices over the posed tongue's length, in [1, 1000]
  double lateral_fraction = 0.25; ///< lateral maxima searched at |lateral| ≥ this × half-width, [0, 1)
};

/// \brief The rest tongue and the frames the measures are taken in, precomputed once.
class ShapeReference {
public:
  /// \param rest_tongue closed, outward-oriented surface in the rest pose, metres, model frame
  /// \throws InputError if the mesh is empty or not well formed, the given plane's normal is
  ///   zero or not finite, `long_axis` is (nearly) parallel to the plane normal, or an option
  ///   is out of range
  explicit ShapeReference(const mesh::SurfaceMesh& rest_tongue, const ShapeOptions& options = {});

  const mesh::SurfaceMesh& rest() const { return rest_; }
  const MidsagittalPlane& plane() const { return plane_; }
  double plane_fit_rms_m() const { return plane_fit_rms_m_; } ///< 0 when the plane was given
  const Eigen::Vector3d& axis() const { return axis_; }       ///< unit, root → tip
  const Eigen::Vector3d& up() const { return up_; }           ///< unit, axis × normal
  const ShapeOptions& options() const { return options_; }

private:
  mesh::SurfaceMesh rest_;
  ShapeOptions options_;
  MidsagittalPlane plane_;
  double plane_fit_rms_m_ = 0.0;
  Eigen::Vector3d axis_;
  Eigen::Vector3d up_;
};

/// \brief One coronal slice of a frame.
struct GrooveSlice {
  double position_mm = 0.0;  ///< along the axis from the plane's point, mm
  double fraction = 0.0;     ///< 0 at the root end, 1 at the tip end of the posed tongue
  bool is_valid = false;     ///< false when the cut misses the midline or a side
  double depth_mm = 0.0;     ///< groove depth (NaN when !is_valid), mm
  double midline_height_mm = 0.0; ///< dorsum height at the midline along `up`, mm (NaN if invalid)
};

/// \brief A frame's summary: one row of the shape CSV.
struct ShapeSummary {
  double time_s = 0.0;                ///< set by the caller (shape_measures leaves 0)
  double mean_abs_asymmetry_mm = 0.0; ///< mean over vertices of |asymmetry|
  double max_abs_asymmetry_mm = 0.0;  ///< max over vertices of |asymmetry|
  double mean_displacement_mm = 0.0;
  double max_displacement_mm = 0.0;
  int deepest_groove_slice = -1;      ///< index into ShapeFrame::slices, −1 if none is valid
  double deepest_groove_mm = 0.0;     ///< largest depth over valid slices (NaN if none)
  double deepest_groove_position_mm = 0.0; ///< its position along the axis, mm (NaN if none)
  double deepest_groove_fraction = 0.0;    ///< its position root (0) → tip (1) (NaN if none)
};

/// \brief The measures of one posed frame.
struct ShapeFrame {
  Eigen::VectorXd asymmetry_mm;    ///< #V, signed distance to the mirrored surface, mm
  Eigen::VectorXd groove_depth_mm; ///< #V, groove depth at the vertex's axial position, mm
                                   ///< (linear between valid slice centres, constant beyond;
                                   ///< 0 when no slice is valid)
  Eigen::VectorXd displacement_mm; ///< #V, |posed − rest|, mm
  Eigen::VectorXd mean_curvature;  ///< #V, cotangent-Laplacian mean curvature, 1/mm,
                                   ///< positive where convex (1/r on a sphere of radius r mm)
  std::vector<GrooveSlice> slices; ///< root → tip
  ShapeSummary summary;
};

/// \brief All measures of one frame.
/// \param posed_vertices #V×3 (same #V as the rest tongue), metres, model frame
/// \throws InputError if the row count differs from the rest tongue's or a value is not finite
ShapeFrame shape_measures(const ShapeReference& reference, const Eigen::MatrixX3d& posed_vertices);

/// \brief The per-vertex arrays by name (shape_measure_names() order), for VTK writers.
std::vector<std::pair<std::string, Eigen::VectorXd>> shape_point_arrays(const ShapeFrame& frame);

/// \brief One per-vertex array by name. \throws InputError for an unknown name (listing them)
const Eigen::VectorXd& shape_array(const ShapeFrame& frame, const std::string& name);

/// \brief Per-vertex asymmetry alone (mm), as in ShapeFrame::asymmetry_mm.
/// \throws InputError as shape_measures()
Eigen::VectorXd asymmetry_mm(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces,
                             const MidsagittalPlane& plane);

/// \brief Per-vertex mean curvature alone (1/mm), as in ShapeFrame::mean_curvature.
/// Discrete mean-curvature normal K = (1/2A) Σ (cot α + cot β)(x_i − x_j) with the mixed
/// Voronoi area A (Meyer, Desbrun, Schröder & Barr 2003); H = ½|K|, signed by K · normal.
/// Boundary and unreferenced vertices get 0.
Eigen::VectorXd mean_curvature(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces);

/// \brief The shape CSV: header `frame,time_s,mean_abs_asymmetry_mm,max_abs_asymmetry_mm,
/// mean_displacement_mm,max_displacement_mm,deepest_groove_mm,deepest_groove_position_mm,
/// deepest_groove_fraction` and one row per summary (frame = index), LF line ends, "nan"
/// where undefined.
std::string shape_summary_csv(const std::vector<ShapeSummary>& frames);

} // namespace artimate::compare
