// Surface decimation with OpenMesh or VTK. See mesh/decimate.h.
#include "mesh/decimate.h"

#include "core/error.h"
#include "core/text.h"
#include "mesh/check.h"
#include "mesh/vtk_detail.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModAspectRatioT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#include <vtkNew.h>
#include <vtkQuadricDecimation.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>
#include <vector>

namespace artimate::mesh {

namespace {

// Double-precision positions (OpenMesh's default TriMesh stores floats) and the status and
// normal attributes the decimater and its modules need.
struct Traits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  VertexAttributes(OpenMesh::Attributes::Status);
  EdgeAttributes(OpenMesh::Attributes::Status);
  HalfedgeAttributes(OpenMesh::Attributes::PrevHalfedge);
  FaceAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::Normal);
};
using OmMesh = OpenMesh::TriMesh_ArrayKernelT<Traits>;
using Decimater = OpenMesh::Decimater::DecimaterT<OmMesh>;
using CollapseInfo = OpenMesh::Decimater::CollapseInfoT<OmMesh>;

/// Exposes the decimater's own topology test, for reporting what blocks the collapses left.
class InspectableDecimater : public Decimater {
public:
  // DecimaterT derives virtually from BaseDecimaterT, which this class must construct.
  explicit InspectableDecimater(OmMesh& mesh)
      : OpenMesh::Decimater::BaseDecimaterT<OmMesh>(mesh), Decimater(mesh) {}
  bool is_topologically_legal(const CollapseInfo& ci) { return is_collapse_legal(ci); }
};

std::string format_g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

const double kEquilateralAspect = 2.0 / std::sqrt(3.0);
constexpr double kPi = 3.14159265358979323846;

void check_options(const DecimateOptions& o) {
  if (o.target_faces.has_value() == o.ratio.has_value()) {
    throw InputError("decimation: give a target face count or a ratio (exactly one of them)");
  }
  if (o.target_faces && *o.target_faces < 1) {
    throw InputError("decimation: the target face count must be at least 1, got " +
                     std::to_string(*o.target_faces));
  }
  if (o.ratio && !(std::isfinite(*o.ratio) && *o.ratio > 0.0 && *o.ratio <= 1.0)) {
    throw InputError("decimation: the ratio must lie in (0, 1], got " + format_g(*o.ratio));
  }
  if (o.max_normal_deviation_deg &&
      !(std::isfinite(*o.max_normal_deviation_deg) && *o.max_normal_deviation_deg > 0.0 &&
        *o.max_normal_deviation_deg < 180.0)) {
    throw InputError("decimation: the maximum normal deviation must lie in (0, 180) degrees, got " +
                     format_g(*o.max_normal_deviation_deg));
  }
  if (o.max_aspect_ratio &&
      !(std::isfinite(*o.max_aspect_ratio) && *o.max_aspect_ratio > kEquilateralAspect)) {
    throw InputError("decimation: the maximum aspect ratio must be finite and above 2/sqrt(3) "
                     "= 1.1547 (the equilateral triangle's), got " +
                     format_g(*o.max_aspect_ratio));
  }
}

