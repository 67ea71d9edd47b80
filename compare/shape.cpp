#include "compare/shape.h"

#include "core/error.h"
#include "core/rigid.h"
#include "mesh/check.h"
#include "mesh/laplacian.h"
#include "mesh/measures.h"
#include "mesh/triangle_tree.h"


#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <limits>
#include <memory>
#include <sstream>
#include <unordered_map>

namespace artimate::compare {

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

std::string vec_text(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s << '(' << v.x() << ", " << v.y() << ", " << v.z() << ')';
  return s.str();
}

std::uint64_t edge_key(int i, int j) {
  const auto lo = static_cast<std::uint32_t>(std::min(i, j));
  const auto hi = static_cast<std::uint32_t>(std::max(i, j));
  return (std::uint64_t(lo) << 32) | hi;
}

void require_mesh(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces,
                  const std::string& what) {
  if (vertices.rows() < 3 || faces.rows() < 1) {
    throw InputError("shape: " + what + " has " + std::to_string(vertices.rows()) +
                     " vertices and " + std::to_string(faces.rows()) +
                     " faces (expected a triangle surface)");
  }
  mesh::SurfaceMesh m;
  m.name = what;
  m.vertices = vertices;
  m.faces = faces;
  mesh::require_well_formed(m);
}

Eigen::Vector3d unit_or_throw(const Eigen::Vector3d& v, const std::string& what) {
  const double n = v.norm();
  if (!v.allFinite() || !(n > 1e-12)) {
    throw InputError("shape: " + what + " " + vec_text(v) + " is not a finite non-zero vector");
  }
  return v / n;
}

// The mirror image of a surface: vertices reflected, faces reversed so that it stays
// outward-oriented (a reflection flips orientation).
void mirror(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces,
            const MidsagittalPlane& plane, Eigen::MatrixX3d& out_v, Eigen::MatrixX3i& out_f) {
  out_v.resize(vertices.rows(), 3);
  for (Eigen::Index i = 0; i < vertices.rows(); ++i) {
    out_v.row(i) = plane.reflect(vertices.row(i).transpose()).transpose();
  }
  out_f = faces;
  out_f.col(1) = faces.col(2);
  out_f.col(2) = faces.col(1);
}

Eigen::VectorXd asymmetry_unchecked(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces,
                                    const MidsagittalPlane& plane) {
  Eigen::MatrixX3d mv;
  Eigen::MatrixX3i mf;
  mirror(vertices, faces, plane, mv, mf);
  const mesh::SignedDistance distance(mv, mf);
  Eigen::VectorXd out(vertices.rows());
  for (Eigen::Index i = 0; i < vertices.rows(); ++i) {
    out[i] = 1e3 * distance(vertices.row(i).transpose());
  }
  return out;
}

Eigen::VectorXd mean_curvature_unchecked(const Eigen::MatrixX3d& vertices,
                                         const Eigen::MatrixX3i& faces) {
  const Eigen::Index nv = vertices.rows();
  // (L X)_i = Σ_j w_ij (x_i − x_j) = A_i · H n_i · 2 / 2: the mean-curvature normal times
  // the mixed area (mesh/laplacian.h), zero-area faces left out.
  const mesh::CotangentLaplacian lap = mesh::cotangent_laplacian(vertices, faces);
  const Eigen::MatrixX3d lx = lap.matrix(nv) * vertices;
  const Eigen::VectorXd& area = lap.areas;
  std::unordered_map<std::uint64_t, int> edge_count;
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    if (!lap.is_used_face[static_cast<std::size_t>(f)]) {
      continue;
    }
    for (int c = 0; c < 3; ++c) {
      ++edge_count[edge_key(faces(f, c), faces(f, (c + 1) % 3))];
    }
  }
  std::vector<bool> boundary(static_cast<std::size_t>(nv), false);
  for (const auto& [key, count] : edge_count) {
    if (count != 2) {
      boundary[static_cast<std::size_t>(key >> 32)] = true;
      boundary[static_cast<std::size_t>(key & 0xffffffffu)] = true;
    }
  }
  mesh::SurfaceMesh m;
  m.vertices = vertices;
  m.faces = faces;
  const Eigen::MatrixX3d normals = mesh::vertex_normals(m);
  Eigen::VectorXd h = Eigen::VectorXd::Zero(nv);
  for (Eigen::Index i = 0; i < nv; ++i) {
    if (boundary[static_cast<std::size_t>(i)] || !(area[i] > 0.0)) {
      continue;
    }
    const Eigen::Vector3d kn = lx.row(i).transpose() / area[i]; // = 2 H n
    const double value = 0.5 * kn.norm();
    h[i] = (kn.dot(normals.row(i).transpose()) < 0.0 ? -value : value) * 1e-3; // 1/m → 1/mm
  }
  return h;
}

