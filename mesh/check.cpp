#include "mesh/check.h"

#include "core/disjoint_sets.h"
#include "core/error.h"
#include "mesh/edges.h"
#include "mesh/measures.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

namespace artimate::mesh {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using CgalMesh = CGAL::Surface_mesh<Point>;
namespace PMP = CGAL::Polygon_mesh_processing;

std::string mesh_label(const SurfaceMesh& mesh) {
  return mesh.name.empty() ? std::string("mesh") : "mesh '" + mesh.name + "'";
}

std::string format_g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string plural(Eigen::Index n, const char* singular, const char* plural_form) {
  return std::to_string(n) + " " + (n == 1 ? singular : plural_form);
}

bool has_repeated_index(const SurfaceMesh& mesh, Eigen::Index f) {
  return mesh.faces(f, 0) == mesh.faces(f, 1) || mesh.faces(f, 1) == mesh.faces(f, 2) ||
         mesh.faces(f, 2) == mesh.faces(f, 0);
}

Point to_point(const SurfaceMesh& mesh, Eigen::Index v) {
  return Point(mesh.vertices(v, 0), mesh.vertices(v, 1), mesh.vertices(v, 2));
}

/// Number of connected pieces of each vertex's link (the opposite edges of its faces);
/// more than one means the faces around the vertex do not form a single fan.
std::vector<int> link_component_counts(const SurfaceMesh& mesh) {
  const auto nv = static_cast<std::size_t>(mesh.num_vertices());
  std::vector<int> offsets(nv + 1, 0);
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    if (has_repeated_index(mesh, f)) {
      continue; // a collapsed face has no proper link edge
    }
    for (int k = 0; k < 3; ++k) {
      ++offsets[static_cast<std::size_t>(mesh.faces(f, k)) + 1];
    }
  }
  std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
  std::vector<std::pair<int, int>> link(static_cast<std::size_t>(offsets.back()));
  std::vector<int> fill(offsets.begin(), offsets.end() - 1);
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    if (has_repeated_index(mesh, f)) {
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.faces(f, k);
      link[static_cast<std::size_t>(fill[v]++)] = {mesh.faces(f, (k + 1) % 3),
                                                   mesh.faces(f, (k + 2) % 3)};
    }
  }

  std::vector<int> counts(nv, 0);
  std::vector<int> nodes;
  DisjointSets sets;
  for (std::size_t v = 0; v < nv; ++v) {
    const auto begin = link.begin() + offsets[v];
    const auto end = link.begin() + offsets[v + 1];
    if (begin == end) {
      continue;
    }
    nodes.clear();
    for (auto it = begin; it != end; ++it) {
      nodes.push_back(it->first);
      nodes.push_back(it->second);
    }
    std::sort(nodes.begin(), nodes.end());
    nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
    sets.reset(static_cast<int>(nodes.size()));
    auto slot = [&nodes](int vertex) {
      return static_cast<int>(std::lower_bound(nodes.begin(), nodes.end(), vertex) - nodes.begin());
    };
    int pieces = static_cast<int>(nodes.size());
    for (auto it = begin; it != end; ++it) {
      if (sets.unite(slot(it->first), slot(it->second))) {
        --pieces;
      }
    }
    counts[v] = pieces;
  }
  return counts;
}

/// Per-component signed volumes about one common reference point (so they add up).
std::vector<double> component_volumes(const SurfaceMesh& mesh, const MeshComponents& comps) {
  std::vector<double> six_volume(static_cast<std::size_t>(comps.count), 0.0);
  if (mesh.num_faces() == 0) {
    return six_volume;
  }
  const Eigen::Vector3d o = bounding_box(mesh).centre();
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(f, 0)).transpose() - o;
    const Eigen::Vector3d b = mesh.vertices.row(mesh.faces(f, 1)).transpose() - o;
    const Eigen::Vector3d c = mesh.vertices.row(mesh.faces(f, 2)).transpose() - o;
    six_volume[static_cast<std::size_t>(comps.face_label(f))] += a.dot(b.cross(c));
  }
  for (double& v : six_volume) {
    v /= 6.0;
  }
  return six_volume;
}

