#include "mesh/measures.h"

#include "core/disjoint_sets.h"
#include "core/error.h"
#include "mesh/check.h"
#include "mesh/edges.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

namespace artimate::mesh {

namespace {

std::string mesh_label(const SurfaceMesh& mesh) {
  return mesh.name.empty() ? std::string("mesh") : "mesh '" + mesh.name + "'";
}

Eigen::Vector3d corner(const SurfaceMesh& mesh, Eigen::Index f, int k) {
  return mesh.vertices.row(mesh.faces(f, k)).transpose();
}

/// Cross product (b − a) × (c − a): twice the area times the unit normal.
Eigen::Vector3d doubled_area_vector(const SurfaceMesh& mesh, Eigen::Index f) {
  const Eigen::Vector3d a = corner(mesh, f, 0);
  return (corner(mesh, f, 1) - a).cross(corner(mesh, f, 2) - a);
}


} // namespace

BoundingBox bounding_box(const SurfaceMesh& mesh) {
  require_well_formed(mesh);
  if (mesh.num_vertices() == 0) {
    throw InputError(mesh_label(mesh) + ": bounding box of a mesh without vertices");
  }
  BoundingBox box;
  box.min = mesh.vertices.colwise().minCoeff().transpose();
  box.max = mesh.vertices.colwise().maxCoeff().transpose();
  return box;
}

double signed_volume(const SurfaceMesh& mesh) {
  require_well_formed(mesh);
  if (mesh.num_faces() == 0) {
    return 0.0;
  }
  // About the box centre the tetrahedra are small, so their sum cancels less than about a
  // far-away origin; for a closed surface the result is the same.
  const Eigen::Vector3d o = bounding_box(mesh).centre();
  double six_volume = 0.0;
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d a = corner(mesh, f, 0) - o;
    const Eigen::Vector3d b = corner(mesh, f, 1) - o;
    const Eigen::Vector3d c = corner(mesh, f, 2) - o;
    six_volume += a.dot(b.cross(c));
  }
  return six_volume / 6.0;
}

Eigen::VectorXd face_areas(const SurfaceMesh& mesh) {
  require_well_formed(mesh);
  Eigen::VectorXd areas(mesh.num_faces());
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    areas(f) = 0.5 * doubled_area_vector(mesh, f).norm();
  }
  return areas;
}

double surface_area(const SurfaceMesh& mesh) { return face_areas(mesh).sum(); }

Eigen::MatrixX3d face_normals(const SurfaceMesh& mesh) {
  require_well_formed(mesh);
  Eigen::MatrixX3d normals(mesh.num_faces(), 3);
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d n = doubled_area_vector(mesh, f);
    const double len = n.norm();
    normals.row(f) =
        len > 0.0 ? Eigen::RowVector3d((n / len).transpose()) : Eigen::RowVector3d::Zero();
  }
  return normals;
}

Eigen::Vector3d volume_centroid(const SurfaceMesh& mesh) {
  require_well_formed(mesh);
  if (mesh.num_faces() == 0) {
    throw InputError(mesh_label(mesh) + ": volume centroid of a mesh without faces");
  }
  const BoundingBox box = bounding_box(mesh);
  const Eigen::Vector3d o = box.centre();
  double six_volume = 0.0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d a = corner(mesh, f, 0) - o;
    const Eigen::Vector3d b = corner(mesh, f, 1) - o;
    const Eigen::Vector3d c = corner(mesh, f, 2) - o;
    const double v6 = a.dot(b.cross(c));
    six_volume += v6;
    moment += v6 * (a + b + c); // tetrahedron (o,a,b,c) centroid is (a+b+c)/4 about o
  }
  const double d = box.diagonal();
  if (!(std::abs(six_volume / 6.0) > 1e-12 * d * d * d)) {
    throw InputError(mesh_label(mesh) + ": enclosed volume is zero (" +
                     std::to_string(six_volume / 6.0) +
                     " m^3); the volume centroid is undefined (open or flat surface?)");
  }
  return o + moment / (4.0 * six_volume);
}

Eigen::MatrixX3d vertex_normals(const SurfaceMesh& mesh, const VertexNormalOptions& options) {
  require_well_formed(mesh);
  Eigen::MatrixX3d sum = Eigen::MatrixX3d::Zero(mesh.num_vertices(), 3);
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d cross = doubled_area_vector(mesh, f);
    const double len = cross.norm();
    if (!(len > 0.0)) {
      continue;
    }
    if (options.weighting == NormalWeighting::area) {
      for (int k = 0; k < 3; ++k) {
        sum.row(mesh.faces(f, k)) += cross.transpose();
      }
      continue;
    }
    const Eigen::Vector3d n = cross / len;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d p = corner(mesh, f, k);
      const Eigen::Vector3d u = corner(mesh, f, (k + 1) % 3) - p;
      const Eigen::Vector3d v = corner(mesh, f, (k + 2) % 3) - p;
      // atan2 of |u×v| and u·v stays accurate for angles near 0 and π, unlike acos.
      const double angle = std::atan2(u.cross(v).norm(), u.dot(v));
      sum.row(mesh.faces(f, k)) += angle * n.transpose();
    }
  }
  for (Eigen::Index v = 0; v < sum.rows(); ++v) {
    const double len = sum.row(v).norm();
    if (len > 0.0) {
      sum.row(v) /= len;
    }
  }
  return sum;
}

