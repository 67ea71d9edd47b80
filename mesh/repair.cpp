// Repair and remeshing through CGAL's Polygon Mesh Processing (see mesh/repair.h).
//
// Fairing (and the smoothing step of self-intersection removal) solve sparse systems with
// Eigen, which CGAL only uses when CGAL_EIGEN3_ENABLED is defined.
#ifndef CGAL_EIGEN3_ENABLED
#define CGAL_EIGEN3_ENABLED
#endif

#include "mesh/repair.h"

#include "core/error.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/detect_features.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Polygon_mesh_processing/repair_degeneracies.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/repair_self_intersections.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <string>
#include <vector>

namespace artimate::mesh {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using CgalMesh = CGAL::Surface_mesh<Point>;
using Polygon = std::array<std::size_t, 3>;
namespace PMP = CGAL::Polygon_mesh_processing;

std::string label(const SurfaceMesh& mesh) {
  return mesh.name.empty() ? std::string("mesh") : mesh.name;
}

std::string format_g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

struct SoupConversion {
  CgalMesh mesh;
  Eigen::Index merged = 0;
  Eigen::Index removed_faces = 0;
  bool orientable = true;
  bool flipped = false; ///< orient_polygon_soup reversed some polygons
};

/// SurfaceMesh → CGAL::Surface_mesh through a polygon soup: coincident points merged,
/// degenerate and duplicate polygons dropped, polygons oriented consistently (non-manifold
/// vertices duplicated) so that the halfedge structure can be built from any input.
SoupConversion to_cgal(const SurfaceMesh& m) {
  SoupConversion out;
  std::vector<Point> points;
  points.reserve(static_cast<std::size_t>(m.num_vertices()));
  for (Eigen::Index v = 0; v < m.num_vertices(); ++v) {
    points.emplace_back(m.vertices(v, 0), m.vertices(v, 1), m.vertices(v, 2));
  }
  std::vector<Polygon> polygons;
  polygons.reserve(static_cast<std::size_t>(m.num_faces()));
  for (Eigen::Index f = 0; f < m.num_faces(); ++f) {
    polygons.push_back({std::size_t(m.faces(f, 0)), std::size_t(m.faces(f, 1)),
                        std::size_t(m.faces(f, 2))});
  }
  // Only vertices referenced by a face count as merged (repair drops unreferenced ones too).
  std::vector<char> used(points.size(), 0);
  for (const Polygon& p : polygons) {
    for (std::size_t i : p) {
      used[i] = 1;
    }
  }
  const auto referenced = static_cast<Eigen::Index>(std::count(used.begin(), used.end(), 1));
  PMP::repair_polygon_soup(points, polygons);
  out.merged = referenced - static_cast<Eigen::Index>(points.size());
  out.removed_faces = m.num_faces() - static_cast<Eigen::Index>(polygons.size());

  std::vector<std::array<Point, 3>> before;
  before.reserve(polygons.size());
  for (const Polygon& p : polygons) {
    before.push_back({points[p[0]], points[p[1]], points[p[2]]});
  }
  out.orientable = PMP::orient_polygon_soup(points, polygons);
  for (std::size_t i = 0; i < polygons.size() && !out.flipped; ++i) {
    const Polygon& p = polygons[i];
    // Same cyclic order means one of three rotations matches.
    bool same = false;
    for (int r = 0; r < 3 && !same; ++r) {
      same = points[p[0]] == before[i][r] && points[p[1]] == before[i][(r + 1) % 3] &&
             points[p[2]] == before[i][(r + 2) % 3];
    }
    out.flipped = !same;
  }
  PMP::polygon_soup_to_polygon_mesh(points, polygons, out.mesh);
  return out;
}

SurfaceMesh from_cgal(CgalMesh cm, const SurfaceMesh& like) {
  cm.collect_garbage();
  SurfaceMesh out;
  out.name = like.name;
  out.landmarks = like.landmarks;
  out.vertices.resize(static_cast<Eigen::Index>(cm.number_of_vertices()), 3);
  for (CgalMesh::Vertex_index v : cm.vertices()) {
    const Point& p = cm.point(v);
    out.vertices.row(static_cast<Eigen::Index>(v.idx())) << p.x(), p.y(), p.z();
  }
  out.faces.resize(static_cast<Eigen::Index>(cm.number_of_faces()), 3);
  Eigen::Index row = 0;
  for (CgalMesh::Face_index f : cm.faces()) {
    int k = 0;
    for (CgalMesh::Vertex_index v : CGAL::vertices_around_face(cm.halfedge(f), cm)) {
      if (k < 3) {
        out.faces(row, k) = static_cast<int>(v.idx());
      }
      ++k;
    }
    ++row;
  }
  return out;
}

void check_check_options(const CheckOptions& o) {
  if (o.max_reported_pairs < 1 || o.max_reported_faces < 0) {
    throw InputError("check options: max_reported_pairs must be ≥ 1 and max_reported_faces ≥ 0");
  }
}

} // namespace