/// True if component `c` lies inside the rest of the mesh (a cavity): the winding number
/// of one of its vertices with respect to the other components is about 1.
bool is_cavity(const SurfaceMesh& mesh, const MeshComponents& comps, int c) {
  SurfaceMesh rest;
  rest.vertices = mesh.vertices;
  std::vector<Eigen::Index> keep;
  Eigen::Index probe = -1;
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    if (comps.face_label(f) != c) {
      keep.push_back(f);
    } else if (probe < 0) {
      probe = mesh.faces(f, 0);
    }
  }
  if (keep.empty() || probe < 0) {
    return false;
  }
  rest.faces.resize(static_cast<Eigen::Index>(keep.size()), 3);
  for (std::size_t i = 0; i < keep.size(); ++i) {
    rest.faces.row(static_cast<Eigen::Index>(i)) = mesh.faces.row(keep[i]);
  }
  return winding_number(rest, mesh.vertices.row(probe).transpose()) > 0.5;
}

struct SelfIntersectionResult {
  std::vector<FacePair> pairs;
};

SelfIntersectionResult find_self_intersections(const SurfaceMesh& mesh,
                                               const std::vector<char>& degenerate, int max_pairs) {
  std::vector<Point> points;
  points.reserve(static_cast<std::size_t>(mesh.num_vertices()));
  for (Eigen::Index v = 0; v < mesh.num_vertices(); ++v) {
    points.push_back(to_point(mesh, v));
  }
  std::vector<std::vector<std::size_t>> polygons;
  std::vector<Eigen::Index> polygon_face;
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    if (has_repeated_index(mesh, f)) {
      continue; // Surface_mesh cannot hold them; they are reported as degenerate instead
    }
    polygons.push_back({static_cast<std::size_t>(mesh.faces(f, 0)),
                        static_cast<std::size_t>(mesh.faces(f, 1)),
                        static_cast<std::size_t>(mesh.faces(f, 2))});
    polygon_face.push_back(f);
  }
  SelfIntersectionResult result;
  if (polygons.empty()) {
    return result;
  }
  // A halfedge structure needs a combinatorial manifold: orient_polygon_soup flips faces
  // and splits singular vertices as needed. Orientation does not matter for intersections,
  // and it keeps the polygon order, so CGAL face i is polygon i.
  PMP::orient_polygon_soup(points, polygons);
  CgalMesh cgal_mesh;
  PMP::polygon_soup_to_polygon_mesh(points, polygons, cgal_mesh);
  if (cgal_mesh.number_of_faces() != polygons.size()) {
    throw SolverError(mesh_label(mesh) + ": CGAL built " +
                      std::to_string(cgal_mesh.number_of_faces()) + " faces from " +
                      std::to_string(polygons.size()) + " triangles");
  }
  // Degenerate faces would be reported as (f, f); leave them out so that the pairs found
  // within max_pairs are real intersections.
  std::vector<CgalMesh::Face_index> range;
  for (CgalMesh::Face_index fi : cgal_mesh.faces()) {
    if (!degenerate[static_cast<std::size_t>(polygon_face[fi.idx()])]) {
      range.push_back(fi);
    }
  }
  std::vector<std::pair<CgalMesh::Face_index, CgalMesh::Face_index>> found;
  PMP::self_intersections(range, cgal_mesh, std::back_inserter(found),
                          CGAL::parameters::maximum_number(static_cast<unsigned>(max_pairs)));
  for (const auto& [f0, f1] : found) {
    const Eigen::Index a = polygon_face[f0.idx()];
    const Eigen::Index b = polygon_face[f1.idx()];
    result.pairs.push_back({std::min(a, b), std::max(a, b)});
  }
  std::sort(result.pairs.begin(), result.pairs.end(), [](const FacePair& x, const FacePair& y) {
    return x.first != y.first ? x.first < y.first : x.second < y.second;
  });
  if (result.pairs.size() > static_cast<std::size_t>(max_pairs)) {
    result.pairs.resize(static_cast<std::size_t>(max_pairs));
  }
  return result;
}