struct Segment2 {
  double l0, h0, l1, h1; // lateral and height of both ends, metres
};

// Groove depth of one cross-section (segments of the cut in (lateral, height)).
GrooveSlice groove_of(const std::vector<Segment2>& segments, double lateral_fraction) {
  GrooveSlice slice;
  slice.depth_mm = kNan;
  slice.midline_height_mm = kNan;
  double lmax = 0.0, lmin = 0.0;
  double mid = -std::numeric_limits<double>::infinity();
  for (const Segment2& s : segments) {
    lmax = std::max({lmax, s.l0, s.l1});
    lmin = std::min({lmin, s.l0, s.l1});
    // Zero counts as the positive side, so a segment touching the midline at an end is
    // seen by exactly one of the two segments meeting there.
    const bool p0 = s.l0 >= 0.0, p1 = s.l1 >= 0.0;
    if (p0 != p1) {
      const double t = s.l0 / (s.l0 - s.l1);
      mid = std::max(mid, s.h0 + t * (s.h1 - s.h0));
    }
  }
  if (!(lmax > 0.0) || !(lmin < 0.0) || !std::isfinite(mid)) {
    return slice;
  }
  // Highest point on one side (sign = +1 left, −1 right) at |lateral| ≥ threshold: the upper
  // outline is piecewise linear, so its maximum is at a segment end or at the threshold.
  auto side_max = [&](double sign, double threshold, double& at_l) {
    double best = -std::numeric_limits<double>::infinity();
    for (const Segment2& s : segments) {
      const double a0 = sign * s.l0, a1 = sign * s.l1;
      if (a0 >= threshold && s.h0 > best) {
        best = s.h0;
        at_l = s.l0;
      }
      if (a1 >= threshold && s.h1 > best) {
        best = s.h1;
        at_l = s.l1;
      }
      if ((a0 - threshold) * (a1 - threshold) < 0.0) {
        const double t = (threshold - a0) / (a1 - a0);
        const double h = s.h0 + t * (s.h1 - s.h0);
        if (h > best) {
          best = h;
          at_l = sign * threshold;
        }
      }
    }
    return best;
  };
  double l_left = 0.0, l_right = 0.0;
  const double h_left = side_max(1.0, lateral_fraction * lmax, l_left);
  const double h_right = side_max(-1.0, lateral_fraction * -lmin, l_right);
  if (!std::isfinite(h_left) || !std::isfinite(h_right)) {
    return slice;
  }
  const double span = l_left - l_right;
  const double line = span > 0.0 ? h_right + (h_left - h_right) * (0.0 - l_right) / span
                                  : 0.5 * (h_left + h_right);
  slice.is_valid = true;
  slice.depth_mm = 1e3 * (line - mid);
  slice.midline_height_mm = 1e3 * mid;
  return slice;
}

std::vector<GrooveSlice> groove_slices(const ShapeReference& ref, const Eigen::MatrixX3d& v,
                                       Eigen::VectorXd& axial) {
  const MidsagittalPlane& plane = ref.plane();
  const Eigen::MatrixX3i& faces = ref.rest().faces;
  const Eigen::Index nv = v.rows();
  axial.resize(nv);
  Eigen::VectorXd lateral(nv), height(nv);
  for (Eigen::Index i = 0; i < nv; ++i) {
    const Eigen::Vector3d d = v.row(i).transpose() - plane.point;
    axial[i] = ref.axis().dot(d);
    lateral[i] = plane.normal.dot(d);
    height[i] = ref.up().dot(d);
  }
  const double amin = axial.minCoeff(), amax = axial.maxCoeff();
  const int n = ref.options().num_slices;
  const double step = (amax - amin) / n;
  std::vector<double> centre(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    centre[static_cast<std::size_t>(k)] = amin + (k + 0.5) * step;
  }
  std::vector<std::vector<Segment2>> cuts(static_cast<std::size_t>(n));
  if (step > 0.0) {
    for (Eigen::Index f = 0; f < faces.rows(); ++f) {
      const int idx[3] = {faces(f, 0), faces(f, 1), faces(f, 2)};
      const double lo = std::min({axial[idx[0]], axial[idx[1]], axial[idx[2]]});
      const double hi = std::max({axial[idx[0]], axial[idx[1]], axial[idx[2]]});
      const int k0 = std::max(0, static_cast<int>(std::floor((lo - amin) / step - 0.5)));
      const int k1 = std::min(n - 1, static_cast<int>(std::ceil((hi - amin) / step - 0.5)));
      for (int k = k0; k <= k1; ++k) {
        const double c = centre[static_cast<std::size_t>(k)];
        double pts[2][2];
        int np = 0;
        for (int e = 0; e < 3 && np < 2; ++e) {
          const int i = idx[e], j = idx[(e + 1) % 3];
          const double si = axial[i] - c, sj = axial[j] - c;
          // Zero counts as positive (a consistent perturbation): each crossing triangle
          // yields exactly two points, and a vertex on the plane is shared consistently.
          if ((si >= 0.0) != (sj >= 0.0)) {
            const double t = si / (si - sj);
            pts[np][0] = lateral[i] + t * (lateral[j] - lateral[i]);
            pts[np][1] = height[i] + t * (height[j] - height[i]);
            ++np;
          }
        }
        if (np == 2) {
          cuts[static_cast<std::size_t>(k)].push_back({pts[0][0], pts[0][1], pts[1][0], pts[1][1]});
        }
      }
    }
  }
  std::vector<GrooveSlice> slices;
  for (int k = 0; k < n; ++k) {
    GrooveSlice s = groove_of(cuts[static_cast<std::size_t>(k)], ref.options().lateral_fraction);
    s.position_mm = 1e3 * centre[static_cast<std::size_t>(k)];
    s.fraction = (k + 0.5) / n;
    slices.push_back(s);
  }
  return slices;
}

} // namespace

