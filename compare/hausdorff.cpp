// Hausdorff distances through CGAL (see compare/hausdorff.h).
#include "compare/hausdorff.h"

#include "core/error.h"
#include "mesh/check.h"
#include "mesh/measures.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/distance.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace artimate::compare {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using CgalMesh = CGAL::Surface_mesh<Point>;
namespace PMP = CGAL::Polygon_mesh_processing;

std::string name_of(const mesh::SurfaceMesh& m) {
  return m.name.empty() ? std::string("mesh") : "mesh '" + m.name + "'";
}

/// Builds a halfedge mesh from any triangle soup: degenerate faces (which carry no area and
/// cannot change a distance) are dropped and the rest oriented, duplicating non-manifold
/// vertices, so that every input converts.
CgalMesh to_cgal(const mesh::SurfaceMesh& m) {
  mesh::require_well_formed(m);
  std::vector<Point> points;
  points.reserve(static_cast<std::size_t>(m.num_vertices()));
  for (Eigen::Index v = 0; v < m.num_vertices(); ++v) {
    points.emplace_back(m.vertices(v, 0), m.vertices(v, 1), m.vertices(v, 2));
  }
  std::vector<std::array<std::size_t, 3>> polygons;
  for (Eigen::Index f = 0; f < m.num_faces(); ++f) {
    const std::array<std::size_t, 3> p{std::size_t(m.faces(f, 0)), std::size_t(m.faces(f, 1)),
                                       std::size_t(m.faces(f, 2))};
    if (p[0] == p[1] || p[1] == p[2] || p[2] == p[0] ||
        CGAL::collinear(points[p[0]], points[p[1]], points[p[2]])) {
      continue;
    }
    polygons.push_back(p);
  }
  if (polygons.empty()) {
    throw InputError(name_of(m) + ": no non-degenerate face to measure a distance to");
  }
  PMP::orient_polygon_soup(points, polygons);
  CgalMesh cm;
  PMP::polygon_soup_to_polygon_mesh(points, polygons, cm);
  return cm;
}

double bound_for(const mesh::SurfaceMesh& a, const mesh::SurfaceMesh& b,
                 const HausdorffOptions& o) {
  double bound = 0.0;
  if (o.error_bound) {
    bound = *o.error_bound;
  } else {
    if (!(std::isfinite(o.relative_error_bound) && o.relative_error_bound > 0)) {
      throw InputError("relative_error_bound must be finite and positive");
    }
    const double diag = std::max(mesh::bounding_box(a).diagonal(), mesh::bounding_box(b).diagonal());
    bound = o.relative_error_bound * diag;
    if (bound <= 0) {
      bound = o.relative_error_bound; // both meshes are a single point: any bound works
    }
  }
  if (!(std::isfinite(bound) && bound > 0)) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.4g", bound);
    throw InputError(std::string("Hausdorff error bound must be finite and positive, got ") + buf);
  }
  return bound;
}

double one_sided(const CgalMesh& from, const CgalMesh& to, double bound) {
  return PMP::bounded_error_Hausdorff_distance<CGAL::Sequential_tag>(from, to, bound);
}

} // namespace

OneSidedHausdorff hausdorff_one_sided(const mesh::SurfaceMesh& from, const mesh::SurfaceMesh& to,
                                      const HausdorffOptions& options) {
  const CgalMesh a = to_cgal(from);
  const CgalMesh b = to_cgal(to);
  const double bound = bound_for(from, to, options);
  return {one_sided(a, b, bound), bound};
}

HausdorffDistances hausdorff_distances(const mesh::SurfaceMesh& a, const mesh::SurfaceMesh& b,
                                       const HausdorffOptions& options) {
  const CgalMesh ca = to_cgal(a);
  const CgalMesh cb = to_cgal(b);
  const double bound = bound_for(a, b, options);
  HausdorffDistances d;
  d.a_to_b = one_sided(ca, cb, bound);
  d.b_to_a = one_sided(cb, ca, bound);
  d.symmetric = std::max(d.a_to_b, d.b_to_a);
  d.error_bound = bound;
  return d;
}

} // namespace artimate::compare