std::string failed_checks(const MeshCheck& c) {
  std::vector<std::string> items;
  if (!c.is_closed) {
    items.push_back(c.num_faces == 0
                        ? std::string("not closed (no faces)")
                        : "not closed (" +
                              plural(c.num_boundary_edges, "boundary edge", "boundary edges") +
                              ")");
  }
  if (!c.is_manifold) {
    std::string detail;
    if (c.num_non_manifold_edges > 0) {
      detail = plural(c.num_non_manifold_edges, "edge", "edges") + " with 3+ faces";
    }
    if (c.num_non_manifold_vertices > 0) {
      detail += (detail.empty() ? "" : ", ") +
                plural(c.num_non_manifold_vertices, "non-manifold vertex", "non-manifold vertices");
      if (!c.non_manifold_vertices.empty()) {
        detail += " e.g. " + std::to_string(c.non_manifold_vertices.front());
      }
    }
    items.push_back("not manifold (" + detail + ")");
  }
  if (!c.is_consistently_oriented && c.num_inconsistent_edges > 0) {
    items.push_back("not consistently oriented (" +
                    plural(c.num_inconsistent_edges, "edge", "edges") +
                    " traversed twice the same way)");
  }
  // Outward orientation is listed on its own only when it is its own failure; otherwise
  // it follows from the failures above.
  if (!c.is_outward_oriented && c.is_closed && c.is_manifold && c.is_consistently_oriented) {
    std::string detail = "volume " + format_g(c.signed_volume) + " m^3";
    if (c.num_inverted_components > 0) {
      detail +=
          ", " + plural(c.num_inverted_components, "inverted component", "inverted components");
    }
    items.push_back("not outward-oriented (" + detail + ")");
  }
  if (c.has_self_intersections) {
    std::string detail = "faces";
    for (std::size_t i = 0; i < c.self_intersecting_pairs.size() && i < 3; ++i) {
      detail += (i == 0 ? " " : ", ") + std::to_string(c.self_intersecting_pairs[i].first) + " & " +
                std::to_string(c.self_intersecting_pairs[i].second);
    }
    if (c.self_intersecting_pairs.size() > 3) {
      detail += ", ...";
    }
    items.push_back("self-intersecting (" + detail + ")");
  }
  if (c.has_degenerate_faces) {
    std::string detail = plural(c.num_degenerate_faces, "degenerate face", "degenerate faces");
    if (!c.degenerate_faces.empty()) {
      detail += ", first " + std::to_string(c.degenerate_faces.front());
    }
    items.push_back(detail);
  }
  std::string out;
  for (const std::string& item : items) {
    out += (out.empty() ? "" : "; ") + item;
  }
  return out;
}

std::string make_summary(const MeshCheck& c) {
  const std::string counts = plural(c.num_components, "component", "components") + ", " +
                             plural(c.num_vertices, "vertex", "vertices") + ", " +
                             plural(c.num_faces, "face", "faces") + ", volume " +
                             format_g(c.signed_volume) + " m^3";
  const std::string failures = failed_checks(c);
  if (failures.empty()) {
    return "ok: closed, manifold, outward-oriented, no degenerate faces, " +
           std::string(c.self_intersections_checked ? "no self-intersections"
                                                    : "self-intersections not checked") +
           " (" + counts + ")";
  }
  return "failed: " + failures + " (" + counts + ")";
}

} // namespace

void require_well_formed(const SurfaceMesh& mesh) {
  const Eigen::Index nv = mesh.num_vertices();
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.faces(f, k);
      if (v < 0 || v >= nv) {
        throw InputError(mesh_label(mesh) + ": face " + std::to_string(f) + " has vertex index " +
                         std::to_string(v) + ", expected 0.." + std::to_string(nv - 1) + " (" +
                         std::to_string(nv) + " vertices)");
      }
    }
  }
  for (Eigen::Index v = 0; v < nv; ++v) {
    if (!mesh.vertices.row(v).allFinite()) {
      throw InputError(mesh_label(mesh) + ": vertex " + std::to_string(v) +
                       " has a non-finite coordinate (" + format_g(mesh.vertices(v, 0)) + ", " +
                       format_g(mesh.vertices(v, 1)) + ", " + format_g(mesh.vertices(v, 2)) + ")");
    }
  }
}