/// Well-formed (indices in range, finite coordinates, no face repeating a vertex) and, for
/// OpenMesh, an oriented edge- and vertex-manifold surface (OpenMesh's add_face would refuse
/// such faces and print to stderr).
void check_input(const SurfaceMesh& m, DecimationMethod method) {
  if (m.num_faces() == 0) {
    throw InputError("decimation: the surface has no faces");
  }
  require_well_formed(m);
  for (Eigen::Index f = 0; f < m.num_faces(); ++f) {
    const auto a = m.faces(f, 0), b = m.faces(f, 1), c = m.faces(f, 2);
    if (a == b || b == c || a == c) {
      throw InputError("decimation: face " + std::to_string(f) + " repeats a vertex (" +
                       std::to_string(a) + ", " + std::to_string(b) + ", " + std::to_string(c) +
                       ")");
    }
  }
  if (method != DecimationMethod::openmesh) {
    return;
  }
  CheckOptions co;
  co.check_self_intersections = false;
  const MeshCheck check = check_mesh(m, co);
  if (!check.is_manifold || !check.is_consistently_oriented) {
    std::string what;
    if (!check.is_edge_manifold) {
      what += std::to_string(check.num_non_manifold_edges) + " edges used by three or more faces";
    }
    if (!check.is_vertex_manifold) {
      what += std::string(what.empty() ? "" : "; ") +
              std::to_string(check.num_non_manifold_vertices) +
              " vertices where the faces form more than one fan (first: vertex " +
              std::to_string(check.non_manifold_vertices.empty() ? -1 : check.non_manifold_vertices[0]) +
              ")";
    }
    if (!check.is_consistently_oriented) {
      what += std::string(what.empty() ? "" : "; ") + std::to_string(check.num_inconsistent_edges) +
              " edges traversed twice in the same direction (inconsistent orientation)";
    }
    throw InputError("decimation (OpenMesh) needs an oriented manifold surface: " + what);
  }
}

/// Keeps the vertices the faces use, in their original order.
SurfaceMesh compact(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  std::vector<int> remap(static_cast<std::size_t>(V.rows()), -1);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      remap[static_cast<std::size_t>(F(f, k))] = 0;
    }
  }
  int next = 0;
  for (int& r : remap) {
    if (r == 0) {
      r = next++;
    }
  }
  SurfaceMesh out;
  out.vertices.resize(next, 3);
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    if (remap[static_cast<std::size_t>(v)] >= 0) {
      out.vertices.row(remap[static_cast<std::size_t>(v)]) = V.row(v);
    }
  }
  out.faces.resize(F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      out.faces(f, k) = remap[static_cast<std::size_t>(F(f, k))];
    }
  }
  return out;
}

