#pragma once
// Small meshes built in code for the mesh/ tests: closed forms are known for each.

#include "mesh/surface_mesh.h"

#include <Eigen/Geometry>

#include <cmath>
#include <map>
#include <utility>
#include <vector>

namespace artimate::test {

inline mesh::SurfaceMesh make_mesh(const std::vector<Eigen::Vector3d>& v,
                                   const std::vector<Eigen::Vector3i>& f,
                                   const std::string& name = "test") {
  mesh::SurfaceMesh m;
  m.name = name;
  m.vertices.resize(static_cast<Eigen::Index>(v.size()), 3);
  for (std::size_t i = 0; i < v.size(); ++i) {
    m.vertices.row(static_cast<Eigen::Index>(i)) = v[i].transpose();
  }
  m.faces.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t i = 0; i < f.size(); ++i) {
    m.faces.row(static_cast<Eigen::Index>(i)) = f[i].transpose();
  }
  return m;
}

/// Distance from p to triangle abc (Ericson, Real-Time Collision Detection, 5.1.5).
inline double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                      const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return (p - a).norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return (p - b).norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + ab * (d1 / (d1 - d3)))).norm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return (p - c).norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + ac * (d2 / (d2 - d6)))).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).norm();
  }
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

/// Unit cube [0,1]³, 8 vertices (index = x + 2y + 4z), 12 triangles CCW from outside.
inline mesh::SurfaceMesh unit_cube() {
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i < 8; ++i) {
    v.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  }
  const std::vector<Eigen::Vector3i> f = {
      {0, 2, 1}, {1, 2, 3}, // z = 0
      {4, 5, 6}, {5, 7, 6}, // z = 1
      {0, 1, 5}, {0, 5, 4}, // y = 0
      {2, 6, 7}, {2, 7, 3}, // y = 1
      {0, 4, 6}, {0, 6, 2}, // x = 0
      {1, 3, 7}, {1, 7, 5}, // x = 1
  };
  return make_mesh(v, f, "cube");
}

/// `m` with every vertex mapped by x → scale·x + offset.
inline mesh::SurfaceMesh transformed(mesh::SurfaceMesh m, double scale,
                                     const Eigen::Vector3d& offset) {
  m.vertices = (m.vertices * scale).rowwise() + offset.transpose();
  return m;
}

/// Faces reversed: the inside-out version of `m`.
inline mesh::SurfaceMesh inverted(mesh::SurfaceMesh m) {
  m.faces.col(1).swap(m.faces.col(2));
  return m;
}

inline mesh::SurfaceMesh inverted_cube() { return inverted(unit_cube()); }

/// Unit cube without its top (z = 1) face: 10 triangles, 4 boundary edges.
inline mesh::SurfaceMesh open_box() {
  mesh::SurfaceMesh cube = unit_cube();
  mesh::SurfaceMesh box = cube;
  box.name = "open box";
  box.faces.resize(10, 3);
  box.faces.topRows(2) = cube.faces.topRows(2);
  box.faces.bottomRows(8) = cube.faces.bottomRows(8);
  return box;
}

/// Concatenation of two meshes (faces of `b` renumbered after `a`).
inline mesh::SurfaceMesh concatenated(const mesh::SurfaceMesh& a, const mesh::SurfaceMesh& b) {
  mesh::SurfaceMesh m;
  m.name = a.name + "+" + b.name;
  m.vertices.resize(a.num_vertices() + b.num_vertices(), 3);
  m.vertices << a.vertices, b.vertices;
  m.faces.resize(a.num_faces() + b.num_faces(), 3);
  m.faces << a.faces, (b.faces.array() + static_cast<int>(a.num_vertices())).matrix();
  return m;
}

/// Two unit cubes, the second shifted by 3 along x: 2 components.
inline mesh::SurfaceMesh two_disjoint_cubes() {
  return concatenated(unit_cube(), transformed(unit_cube(), 1.0, {3, 0, 0}));
}

/// Two unit cubes overlapping (the second shifted by (0.5, 0.5, 0.5)): faces 0–11 of the
/// first cut faces 12–23 of the second.
inline mesh::SurfaceMesh intersecting_cubes() {
  return concatenated(unit_cube(), transformed(unit_cube(), 1.0, {0.5, 0.5, 0.5}));
}

/// Two triangles: face 1 pierces the interior of face 0 at (0.25, 0.25, 0).
inline mesh::SurfaceMesh crossing_triangles() {
  return make_mesh(
      {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.25, 0.25, -1}, {0.25, 0.25, 1}, {1.5, 0.25, 0}},
      {{0, 1, 2}, {3, 4, 5}}, "crossing");
}

/// Flips the faces whose normal points towards the origin (for convex shapes around it).
inline void orient_outward_about_origin(mesh::SurfaceMesh& m) {
  for (Eigen::Index f = 0; f < m.num_faces(); ++f) {
    const Eigen::Vector3d a = m.vertices.row(m.faces(f, 0)).transpose();
    const Eigen::Vector3d b = m.vertices.row(m.faces(f, 1)).transpose();
    const Eigen::Vector3d c = m.vertices.row(m.faces(f, 2)).transpose();
    if ((b - a).cross(c - a).dot(a + b + c) < 0) {
      std::swap(m.faces(f, 1), m.faces(f, 2));
    }
  }
}