RepairResult repair_mesh(const SurfaceMesh& mesh, const RepairOptions& options) {
  require_well_formed(mesh);
  if (mesh.num_faces() == 0) {
    throw InputError(label(mesh) + ": no faces to repair");
  }
  if (options.max_hole_edges && *options.max_hole_edges < 3) {
    throw InputError("max_hole_edges must be ≥ 3, got " + std::to_string(*options.max_hole_edges));
  }
  check_check_options(options.check);

  RepairResult result;
  RepairReport& report = result.report;
  SoupConversion soup = to_cgal(mesh);
  report.num_merged_vertices = soup.merged;
  report.num_removed_faces = soup.removed_faces;
  report.was_orientable = soup.orientable;
  report.was_reoriented = soup.flipped;
  CgalMesh& cm = soup.mesh;
  if (cm.number_of_faces() == 0) {
    throw TopologyError(label(mesh) + ": cannot be repaired: every face is degenerate");
  }

  if (options.remove_degenerate_faces) {
    const auto before = cm.number_of_faces();
    PMP::remove_degenerate_faces(cm);
    cm.collect_garbage();
    report.num_removed_faces += static_cast<Eigen::Index>(before) -
                                static_cast<Eigen::Index>(cm.number_of_faces());
    if (cm.number_of_faces() == 0) {
      throw TopologyError(label(mesh) + ": cannot be repaired: every face is degenerate");
    }
  }

  if (options.fill_holes) {
    std::vector<CgalMesh::Halfedge_index> borders;
    PMP::extract_boundary_cycles(cm, std::back_inserter(borders));
    report.num_holes = static_cast<Eigen::Index>(borders.size());
    for (CgalMesh::Halfedge_index h : borders) {
      Eigen::Index n = 0;
      for (CgalMesh::Halfedge_index hc : CGAL::halfedges_around_face(h, cm)) {
        (void)hc;
        ++n;
      }
      if (options.max_hole_edges && n > *options.max_hole_edges) {
        continue;
      }
      std::vector<CgalMesh::Face_index> patch_faces;
      std::vector<CgalMesh::Vertex_index> patch_vertices;
      if (options.fair_holes) {
        const bool faired = std::get<0>(PMP::triangulate_refine_and_fair_hole(
            cm, h, std::back_inserter(patch_faces), std::back_inserter(patch_vertices)));
        report.all_fairings_succeeded = report.all_fairings_succeeded && faired;
      } else {
        PMP::triangulate_and_refine_hole(cm, h, std::back_inserter(patch_faces),
                                         std::back_inserter(patch_vertices));
      }
      if (!patch_faces.empty()) {
        ++report.num_holes_filled;
        report.num_hole_faces_added += static_cast<Eigen::Index>(patch_faces.size());
      }
    }
  }

  if (options.remove_self_intersections) {
    std::vector<std::pair<CgalMesh::Face_index, CgalMesh::Face_index>> pairs;
    PMP::self_intersections(cm.faces(), cm, std::back_inserter(pairs));
    report.num_self_intersecting_pairs_before = static_cast<Eigen::Index>(pairs.size());
    if (!pairs.empty()) {
      PMP::experimental::remove_self_intersections(cm);
      cm.collect_garbage();
      report.self_intersections_removed = !PMP::does_self_intersect(cm);
    }
  }

  if (options.orient_outward && CGAL::is_closed(cm)) {
    const double before = PMP::volume(cm);
    PMP::orient_to_bound_a_volume(cm);
    const double after = PMP::volume(cm);
    if (std::abs(after - before) > 1e-9 * std::max(std::abs(before), std::abs(after))) {
      report.was_reoriented = true;
    }
  }

  result.mesh = from_cgal(std::move(cm), mesh);
  if (result.mesh.num_faces() == 0) {
    throw TopologyError(label(mesh) + ": cannot be repaired: no face is left");
  }
  report.check = check_mesh(result.mesh, options.check);
  if (options.require_valid && !report.check.is_ok()) {
    throw TopologyError(label(mesh) + ": cannot be repaired into a closed, outward-oriented "
                                      "surface: " + report.check.summary);
  }
  return result;
}