DecimateResult decimate_openmesh(const SurfaceMesh& in, const DecimateOptions& o,
                                 DecimateResult r) {
  // Positions are scaled by a power of two near 1 / (bounding-box diagonal): exact both ways,
  // and it keeps OpenMesh's single-precision priorities and FLT_MIN area test meaningful
  // whatever the unit.
  const Eigen::RowVector3d lo = in.vertices.colwise().minCoeff();
  const Eigen::RowVector3d hi = in.vertices.colwise().maxCoeff();
  const double diagonal = (hi - lo).norm();
  int exponent = 0;
  if (diagonal > 0.0) {
    std::frexp(diagonal, &exponent);
  }
  const double to_unit = std::ldexp(1.0, -exponent);
  const double from_unit = std::ldexp(1.0, exponent);

  OmMesh om;
  std::vector<OmMesh::VertexHandle> handles;
  handles.reserve(static_cast<std::size_t>(in.num_vertices()));
  for (Eigen::Index v = 0; v < in.num_vertices(); ++v) {
    handles.push_back(om.add_vertex(OmMesh::Point(in.vertices(v, 0) * to_unit,
                                                  in.vertices(v, 1) * to_unit,
                                                  in.vertices(v, 2) * to_unit)));
  }
  for (Eigen::Index f = 0; f < in.num_faces(); ++f) {
    const OmMesh::FaceHandle fh =
        om.add_face(handles[static_cast<std::size_t>(in.faces(f, 0))],
                    handles[static_cast<std::size_t>(in.faces(f, 1))],
                    handles[static_cast<std::size_t>(in.faces(f, 2))]);
    if (!fh.is_valid()) { // excluded by check_input(); kept as the last word
      throw InputError("decimation (OpenMesh): face " + std::to_string(f) +
                       " cannot be added (non-manifold or inconsistently oriented)");
    }
  }
  om.update_face_normals();

  InspectableDecimater decimater(om);
  OpenMesh::Decimater::ModQuadricT<OmMesh>::Handle quadric;
  decimater.add(quadric);
  decimater.module(quadric).unset_max_err();
  OpenMesh::Decimater::ModNormalFlippingT<OmMesh>::Handle normal;
  if (o.max_normal_deviation_deg) {
    decimater.add(normal);
    decimater.module(normal).set_max_normal_deviation(*o.max_normal_deviation_deg);
  }
  OpenMesh::Decimater::ModAspectRatioT<OmMesh>::Handle aspect;
  if (o.max_aspect_ratio) {
    decimater.add(aspect);
    decimater.module(aspect).set_aspect_ratio(static_cast<float>(*o.max_aspect_ratio));
    decimater.module(aspect).set_binary(true);
  }
  if (!decimater.initialize()) {
    throw SolverError("decimation (OpenMesh): the decimater could not be initialised");
  }
  const auto t0 = std::chrono::steady_clock::now();
  if (r.input_faces > r.target_faces) {
    r.collapses = static_cast<Eigen::Index>(
        decimater.decimate_to_faces(0, static_cast<std::size_t>(r.target_faces)));
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // What refuses the collapses that are left (before garbage collection invalidates handles).
  for (OmMesh::HalfedgeIter it = om.halfedges_begin(); it != om.halfedges_end(); ++it) {
    if (om.status(om.edge_handle(*it)).deleted() || om.is_boundary(*it)) {
      continue;
    }
    const CollapseInfo ci(om, *it);
    if (!decimater.is_topologically_legal(ci)) {
      ++r.blocked.by_topology;
      continue;
    }
    bool is_legal = true;
    if (normal.is_valid() && decimater.module(normal).collapse_priority(ci) < 0.0f) {
      ++r.blocked.by_normal;
      is_legal = false;
    }
    if (aspect.is_valid() && decimater.module(aspect).collapse_priority(ci) < 0.0f) {
      ++r.blocked.by_aspect;
      is_legal = false;
    }
    r.blocked.legal += is_legal ? 1 : 0;
  }

  om.garbage_collection();
  Eigen::MatrixX3d V(static_cast<Eigen::Index>(om.n_vertices()), 3);
  for (const OmMesh::VertexHandle v : om.vertices()) {
    const OmMesh::Point& p = om.point(v);
    V.row(v.idx()) << p[0] * from_unit, p[1] * from_unit, p[2] * from_unit;
  }
  Eigen::MatrixX3i F(static_cast<Eigen::Index>(om.n_faces()), 3);
  for (const OmMesh::FaceHandle f : om.faces()) {
    int k = 0;
    for (const OmMesh::VertexHandle v : om.fv_range(f)) {
      F(f.idx(), k++) = v.idx();
    }
  }
  r.mesh = compact(V, F);
  r.stopped_by = r.mesh.num_faces() <= r.target_faces ? DecimateStop::target_reached
                                                       : DecimateStop::no_legal_collapse;
  return r;
}

DecimateResult decimate_vtk(const SurfaceMesh& in, DecimateResult r) {
  detail::SilentVtk silent;
  vtkSmartPointer<vtkPolyData> data = detail::to_polydata(in);
  const auto t0 = std::chrono::steady_clock::now();
  if (r.input_faces > r.target_faces) {
    vtkNew<vtkQuadricDecimation> decimate;
    decimate->SetInputData(data);
    decimate->SetTargetReduction(1.0 - double(r.target_faces) / double(r.input_faces));
    decimate->VolumePreservationOn();
    decimate->Update();
    data = decimate->GetOutput();
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const SurfaceMesh out = detail::from_polydata(data, in.name);
  r.mesh = compact(out.vertices, out.faces);
  r.collapses = r.input_vertices - r.mesh.num_vertices();
  r.stopped_by = r.mesh.num_faces() <= r.target_faces ? DecimateStop::target_reached
                                                       : DecimateStop::no_legal_collapse;
  return r;
}

/// The smallest angle (degrees) and the aspect ratio of triangle (a, b, c).
std::pair<double, double> shape_of(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                   const Eigen::Vector3d& c) {
  const Eigen::Vector3d e[3] = {b - a, c - b, a - c};
  const double l[3] = {e[0].norm(), e[1].norm(), e[2].norm()};
  const double area2 = e[0].cross(-e[2]).norm(); // twice the area
  const double longest = std::max({l[0], l[1], l[2]});
  const double aspect = area2 > 0.0 ? longest * longest / area2
                                    : std::numeric_limits<double>::infinity();
  double min_angle = 180.0;
  for (int k = 0; k < 3; ++k) {
    // angle at the corner between edges k and k+2 (the corner the two edges share)
    const Eigen::Vector3d u = e[k], v = -e[(k + 2) % 3];
    const double angle = std::atan2(u.cross(v).norm(), u.dot(v)) * (180.0 / kPi);
    min_angle = std::min(min_angle, angle);
  }
  return {min_angle, aspect};
}

double quantile(std::vector<double> v, double q) {
  const std::size_t k = static_cast<std::size_t>(std::floor(q * double(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

} // namespace

std::string to_string(DecimationMethod method) {
  switch (method) {
  case DecimationMethod::openmesh: return "openmesh";
  case DecimationMethod::vtk: return "vtk";
  }
  return "?";
}

DecimationMethod decimation_method_from_string(const std::string& name) {
  if (name == "openmesh") {
    return DecimationMethod::openmesh;
  }
  if (name == "vtk") {
    return DecimationMethod::vtk;
  }
  throw InputError("unknown decimation method '" + name + "' (expected openmesh or vtk)");
}

std::string to_string(DecimateStop stop) {
  switch (stop) {
  case DecimateStop::target_reached: return "target reached";
  case DecimateStop::no_legal_collapse: return "no legal collapse";
  }
  return "?";
}

DecimateResult decimate(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces,
                        const DecimateOptions& options) {
  check_options(options);
  SurfaceMesh in;
  in.vertices = vertices;
  in.faces = faces;
  check_input(in, options.method);
  in = compact(vertices, faces);

  DecimateResult r;
  r.input_vertices = in.num_vertices();
  r.input_faces = in.num_faces();
  r.target_faces = options.target_faces
                       ? *options.target_faces
                       : std::max<Eigen::Index>(
                             1, static_cast<Eigen::Index>(std::llround(*options.ratio *
                                                                        double(r.input_faces))));
  return options.method == DecimationMethod::openmesh ? decimate_openmesh(in, options, r)
                                                      : decimate_vtk(in, r);
}

TriangleQuality triangle_quality(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces) {
  SurfaceMesh m;
  m.vertices = vertices;
  m.faces = faces;
  if (m.num_faces() == 0) {
    throw InputError("triangle quality: the surface has no faces");
  }
  require_well_formed(m);
  TriangleQuality q;
  q.faces = m.num_faces();
  std::vector<double> angles, aspects;
  angles.reserve(static_cast<std::size_t>(q.faces));
  aspects.reserve(static_cast<std::size_t>(q.faces));
  for (Eigen::Index f = 0; f < q.faces; ++f) {
    const auto [angle, aspect] = shape_of(vertices.row(faces(f, 0)).transpose(),
                                          vertices.row(faces(f, 1)).transpose(),
                                          vertices.row(faces(f, 2)).transpose());
    angles.push_back(angle);
    aspects.push_back(aspect);
    q.below_20_deg += angle < 20.0 ? 1 : 0;
  }
  q.min_angle_deg = *std::min_element(angles.begin(), angles.end());
  q.min_angle_p05_deg = quantile(angles, 0.05);
  q.min_angle_median_deg = quantile(angles, 0.5);
  q.aspect_median = quantile(aspects, 0.5);
  q.aspect_p95 = quantile(aspects, 0.95);
  q.aspect_max = *std::max_element(aspects.begin(), aspects.end());
  return q;
}

} // namespace artimate::mesh