/// Regular octahedron with vertices at ±r on the axes: V = 4r³/3, A = 4√3 r².
inline mesh::SurfaceMesh octahedron(double r = 1.0) {
  mesh::SurfaceMesh m = make_mesh(
      {{r, 0, 0}, {-r, 0, 0}, {0, r, 0}, {0, -r, 0}, {0, 0, r}, {0, 0, -r}},
      {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}},
      "octahedron");
  orient_outward_about_origin(m);
  return m;
}

/// Icosahedron subdivided `level` times (each triangle into 4, midpoints pushed to the
/// sphere): 10·4^k + 2 vertices on the sphere of radius r about the origin, 20·4^k faces.
inline mesh::SurfaceMesh icosphere(int level, double r = 1.0) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                    {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                    {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : v) {
    p.normalize();
  }
  std::vector<Eigen::Vector3i> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int k = 0; k < level; ++k) {
    std::map<std::pair<int, int>, int> midpoint;
    auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = midpoint.find(key);
      if (it != midpoint.end()) {
        return it->second;
      }
      v.push_back((v[static_cast<std::size_t>(a)] + v[static_cast<std::size_t>(b)]).normalized());
      const int id = static_cast<int>(v.size()) - 1;
      midpoint.emplace(key, id);
      return id;
    };
    std::vector<Eigen::Vector3i> next;
    for (const auto& tri : f) {
      const int ab = mid(tri(0), tri(1));
      const int bc = mid(tri(1), tri(2));
      const int ca = mid(tri(2), tri(0));
      next.emplace_back(tri(0), ab, ca);
      next.emplace_back(tri(1), bc, ab);
      next.emplace_back(tri(2), ca, bc);
      next.emplace_back(ab, bc, ca);
    }
    f = std::move(next);
  }
  for (auto& p : v) {
    p *= r;
  }
  mesh::SurfaceMesh m = make_mesh(v, f, "icosphere");
  orient_outward_about_origin(m);
  return m;
}

/// Latitude–longitude sphere of radius r: 2 poles + (rings − 1)·segments vertices,
/// 2·segments·(rings − 1) faces. rings = 12, segments = 83 gives 915 vertices, 1826 faces.
inline mesh::SurfaceMesh uv_sphere(int rings, int segments, double r = 1.0) {
  const double pi = 3.14159265358979323846;
  std::vector<Eigen::Vector3d> v = {{0, 0, r}, {0, 0, -r}};
  for (int i = 1; i < rings; ++i) {
    const double theta = pi * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double phi = 2 * pi * j / segments;
      v.emplace_back(r * std::sin(theta) * std::cos(phi), r * std::sin(theta) * std::sin(phi),
                     r * std::cos(theta));
    }
  }
  auto at = [segments](int ring, int j) { return 2 + (ring - 1) * segments + (j % segments); };
  std::vector<Eigen::Vector3i> f;
  for (int j = 0; j < segments; ++j) {
    f.emplace_back(0, at(1, j), at(1, j + 1));
    f.emplace_back(1, at(rings - 1, j + 1), at(rings - 1, j));
    for (int i = 1; i + 1 < rings; ++i) {
      f.emplace_back(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      f.emplace_back(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  }
  mesh::SurfaceMesh m = make_mesh(v, f, "uv sphere");
  orient_outward_about_origin(m);
  return m;
}

/// Torus about the z axis (major radius R, tube radius r), n × m quads split in two,
/// outward-oriented: χ = 0, genus 1.
inline mesh::SurfaceMesh torus(double R, double r, int n, int m) {
  const double pi = 3.14159265358979323846;
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i < n; ++i) {
    const double theta = 2 * pi * i / n;
    for (int j = 0; j < m; ++j) {
      const double phi = 2 * pi * j / m;
      v.emplace_back((R + r * std::cos(phi)) * std::cos(theta),
                     (R + r * std::cos(phi)) * std::sin(theta), r * std::sin(phi));
    }
  }
  auto at = [n, m](int i, int j) { return (i % n) * m + (j % m); };
  std::vector<Eigen::Vector3i> f;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < m; ++j) {
      // (i,j) → (i+1,j) → (i+1,j+1): ∂θ × ∂φ points away from the tube's centre line.
      f.emplace_back(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      f.emplace_back(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  }
  return make_mesh(v, f, "torus");
}

/// Every face with its own three vertices (what an STL file holds).
inline mesh::SurfaceMesh triangle_soup(const mesh::SurfaceMesh& m) {
  mesh::SurfaceMesh soup;
  soup.name = m.name;
  soup.vertices.resize(3 * m.num_faces(), 3);
  soup.faces.resize(m.num_faces(), 3);
  for (Eigen::Index f = 0; f < m.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      soup.vertices.row(3 * f + k) = m.vertices.row(m.faces(f, k));
      soup.faces(f, k) = static_cast<int>(3 * f + k);
    }
  }
  return soup;
}

} // namespace artimate::test