std::vector<std::string> shape_measure_names() {
  return {kAsymmetryArray, kGrooveDepthArray, kDisplacementArray, kMeanCurvatureArray};
}

std::string shape_measure_unit(const std::string& name) {
  if (name == kAsymmetryArray || name == kGrooveDepthArray || name == kDisplacementArray) {
    return "mm";
  }
  if (name == kMeanCurvatureArray) {
    return "1/mm";
  }
  throw InputError("shape: unknown measure '" + name + "' (expected " + kAsymmetryArray +
                   ", " + kGrooveDepthArray + ", " + kDisplacementArray + " or " +
                   kMeanCurvatureArray + ")");
}

PlaneFit fit_midsagittal_plane(const mesh::SurfaceMesh& surface, const PlaneFitOptions& options) {
  if (surface.num_vertices() < 4 || surface.num_faces() < 1) {
    throw InputError("shape: cannot fit a midsagittal plane to '" + surface.name + "' with " +
                     std::to_string(surface.num_vertices()) + " vertices and " +
                     std::to_string(surface.num_faces()) + " faces (expected ≥ 4 and ≥ 1)");
  }
  mesh::require_well_formed(surface);
  Eigen::Vector3d normal = unit_or_throw(options.initial_normal, "initial plane normal");
  if (options.max_iterations < 1 || !(options.tolerance_m >= 0.0)) {
    throw InputError("shape: plane fit needs max_iterations ≥ 1 (got " +
                     std::to_string(options.max_iterations) + ") and tolerance_m ≥ 0");
  }
  const Eigen::MatrixX3d& v = surface.vertices;
  const Eigen::Index nv = v.rows();
  const mesh::SignedDistance distance(v, surface.faces);
  MidsagittalPlane plane;
  plane.normal = normal;
  plane.point = v.colwise().mean().transpose();
  PlaneFit fit;
  // Mirror ICP: the surface reflected in the current plane is registered rigidly (Kabsch)
  // onto itself; reflection followed by that rigid motion is the surface's symmetry, whose
  // symmetric linear part has the plane normal as its −1 eigenvector. Registering rather than
  // refitting the plane from closest-point pairs directly matters: a tilted start offsets
  // the closest points tangentially, which biases a direct fit towards the long axis.
  for (int round = 0; round < 5; ++round) {
    Eigen::MatrixX3d mirrored(nv, 3);
    for (Eigen::Index i = 0; i < nv; ++i) {
      mirrored.row(i) = plane.reflect(v.row(i).transpose()).transpose();
    }
    RigidTransform t = RigidTransform::identity();
    Eigen::MatrixX3d moved = mirrored, closest(nv, 3);
    for (int it = 0; it < options.max_iterations; ++it) {
      for (Eigen::Index i = 0; i < nv; ++i) {
        mesh::SurfacePoint q;
        distance(moved.row(i).transpose(), &q);
        closest.row(i) = q.point.transpose();
      }
      t = fit_rigid(mirrored, closest).transform;
      double change = 0.0;
      for (Eigen::Index i = 0; i < nv; ++i) {
        const Eigen::Vector3d next = t.apply(mirrored.row(i).transpose());
        change = std::max(change, (next - moved.row(i).transpose()).norm());
        moved.row(i) = next.transpose();
      }
      ++fit.iterations;
      if (change <= options.tolerance_m) {
        break;
      }
    }
    // symmetry(p) = t(reflect(p)); its linear part is R_t · (I − 2nnᵀ).
    const Eigen::Matrix3d reflection =
        Eigen::Matrix3d::Identity() - 2.0 * plane.normal * plane.normal.transpose();
    const Eigen::Matrix3d linear = t.rotation * reflection;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (linear + linear.transpose()));
    Eigen::Vector3d n = eig.eigenvectors().col(0).normalized();
    if (n.dot(plane.normal) < 0.0) {
      n = -n;
    }
    MidsagittalPlane next;
    next.normal = n;
    next.point = 0.5 * (v + moved).colwise().mean().transpose(); // midpoints of mirror pairs
    const double extent = (v.colwise().maxCoeff() - v.colwise().minCoeff()).norm();
    const double shift = (next.normal - plane.normal).norm() * extent +
                         std::abs(next.signed_distance(plane.point));
    plane = next;
    if (shift <= options.tolerance_m) {
      break;
    }
  }
  // Report the symmetry of the final plane.
  double sq = 0.0;
  for (Eigen::Index i = 0; i < nv; ++i) {
    const double d = distance(plane.reflect(v.row(i).transpose()));
    sq += d * d;
  }
  fit.rms_m = std::sqrt(sq / double(nv));
  fit.plane = plane;
  return fit;
}