MeshCheck check_mesh(const SurfaceMesh& mesh, const CheckOptions& options) {
  require_well_formed(mesh);
  if (options.max_reported_pairs < 1 || options.max_reported_faces < 0) {
    throw InputError("check_mesh: max_reported_pairs must be >= 1 and max_reported_faces >= 0"
                     " (got " +
                     std::to_string(options.max_reported_pairs) + ", " +
                     std::to_string(options.max_reported_faces) + ")");
  }
  const auto max_faces = static_cast<std::size_t>(options.max_reported_faces);
  MeshCheck c;
  c.num_vertices = mesh.num_vertices();
  c.num_faces = mesh.num_faces();

  const EdgeTable edges = build_edge_table(mesh);
  c.num_edges = edges.num_edges();
  for (Eigen::Index e = 0; e < edges.num_edges(); ++e) {
    const int n = edges.num_uses(e);
    if (n == 1) {
      ++c.num_boundary_edges;
    } else if (n > 2) {
      ++c.num_non_manifold_edges;
    } else {
      const EdgeUse& u0 = edges.uses[static_cast<std::size_t>(edges.use_offsets[e])];
      const EdgeUse& u1 = edges.uses[static_cast<std::size_t>(edges.use_offsets[e]) + 1];
      if (u0.forward == u1.forward) {
        ++c.num_inconsistent_edges;
      }
    }
  }

  const std::vector<int> link_counts = link_component_counts(mesh);
  std::vector<char> referenced(static_cast<std::size_t>(mesh.num_vertices()), 0);
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      referenced[static_cast<std::size_t>(mesh.faces(f, k))] = 1;
    }
  }
  for (Eigen::Index v = 0; v < mesh.num_vertices(); ++v) {
    if (!referenced[static_cast<std::size_t>(v)]) {
      ++c.num_unreferenced_vertices;
    } else if (link_counts[static_cast<std::size_t>(v)] > 1) {
      ++c.num_non_manifold_vertices;
      if (c.non_manifold_vertices.size() < max_faces) {
        c.non_manifold_vertices.push_back(v);
      }
    }
  }

  std::vector<char> degenerate(static_cast<std::size_t>(mesh.num_faces()), 0);
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    // Exact predicate: a sliver is not degenerate, three collinear corners are.
    const bool is_degenerate =
        has_repeated_index(mesh, f) ||
        CGAL::collinear(to_point(mesh, mesh.faces(f, 0)), to_point(mesh, mesh.faces(f, 1)),
                        to_point(mesh, mesh.faces(f, 2)));
    if (is_degenerate) {
      degenerate[static_cast<std::size_t>(f)] = 1;
      ++c.num_degenerate_faces;
      if (c.degenerate_faces.size() < max_faces) {
        c.degenerate_faces.push_back(f);
      }
    }
  }

  const MeshComponents comps = connected_components(mesh);
  c.num_components = comps.count;
  const std::vector<double> volumes = component_volumes(mesh, comps);
  c.signed_volume = std::accumulate(volumes.begin(), volumes.end(), 0.0);

  c.is_closed = c.num_faces > 0 && c.num_boundary_edges == 0;
  c.is_edge_manifold = c.num_non_manifold_edges == 0;
  c.is_vertex_manifold = c.num_non_manifold_vertices == 0;
  c.is_manifold = c.is_edge_manifold && c.is_vertex_manifold;
  c.is_consistently_oriented = c.is_edge_manifold && c.num_inconsistent_edges == 0;
  c.has_degenerate_faces = c.num_degenerate_faces > 0;
  if (c.is_closed && c.is_manifold && c.is_consistently_oriented) {
    for (int k = 0; k < comps.count; ++k) {
      if (volumes[static_cast<std::size_t>(k)] < 0.0 && !is_cavity(mesh, comps, k)) {
        ++c.num_inverted_components;
      }
    }
    c.is_outward_oriented = c.signed_volume > 0.0 && c.num_inverted_components == 0;
  }

  if (options.check_self_intersections) {
    try {
      c.self_intersecting_pairs =
          find_self_intersections(mesh, degenerate, options.max_reported_pairs).pairs;
    } catch (const CGAL::Failure_exception& e) {
      throw SolverError(mesh_label(mesh) + ": CGAL self-intersection test failed: " + e.what());
    }
    c.self_intersections_checked = true;
    c.has_self_intersections = !c.self_intersecting_pairs.empty();
  }
  c.summary = make_summary(c);
  return c;
}

void require_closed_oriented(const SurfaceMesh& mesh, std::string_view what,
                             const CheckOptions& options) {
  MeshCheck c = check_mesh(mesh, options);
  // Degenerate faces do not stop a volume from being closed and oriented; they are left to
  // check_mesh() and repair.
  c.has_degenerate_faces = false;
  const std::string failures = failed_checks(c);
  if (!failures.empty()) {
    throw TopologyError(std::string(what) + ": " + failures);
  }
}

} // namespace artimate::mesh