RemeshResult remesh_isotropic(const SurfaceMesh& mesh, double target_edge_length,
                              const RemeshOptions& options) {
  require_well_formed(mesh);
  if (mesh.num_faces() == 0) {
    throw InputError(label(mesh) + ": no faces to remesh");
  }
  const double diagonal = bounding_box(mesh).diagonal();
  if (!(std::isfinite(target_edge_length) && target_edge_length > 0)) {
    throw InputError("target edge length must be finite and positive, got " +
                     format_g(target_edge_length));
  }
  if (target_edge_length < 1e-4 * diagonal) {
    throw InputError("target edge length " + format_g(target_edge_length) +
                     " m is below 1e-4 of the bounding-box diagonal (" + format_g(diagonal) +
                     " m): the result would have more than ~10^9 faces");
  }
  if (options.iterations < 1 || options.iterations > 100 || options.relaxation_steps < 0) {
    throw InputError("remesh options: iterations must be in [1, 100] and relaxation_steps ≥ 0");
  }
  if (options.keep_sharp_edges &&
      !(options.sharp_angle_deg > 0 && options.sharp_angle_deg < 180)) {
    throw InputError("sharp_angle_deg must be in (0, 180), got " + format_g(options.sharp_angle_deg));
  }
  check_check_options(options.check);

  RemeshResult result;
  result.before = edge_length_stats(mesh);
  SoupConversion soup = to_cgal(mesh);
  if (!soup.orientable) {
    throw InputError(label(mesh) + ": cannot be remeshed: not orientable or not manifold "
                                   "(run repair first)");
  }
  CgalMesh& cm = soup.mesh;
  auto constrained = cm.add_property_map<CgalMesh::Edge_index, bool>("e:constrained", false).first;
  if (options.keep_sharp_edges) {
    PMP::detect_sharp_edges(cm, options.sharp_angle_deg, constrained);
  }
  PMP::isotropic_remeshing(cm.faces(), target_edge_length, cm,
                           CGAL::parameters::number_of_iterations(
                               static_cast<unsigned int>(options.iterations))
                               .number_of_relaxation_steps(
                                   static_cast<unsigned int>(options.relaxation_steps))
                               .edge_is_constrained_map(constrained)
                               .protect_constraints(false));
  result.mesh = from_cgal(std::move(cm), mesh);
  result.after = edge_length_stats(result.mesh);
  result.check = check_mesh(result.mesh, options.check);
  if (options.require_valid && !result.check.is_ok()) {
    throw TopologyError(label(mesh) + ": remeshing did not give a closed, outward-oriented "
                                      "surface: " + result.check.summary);
  }
  return result;
}

} // namespace artimate::mesh