ShapeReference::ShapeReference(const mesh::SurfaceMesh& rest_tongue, const ShapeOptions& options)
    : rest_(rest_tongue), options_(options) {
  require_mesh(rest_.vertices, rest_.faces, rest_.name.empty() ? "rest tongue" : rest_.name);
  if (options.num_slices < 1 || options.num_slices > 1000) {
    throw InputError("shape: num_slices " + std::to_string(options.num_slices) +
                     " out of range [1, 1000]");
  }
  if (!(options.lateral_fraction >= 0.0 && options.lateral_fraction < 1.0)) {
    throw InputError("shape: lateral_fraction " + std::to_string(options.lateral_fraction) +
                     " out of range [0, 1)");
  }
  const Eigen::Vector3d axis_in = unit_or_throw(options.long_axis, "long axis");
  if (options.plane) {
    if (!options.plane->point.allFinite()) {
      throw InputError("shape: midsagittal plane point " + vec_text(options.plane->point) +
                       " is not finite");
    }
    plane_.point = options.plane->point;
    plane_.normal = unit_or_throw(options.plane->normal, "midsagittal plane normal");
  } else {
    const PlaneFit fit = fit_midsagittal_plane(rest_, options.plane_fit);
    plane_ = fit.plane;
    plane_fit_rms_m_ = fit.rms_m;
  }
  const Eigen::Vector3d projected = axis_in - axis_in.dot(plane_.normal) * plane_.normal;
  if (projected.norm() < 1e-3) {
    throw InputError("shape: long axis " + vec_text(options.long_axis) +
                     " is (nearly) parallel to the midsagittal plane normal " +
                     vec_text(plane_.normal));
  }
  axis_ = projected.normalized();
  up_ = axis_.cross(plane_.normal);
}

