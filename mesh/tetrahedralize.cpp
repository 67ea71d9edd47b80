#include "mesh/tetrahedralize.h"

#include "core/error.h"
#include "mesh/check.h"
#include "mesh/measures.h"

#include <Eigen/Geometry>
#include <tetgen.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <new>
#include <string>
#include <vector>

namespace artimate::mesh {

namespace {

std::string label(const SurfaceMesh& s) { return s.name.empty() ? std::string("surface") : s.name; }

std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

/// Fixed notation without trailing zeros: TetGen's switch parser reads digits and '.', and
/// an exponent would be taken for another switch ('e' is "output edges").
std::string switch_number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.15f", v);
  std::string s = buf;
  if (s.find('.') != std::string::npos) {
    while (!s.empty() && s.back() == '0') {
      s.pop_back();
    }
    if (!s.empty() && s.back() == '.') {
      s.pop_back();
    }
  }
  return s;
}

void require_options(const TetrahedralizeOptions& o) {
  if (!(o.max_radius_edge_ratio > 1.0) || !std::isfinite(o.max_radius_edge_ratio)) {
    throw InputError("tetrahedralize: max_radius_edge_ratio " + number(o.max_radius_edge_ratio) +
                     " is out of range (expected a finite value > 1)");
  }
  if (!(o.min_dihedral_angle >= 0.0 && o.min_dihedral_angle < 70.0)) {
    throw InputError("tetrahedralize: min_dihedral_angle " + number(o.min_dihedral_angle) +
                     " degrees is out of range (expected [0, 70))");
  }
  if (!(o.max_volume >= 0.0) || !std::isfinite(o.max_volume)) {
    throw InputError("tetrahedralize: max_volume " + number(o.max_volume) +
                     " m^3 is out of range (expected a finite value >= 0; 0 = no limit)");
  }
  if (o.max_steiner_points < -1) {
    throw InputError("tetrahedralize: max_steiner_points " + std::to_string(o.max_steiner_points) +
                     " is out of range (expected -1 for no cap, or >= 0)");
  }
}

std::string tetgen_error_text(int code) {
  switch (code) {
  case 1:
    return "out of memory";
  case 2:
    return "internal error";
  case 3:
    return "a self-intersection of the input was detected";
  case 4:
    return "a very small input feature size was detected (relative tolerance 1e-8)";
  case 5:
    return "two very close input facets were detected";
  case 10:
    return "input error";
  default:
    return "unknown error";
  }
}

using Tri = std::array<int, 3>;

Tri sorted(int a, int b, int c) {
  Tri t{a, b, c};
  std::sort(t.begin(), t.end());
  return t;
}


/// Points strictly inside each cavity (an inner shell whose faces enclose negative volume):
/// TetGen fills every region the PLC bounds unless given a hole point in it. From the
/// centroid of the cavity's largest face, step along the face normal (which points into the
/// cavity, away from the solid) half-way to the nearest other face hit by that ray.
std::vector<Eigen::Vector3d> cavity_points(const SurfaceMesh& surface) {
  const MeshComponents comp = connected_components(surface);
  std::vector<double> volume(static_cast<std::size_t>(comp.count), 0.0);
  std::vector<Eigen::Index> largest(static_cast<std::size_t>(comp.count), -1);
  std::vector<double> largest_area(static_cast<std::size_t>(comp.count), -1.0);
  auto corner = [&](Eigen::Index f, int k) -> Eigen::Vector3d {
    return surface.vertices.row(surface.faces(f, k)).transpose();
  };
  for (Eigen::Index f = 0; f < surface.num_faces(); ++f) {
    const auto c = static_cast<std::size_t>(comp.face_label[f]);
    const Eigen::Vector3d a = corner(f, 0), b = corner(f, 1), d = corner(f, 2);
    volume[c] += a.dot(b.cross(d)) / 6.0;
    const double area = 0.5 * (b - a).cross(d - a).norm();
    if (area > largest_area[c]) {
      largest_area[c] = area;
      largest[c] = f;
    }
  }
  std::vector<Eigen::Vector3d> points;
  for (std::size_t c = 0; c < volume.size(); ++c) {
    if (!(volume[c] < 0.0) || largest[c] < 0) {
      continue;
    }
    const Eigen::Index f0 = largest[c];
    const Eigen::Vector3d a = corner(f0, 0), b = corner(f0, 1), d = corner(f0, 2);
    const Eigen::Vector3d g = (a + b + d) / 3.0;
    const Eigen::Vector3d n = (b - a).cross(d - a).normalized();
    double nearest = std::numeric_limits<double>::infinity();
    for (Eigen::Index f = 0; f < surface.num_faces(); ++f) {
      if (f == f0) {
        continue;
      }
      // Möller–Trumbore ray–triangle intersection.
      const Eigen::Vector3d p0 = corner(f, 0), e1 = corner(f, 1) - p0, e2 = corner(f, 2) - p0;
      const Eigen::Vector3d h = n.cross(e2);
      const double det = e1.dot(h);
      if (std::abs(det) < 1e-300) {
        continue;
      }
      const Eigen::Vector3d sv = g - p0;
      const double u = sv.dot(h) / det;
      if (u < 0.0 || u > 1.0) {
        continue;
      }
      const Eigen::Vector3d q = sv.cross(e1);
      const double v = n.dot(q) / det;
      if (v < 0.0 || u + v > 1.0) {
        continue;
      }
      const double t = e2.dot(q) / det;
      if (t > 0.0) {
        nearest = std::min(nearest, t);
      }
    }
    if (std::isfinite(nearest)) {
      points.push_back(g + 0.5 * nearest * n);
    }
  }
  return points;
}
} // namespace