EdgeLengthStats edge_length_stats(const SurfaceMesh& mesh) {
  const EdgeTable table = build_edge_table(mesh);
  if (table.num_edges() == 0) {
    throw InputError(mesh_label(mesh) + ": edge length statistics of a mesh without edges");
  }
  EdgeLengthStats stats;
  stats.num_edges = table.num_edges();
  stats.min = std::numeric_limits<double>::infinity();
  stats.max = 0.0;
  double total = 0.0;
  for (Eigen::Index e = 0; e < table.num_edges(); ++e) {
    const double len =
        (mesh.vertices.row(table.edges(e, 0)) - mesh.vertices.row(table.edges(e, 1))).norm();
    stats.min = std::min(stats.min, len);
    stats.max = std::max(stats.max, len);
    total += len;
  }
  stats.mean = total / static_cast<double>(stats.num_edges);
  return stats;
}

MeshComponents connected_components(const SurfaceMesh& mesh) {
  require_well_formed(mesh);
  const auto nv = static_cast<int>(mesh.num_vertices());
  DisjointSets sets(nv);
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    for (int k = 1; k < 3; ++k) {
      sets.unite(mesh.faces(f, 0), mesh.faces(f, k));
    }
  }
  MeshComponents out;
  out.face_label.resize(mesh.num_faces());
  out.vertex_label = Eigen::VectorXi::Constant(nv, -1);
  std::vector<int> label_of_root(static_cast<std::size_t>(nv), -1);
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    const int root = sets.find(mesh.faces(f, 0));
    if (label_of_root[root] < 0) {
      label_of_root[root] = out.count++;
    }
    out.face_label(f) = label_of_root[root];
    for (int k = 0; k < 3; ++k) {
      out.vertex_label(mesh.faces(f, k)) = label_of_root[root];
    }
  }
  return out;
}

Eigen::Index euler_characteristic(const SurfaceMesh& mesh) {
  const EdgeTable table = build_edge_table(mesh);
  std::vector<char> used(static_cast<std::size_t>(mesh.num_vertices()), 0);
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      used[mesh.faces(f, k)] = 1;
    }
  }
  const auto num_used =
      static_cast<Eigen::Index>(std::count(used.begin(), used.end(), static_cast<char>(1)));
  return num_used - table.num_edges() + mesh.num_faces();
}

Eigen::Index genus(const SurfaceMesh& mesh) {
  const EdgeTable table = build_edge_table(mesh);
  Eigen::Index boundary = 0;
  Eigen::Index non_manifold = 0;
  for (Eigen::Index e = 0; e < table.num_edges(); ++e) {
    const int n = table.num_uses(e);
    boundary += n == 1 ? 1 : 0;
    non_manifold += n > 2 ? 1 : 0;
  }
  if (mesh.num_faces() == 0 || boundary > 0 || non_manifold > 0) {
    throw TopologyError(mesh_label(mesh) +
                        ": genus is defined for a closed, edge-manifold surface; found " +
                        std::to_string(mesh.num_faces()) + " faces, " + std::to_string(boundary) +
                        " boundary edges, " + std::to_string(non_manifold) + " non-manifold edges");
  }
  const Eigen::Index chi = euler_characteristic(mesh);
  const Eigen::Index twice_genus = 2 * connected_components(mesh).count - chi;
  if (twice_genus % 2 != 0 || twice_genus < 0) {
    throw TopologyError(mesh_label(mesh) + ": Euler characteristic " + std::to_string(chi) +
                        " is not that of an orientable closed surface");
  }
  return twice_genus / 2;
}

double winding_number(const SurfaceMesh& mesh, const Eigen::Vector3d& point) {
  require_well_formed(mesh);
  if (!point.allFinite()) {
    throw InputError("winding_number: query point is not finite");
  }
  double solid_angle = 0.0;
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d a = corner(mesh, f, 0) - point;
    const Eigen::Vector3d b = corner(mesh, f, 1) - point;
    const Eigen::Vector3d c = corner(mesh, f, 2) - point;
    const double la = a.norm();
    const double lb = b.norm();
    const double lc = c.norm();
    const double numerator = a.dot(b.cross(c));
    const double denominator = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    solid_angle += 2.0 * std::atan2(numerator, denominator);
  }
  constexpr double pi = 3.14159265358979323846;
  return solid_angle / (4.0 * pi);
}

} // namespace artimate::mesh