ShapeFrame shape_measures(const ShapeReference& reference, const Eigen::MatrixX3d& posed_vertices) {
  const mesh::SurfaceMesh& rest = reference.rest();
  if (posed_vertices.rows() != rest.num_vertices()) {
    throw InputError("shape: posed tongue has " + std::to_string(posed_vertices.rows()) +
                     " vertices, the rest tongue " + std::to_string(rest.num_vertices()));
  }
  if (!posed_vertices.allFinite()) {
    for (Eigen::Index i = 0; i < posed_vertices.rows(); ++i) {
      if (!posed_vertices.row(i).allFinite()) {
        throw InputError("shape: posed vertex " + std::to_string(i) + " " +
                         vec_text(posed_vertices.row(i).transpose()) + " is not finite");
      }
    }
  }
  ShapeFrame out;
  out.asymmetry_mm = asymmetry_unchecked(posed_vertices, rest.faces, reference.plane());
  out.displacement_mm = 1e3 * (posed_vertices - rest.vertices).rowwise().norm();
  out.mean_curvature = mean_curvature_unchecked(posed_vertices, rest.faces);

  Eigen::VectorXd axial;
  out.slices = groove_slices(reference, posed_vertices, axial);
  std::vector<double> at, depth; // valid slice centres (m) and depths (mm), increasing
  for (const GrooveSlice& s : out.slices) {
    if (s.is_valid) {
      at.push_back(1e-3 * s.position_mm);
      depth.push_back(s.depth_mm);
    }
  }
  out.groove_depth_mm = Eigen::VectorXd::Zero(posed_vertices.rows());
  if (!at.empty()) {
    for (Eigen::Index i = 0; i < axial.size(); ++i) {
      const double a = axial[i];
      const auto hi = std::upper_bound(at.begin(), at.end(), a);
      if (hi == at.begin()) {
        out.groove_depth_mm[i] = depth.front();
      } else if (hi == at.end()) {
        out.groove_depth_mm[i] = depth.back();
      } else {
        const std::size_t k = static_cast<std::size_t>(hi - at.begin());
        const double t = (a - at[k - 1]) / (at[k] - at[k - 1]);
        out.groove_depth_mm[i] = depth[k - 1] + t * (depth[k] - depth[k - 1]);
      }
    }
  }

  ShapeSummary& s = out.summary;
  const Eigen::Index nv = posed_vertices.rows();
  s.mean_abs_asymmetry_mm = out.asymmetry_mm.cwiseAbs().sum() / double(nv);
  s.max_abs_asymmetry_mm = out.asymmetry_mm.cwiseAbs().maxCoeff();
  s.mean_displacement_mm = out.displacement_mm.sum() / double(nv);
  s.max_displacement_mm = out.displacement_mm.maxCoeff();
  s.deepest_groove_mm = kNan;
  s.deepest_groove_position_mm = kNan;
  s.deepest_groove_fraction = kNan;
  for (std::size_t k = 0; k < out.slices.size(); ++k) {
    const GrooveSlice& g = out.slices[k];
    if (g.is_valid && (s.deepest_groove_slice < 0 || g.depth_mm > s.deepest_groove_mm)) {
      s.deepest_groove_slice = static_cast<int>(k);
      s.deepest_groove_mm = g.depth_mm;
      s.deepest_groove_position_mm = g.position_mm;
      s.deepest_groove_fraction = g.fraction;
    }
  }
  return out;
}

std::vector<std::pair<std::string, Eigen::VectorXd>> shape_point_arrays(const ShapeFrame& frame) {
  return {{kAsymmetryArray, frame.asymmetry_mm},
          {kGrooveDepthArray, frame.groove_depth_mm},
          {kDisplacementArray, frame.displacement_mm},
          {kMeanCurvatureArray, frame.mean_curvature}};
}

const Eigen::VectorXd& shape_array(const ShapeFrame& frame, const std::string& name) {
  shape_measure_unit(name); // throws for an unknown name
  if (name == kAsymmetryArray) {
    return frame.asymmetry_mm;
  }
  if (name == kGrooveDepthArray) {
    return frame.groove_depth_mm;
  }
  if (name == kDisplacementArray) {
    return frame.displacement_mm;
  }
  return frame.mean_curvature;
}

Eigen::VectorXd asymmetry_mm(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces,
                             const MidsagittalPlane& plane) {
  require_mesh(vertices, faces, "surface");
  if (!plane.point.allFinite()) {
    throw InputError("shape: midsagittal plane point " + vec_text(plane.point) + " is not finite");
  }
  MidsagittalPlane p = plane;
  p.normal = unit_or_throw(plane.normal, "midsagittal plane normal");
  return asymmetry_unchecked(vertices, faces, p);
}

Eigen::VectorXd mean_curvature(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces) {
  require_mesh(vertices, faces, "surface");
  return mean_curvature_unchecked(vertices, faces);
}

std::string shape_summary_csv(const std::vector<ShapeSummary>& frames) {
  std::ostringstream out;
  out << "frame,time_s,mean_abs_asymmetry_mm,max_abs_asymmetry_mm,mean_displacement_mm,"
         "max_displacement_mm,deepest_groove_mm,deepest_groove_position_mm,"
         "deepest_groove_fraction\n";
  auto num = [&](double v, int decimals) {
    if (std::isnan(v)) {
      out << "nan";
    } else {
      out << std::fixed << std::setprecision(decimals) << v;
    }
  };
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const ShapeSummary& s = frames[f];
    out << f << ',';
    num(s.time_s, 6);
    for (double v : {s.mean_abs_asymmetry_mm, s.max_abs_asymmetry_mm, s.mean_displacement_mm,
                     s.max_displacement_mm, s.deepest_groove_mm, s.deepest_groove_position_mm}) {
      out << ',';
      num(v, 4);
    }
    out << ',';
    num(s.deepest_groove_fraction, 4);
    out << '\n';
  }
  return out.str();
}

} // namespace artimate::compare