std::string tetgen_switches(const TetrahedralizeOptions& options, double scale) {
  require_options(options);
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    throw InputError("tetgen_switches: scale " + number(scale) + " is not finite and > 0");
  }
  // p: the input is a PLC; Y: no Steiner points on the boundary, so the boundary is the
  // input surface; J: keep unused input vertices so output numbering starts with the input's;
  // Q: TetGen prints nothing (library code never prints).
  std::string s = "pYQJ";
  if (options.quality) {
    s += "q" + switch_number(options.max_radius_edge_ratio);
    if (options.min_dihedral_angle > 0.0) {
      s += "/" + switch_number(options.min_dihedral_angle);
    }
  }
  if (options.max_volume > 0.0) {
    const double v = options.max_volume * scale * scale * scale;
    if (v < 1e-14) {
      throw InputError("tetrahedralize: max_volume " + number(options.max_volume) +
                       " m^3 is too small for this surface (more than ~1e13 tets)");
    }
    s += "a" + switch_number(v);
  }
  if (options.max_steiner_points >= 0) {
    s += "S" + std::to_string(options.max_steiner_points);
  }
  return s;
}

TetMesh tetrahedralize(const SurfaceMesh& surface, const TetrahedralizeOptions& options) {
  require_options(options);
  require_well_formed(surface);
  const std::string what = label(surface);

  // Checks first, so that a bad surface is named by its faces rather than by TetGen's
  // error codes (TetGen's own `d` would print its findings to stdout).
  CheckOptions co;
  co.check_self_intersections = options.check_self_intersections;
  const MeshCheck check = check_mesh(surface, co);
  if (!check.is_ok()) {
    std::string detail = check.summary;
    if (check.has_self_intersections) {
      detail += "; intersecting faces:";
      for (std::size_t i = 0; i < check.self_intersecting_pairs.size(); ++i) {
        detail += (i ? ", " : " ") + std::to_string(check.self_intersecting_pairs[i].first) +
                  " and " + std::to_string(check.self_intersecting_pairs[i].second);
      }
    }
    if (check.has_degenerate_faces) {
      detail += "; degenerate faces:";
      for (std::size_t i = 0; i < check.degenerate_faces.size(); ++i) {
        detail += (i ? ", " : " ") + std::to_string(check.degenerate_faces[i]);
      }
    }
    throw TopologyError(what + ": cannot tetrahedralise: " + detail);
  }

  const Eigen::Index nv = surface.num_vertices();
  const Eigen::Index nf = surface.num_faces();
  const BoundingBox box = bounding_box(surface);
  const Eigen::Vector3d centre = box.centre();
  const double diag = box.diagonal();
  const double scale = 1.0 / diag; // diag > 0: a closed outward surface has volume

  const std::string switches = tetgen_switches(options, scale);

  tetgenio in, out;
  in.firstnumber = 0;
  in.numberofpoints = static_cast<int>(nv);
  in.pointlist = new REAL[static_cast<std::size_t>(3 * nv)];
  for (Eigen::Index v = 0; v < nv; ++v) {
    for (int k = 0; k < 3; ++k) {
      in.pointlist[3 * v + k] = (surface.vertices(v, k) - centre[k]) * scale;
    }
  }
  in.numberoffacets = static_cast<int>(nf);
  in.facetlist = new tetgenio::facet[static_cast<std::size_t>(nf)];
  for (Eigen::Index f = 0; f < nf; ++f) {
    tetgenio::facet& facet = in.facetlist[f];
    tetgenio::init(&facet);
    facet.numberofpolygons = 1;
    facet.polygonlist = new tetgenio::polygon[1];
    tetgenio::init(&facet.polygonlist[0]);
    facet.polygonlist[0].numberofvertices = 3;
    facet.polygonlist[0].vertexlist = new int[3];
    for (int k = 0; k < 3; ++k) {
      facet.polygonlist[0].vertexlist[k] = surface.faces(f, k);
    }
  }

  const std::vector<Eigen::Vector3d> holes = cavity_points(surface);
  if (!holes.empty()) {
    in.numberofholes = static_cast<int>(holes.size());
    in.holelist = new REAL[3 * holes.size()];
    for (std::size_t h = 0; h < holes.size(); ++h) {
      for (int k = 0; k < 3; ++k) {
        in.holelist[3 * h + static_cast<std::size_t>(k)] = (holes[h][k] - centre[k]) * scale;
      }
    }
  }

  std::vector<char> sw(switches.begin(), switches.end());
  sw.push_back('\0');
  try {
    tetrahedralize(sw.data(), &in, &out);
  } catch (int code) {
    throw SolverError(what + ": TetGen failed with switches '" + switches + "' (error " +
                      std::to_string(code) + ": " + tetgen_error_text(code) + ")");
  } catch (const std::bad_alloc&) {
    throw SolverError(what + ": TetGen ran out of memory with switches '" + switches + "'");
  }

  if (out.numberofpoints < nv || out.numberoftetrahedra <= 0 || out.numberofcorners < 4 ||
      out.tetrahedronlist == nullptr) {
    throw SolverError(what + ": TetGen returned " + std::to_string(out.numberofpoints) +
                      " points and " + std::to_string(out.numberoftetrahedra) +
                      " tets for a surface of " + std::to_string(nv) + " vertices");
  }
  // With Y and J the input points come first, unchanged; check rather than trust.
  for (Eigen::Index v = 0; v < nv; ++v) {
    for (int k = 0; k < 3; ++k) {
      if (std::abs(out.pointlist[3 * v + k] - in.pointlist[3 * v + k]) > 1e-12) {
        throw SolverError(what + ": TetGen moved or renumbered input vertex " + std::to_string(v));
      }
    }
  }

  TetMesh result;
  result.name = surface.name;
  result.num_surface_vertices = nv;
  result.boundary_faces = surface.faces;
  result.vertices.resize(out.numberofpoints, 3);
  result.vertices.topRows(nv) = surface.vertices; // bit for bit
  for (Eigen::Index v = nv; v < out.numberofpoints; ++v) {
    for (int k = 0; k < 3; ++k) {
      result.vertices(v, k) = out.pointlist[3 * v + k] * diag + centre[k];
    }
  }
  const int nc = out.numberofcorners;
  result.tets.resize(out.numberoftetrahedra, 4);
  for (Eigen::Index t = 0; t < out.numberoftetrahedra; ++t) {
    for (int k = 0; k < 4; ++k) {
      const int idx = out.tetrahedronlist[nc * t + k];
      if (idx < 0 || idx >= out.numberofpoints) {
        throw SolverError(what + ": TetGen returned tet " + std::to_string(t) + " with vertex " +
                          std::to_string(idx) + " out of range");
      }
      result.tets(t, k) = idx;
    }
    // Orientation from the scaled coordinates TetGen worked with (well conditioned).
    const REAL* p = out.pointlist;
    const int a = result.tets(t, 0), b = result.tets(t, 1), c = result.tets(t, 2),
              d = result.tets(t, 3);
    const Eigen::Vector3d pa(p[3 * a], p[3 * a + 1], p[3 * a + 2]);
    const Eigen::Vector3d pb(p[3 * b], p[3 * b + 1], p[3 * b + 2]);
    const Eigen::Vector3d pc(p[3 * c], p[3 * c + 1], p[3 * c + 2]);
    const Eigen::Vector3d pd(p[3 * d], p[3 * d + 1], p[3 * d + 2]);
    const double det = (pb - pa).dot((pc - pa).cross(pd - pa));
    if (det < 0.0) {
      std::swap(result.tets(t, 2), result.tets(t, 3));
    } else if (!(det > 0.0)) {
      throw SolverError(what + ": TetGen returned a flat tet " + std::to_string(t));
    }
  }

  // The tets' boundary must be the input surface (Y): every input face is a face of exactly
  // one tet and no other tet face is unpaired.
  std::vector<Tri> faces;
  faces.reserve(static_cast<std::size_t>(4 * result.num_tets()));
  static constexpr int kFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  for (Eigen::Index t = 0; t < result.num_tets(); ++t) {
    for (const auto& f : kFace) {
      faces.push_back(sorted(result.tets(t, f[0]), result.tets(t, f[1]), result.tets(t, f[2])));
    }
  }
  std::sort(faces.begin(), faces.end());
  std::vector<Tri> boundary;
  for (std::size_t i = 0; i < faces.size();) {
    std::size_t j = i;
    while (j < faces.size() && faces[j] == faces[i]) {
      ++j;
    }
    if (j - i == 1) {
      boundary.push_back(faces[i]);
    } else if (j - i > 2) {
      throw SolverError(what + ": TetGen returned a triangle shared by " + std::to_string(j - i) +
                        " tets");
    }
    i = j;
  }
  std::vector<Tri> input;
  input.reserve(static_cast<std::size_t>(nf));
  for (Eigen::Index f = 0; f < nf; ++f) {
    input.push_back(sorted(surface.faces(f, 0), surface.faces(f, 1), surface.faces(f, 2)));
  }
  std::sort(input.begin(), input.end());
  if (boundary != input) {
    throw SolverError(what + ": TetGen failed to preserve the surface (switches '" + switches +
                      "'): its boundary has " + std::to_string(boundary.size()) +
                      " triangles, the input " + std::to_string(nf) +
                      " (features thinner than TetGen's tolerance, 1e-8 of the size?)");
  }
  return result;
}

} // namespace artimate::mesh
