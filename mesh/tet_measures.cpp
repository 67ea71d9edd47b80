#include "mesh/tet_measures.h"

#include "core/error.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

namespace artimate::mesh {

namespace {

std::string label(const TetMesh& m) {
  return m.name.empty() ? std::string("tet mesh") : "tet mesh '" + m.name + "'";
}

std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

void require_indices(const Eigen::MatrixX4i& tets, Eigen::Index nv, const std::string& what) {
  for (Eigen::Index t = 0; t < tets.rows(); ++t) {
    for (int k = 0; k < 4; ++k) {
      if (tets(t, k) < 0 || tets(t, k) >= nv) {
        throw InputError(what + ": tet " + std::to_string(t) + " corner " + std::to_string(k) +
                         " has vertex index " + std::to_string(tets(t, k)) + ", expected [0, " +
                         std::to_string(nv) + ")");
      }
    }
  }
}

Eigen::Vector3d row(const Eigen::MatrixX3d& v, int i) { return v.row(i).transpose(); }

constexpr int kFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

} // namespace

double tet_signed_volume(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                         const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
  return (b - a).dot((c - a).cross(d - a)) / 6.0;
}

void require_valid_tet_mesh(const TetMesh& mesh) {
  const std::string what = label(mesh);
  const Eigen::Index nv = mesh.num_vertices();
  for (Eigen::Index v = 0; v < nv; ++v) {
    if (!mesh.vertices.row(v).allFinite()) {
      throw InputError(what + ": vertex " + std::to_string(v) + " is not finite (" +
                       number(mesh.vertices(v, 0)) + ", " + number(mesh.vertices(v, 1)) + ", " +
                       number(mesh.vertices(v, 2)) + ")");
    }
  }
  if (mesh.num_surface_vertices < 0 || mesh.num_surface_vertices > nv) {
    throw InputError(what + ": num_surface_vertices " + std::to_string(mesh.num_surface_vertices) +
                     " is outside [0, " + std::to_string(nv) + "]");
  }
  require_indices(mesh.tets, nv, what);
  for (Eigen::Index f = 0; f < mesh.boundary_faces.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int i = mesh.boundary_faces(f, k);
      if (i < 0 || i >= mesh.num_surface_vertices) {
        throw InputError(what + ": boundary face " + std::to_string(f) + " has vertex index " +
                         std::to_string(i) + ", expected a surface vertex in [0, " +
                         std::to_string(mesh.num_surface_vertices) + ")");
      }
    }
  }
  for (Eigen::Index t = 0; t < mesh.num_tets(); ++t) {
    const double v = tet_signed_volume(row(mesh.vertices, mesh.tets(t, 0)), row(mesh.vertices, mesh.tets(t, 1)),
                                       row(mesh.vertices, mesh.tets(t, 2)), row(mesh.vertices, mesh.tets(t, 3)));
    if (!(v > 0.0)) {
      throw InputError(what + ": tet " + std::to_string(t) + " has volume " + number(v) +
                       " m^3, expected > 0 (positively oriented)");
    }
  }
}

Eigen::VectorXd tet_volumes(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX4i& tets) {
  require_indices(tets, vertices.rows(), "tet_volumes");
  Eigen::VectorXd vol(tets.rows());
  for (Eigen::Index t = 0; t < tets.rows(); ++t) {
    vol[t] = tet_signed_volume(row(vertices, tets(t, 0)), row(vertices, tets(t, 1)),
                               row(vertices, tets(t, 2)), row(vertices, tets(t, 3)));
  }
  return vol;
}

Eigen::VectorXd tet_volumes(const TetMesh& mesh) { return tet_volumes(mesh.vertices, mesh.tets); }

double total_volume(const TetMesh& mesh) { return tet_volumes(mesh).sum(); }

Eigen::VectorXd volume_ratios(const Eigen::VectorXd& rest_volumes, const Eigen::MatrixX3d& posed,
                              const Eigen::MatrixX4i& tets) {
  if (rest_volumes.size() != tets.rows()) {
    throw InputError("volume_ratios: " + std::to_string(rest_volumes.size()) +
                     " rest volumes for " + std::to_string(tets.rows()) + " tets");
  }
  Eigen::VectorXd j = tet_volumes(posed, tets);
  return j.cwiseQuotient(rest_volumes);
}

Eigen::MatrixX3i tet_boundary_faces(const Eigen::MatrixX4i& tets) {
  struct Face {
    std::array<int, 3> key;
    std::array<int, 3> oriented;
  };
  std::vector<Face> faces;
  faces.reserve(static_cast<std::size_t>(4 * tets.rows()));
  for (Eigen::Index t = 0; t < tets.rows(); ++t) {
    for (const auto& f : kFace) {
      Face face;
      face.oriented = {tets(t, f[0]), tets(t, f[1]), tets(t, f[2])};
      face.key = face.oriented;
      std::sort(face.key.begin(), face.key.end());
      faces.push_back(face);
    }
  }
  std::sort(faces.begin(), faces.end(), [](const Face& a, const Face& b) { return a.key < b.key; });
  std::vector<std::array<int, 3>> boundary;
  for (std::size_t i = 0; i < faces.size();) {
    std::size_t j = i;
    while (j < faces.size() && faces[j].key == faces[i].key) {
      ++j;
    }
    if (j - i == 1) {
      boundary.push_back(faces[i].oriented);
    } else if (j - i > 2) {
      throw TopologyError("tet mesh: triangle (" + std::to_string(faces[i].key[0]) + ", " +
                          std::to_string(faces[i].key[1]) + ", " + std::to_string(faces[i].key[2]) +
                          ") is shared by " + std::to_string(j - i) + " tets (at most 2 expected)");
    }
    i = j;
  }
  Eigen::MatrixX3i out(static_cast<Eigen::Index>(boundary.size()), 3);
  for (std::size_t i = 0; i < boundary.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      out(static_cast<Eigen::Index>(i), k) = boundary[i][static_cast<std::size_t>(k)];
    }
  }
  return out;
}

TetMeshStats tet_mesh_stats(const TetMesh& mesh) {
  require_valid_tet_mesh(mesh);
  TetMeshStats s;
  s.num_vertices = mesh.num_vertices();
  s.num_interior_vertices = mesh.num_interior_vertices();
  s.num_tets = mesh.num_tets();
  if (s.num_tets == 0) {
    return s;
  }
  s.min_tet_volume_m3 = std::numeric_limits<double>::infinity();
  s.min_dihedral_deg = 180.0;
  double ratio_sum = 0.0;
  const double rad2deg = 180.0 / M_PI;
  for (Eigen::Index t = 0; t < mesh.num_tets(); ++t) {
    std::array<Eigen::Vector3d, 4> p;
    for (int k = 0; k < 4; ++k) {
      p[static_cast<std::size_t>(k)] = row(mesh.vertices, mesh.tets(t, k));
    }
    const double vol = tet_signed_volume(p[0], p[1], p[2], p[3]);
    s.volume_m3 += vol;
    s.min_tet_volume_m3 = std::min(s.min_tet_volume_m3, vol);
    s.max_tet_volume_m3 = std::max(s.max_tet_volume_m3, vol);
    // Outward face normals (faces opposite each corner); the dihedral angle at the edge
    // shared by faces i and j is π minus the angle between their outward normals.
    std::array<Eigen::Vector3d, 4> n;
    for (int i = 0; i < 4; ++i) {
      const auto& f = kFace[i];
      n[static_cast<std::size_t>(i)] = (p[static_cast<std::size_t>(f[1])] - p[static_cast<std::size_t>(f[0])])
                                           .cross(p[static_cast<std::size_t>(f[2])] - p[static_cast<std::size_t>(f[0])])
                                           .normalized();
    }
    for (int i = 0; i < 4; ++i) {
      for (int j = i + 1; j < 4; ++j) {
        const double c = std::clamp(n[static_cast<std::size_t>(i)].dot(n[static_cast<std::size_t>(j)]), -1.0, 1.0);
        const double angle = (M_PI - std::acos(c)) * rad2deg;
        s.min_dihedral_deg = std::min(s.min_dihedral_deg, angle);
        s.max_dihedral_deg = std::max(s.max_dihedral_deg, angle);
      }
    }
    // Circumradius from the edges at p[3] (a, b, c): |a|²(b×c) + |b|²(c×a) + |c|²(a×b)
    // over 2 a·(b×c).
    const Eigen::Vector3d a = p[0] - p[3], b = p[1] - p[3], c = p[2] - p[3];
    const Eigen::Vector3d num = a.squaredNorm() * b.cross(c) + b.squaredNorm() * c.cross(a) +
                                c.squaredNorm() * a.cross(b);
    const double radius = num.norm() / (2.0 * std::abs(a.dot(b.cross(c))));
    double shortest = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 4; ++i) {
      for (int j = i + 1; j < 4; ++j) {
        shortest = std::min(shortest, (p[static_cast<std::size_t>(i)] - p[static_cast<std::size_t>(j)]).norm());
      }
    }
    const double ratio = radius / shortest;
    ratio_sum += ratio;
    s.max_radius_edge_ratio = std::max(s.max_radius_edge_ratio, ratio);
  }
  s.mean_radius_edge_ratio = ratio_sum / double(s.num_tets);
  return s;
}

} // namespace artimate::mesh
