#pragma once
// Small tet meshes and obstacles built in code for the physics/ tests.

#include "mesh/tet_measures.h"
#include "mesh/tet_mesh.h"
#include "mesh/triangle_tree.h"

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <memory>
#include <vector>

namespace artimate::test {

/// Box origin + [0, size] meshed by nx×ny×nz cubes, each split into 6 Kuhn tets (conforming);
/// boundary vertices first (TetMesh's convention), then the interior ones.
inline mesh::TetMesh make_box(const Eigen::Vector3d& size, int nx, int ny, int nz,
                              const Eigen::Vector3d& origin = Eigen::Vector3d::Zero()) {
  const int n[3] = {nx, ny, nz};
  auto grid = [&](int i, int j, int k) { return i + (nx + 1) * (j + (ny + 1) * k); };
  const int nv = (nx + 1) * (ny + 1) * (nz + 1);
  std::vector<Eigen::Vector3d> p(static_cast<std::size_t>(nv));
  std::vector<char> boundary(static_cast<std::size_t>(nv), 0);
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        const int g = grid(i, j, k);
        p[std::size_t(g)] = origin + Eigen::Vector3d(size.x() * i / nx, size.y() * j / ny, size.z() * k / nz);
        boundary[std::size_t(g)] = i == 0 || j == 0 || k == 0 || i == nx || j == ny || k == nz;
      }
  std::vector<int> order, rank(static_cast<std::size_t>(nv));
  for (int pass = 1; pass >= 0; --pass)
    for (int g = 0; g < nv; ++g)
      if (boundary[std::size_t(g)] == pass) order.push_back(g);
  for (int r = 0; r < nv; ++r) rank[std::size_t(order[std::size_t(r)])] = r;
  mesh::TetMesh m;
  m.name = "box";
  m.vertices.resize(nv, 3);
  for (int r = 0; r < nv; ++r) m.vertices.row(r) = p[std::size_t(order[std::size_t(r)])].transpose();
  m.num_surface_vertices = std::count(boundary.begin(), boundary.end(), 1);
  std::vector<Eigen::Vector4i> tets;
  const std::array<std::array<int, 3>, 6> perms = {{{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        for (const auto& perm : perms) {
          int c[3] = {i, j, k};
          Eigen::Vector4i t;
          t(0) = rank[std::size_t(grid(c[0], c[1], c[2]))];
          for (int s = 0; s < 3; ++s) {
            ++c[perm[std::size_t(s)]];
            t(s + 1) = rank[std::size_t(grid(c[0], c[1], c[2]))];
          }
          const double v = mesh::tet_signed_volume(m.vertices.row(t(0)), m.vertices.row(t(1)),
                                                   m.vertices.row(t(2)), m.vertices.row(t(3)));
          if (v < 0) std::swap(t(2), t(3));
          tets.push_back(t);
        }
  (void)n;
  m.tets.resize(Eigen::Index(tets.size()), 4);
  for (std::size_t t = 0; t < tets.size(); ++t) m.tets.row(Eigen::Index(t)) = tets[t].transpose();
  m.boundary_faces = mesh::tet_boundary_faces(m.tets);
  return m;
}

/// The plane z = height as a large open square (two triangles) facing +z: outside is above.
inline std::unique_ptr<mesh::SignedDistance> make_floor(double height, double half_size = 1.0) {
  Eigen::MatrixX3d v(4, 3);
  v << -half_size, -half_size, height, half_size, -half_size, height, half_size, half_size, height,
      -half_size, half_size, height;
  Eigen::MatrixX3i f(2, 3);
  f << 0, 1, 2, 0, 2, 3;
  return std::make_unique<mesh::SignedDistance>(v, f);
}

/// Rows of `m` whose coordinate `axis` equals `value` (within 1e-12 m).
inline std::vector<Eigen::Index> nodes_at(const mesh::TetMesh& m, int axis, double value) {
  std::vector<Eigen::Index> out;
  for (Eigen::Index i = 0; i < m.num_vertices(); ++i)
    if (std::abs(m.vertices(i, axis) - value) < 1e-12) out.push_back(i);
  return out;
}

} // namespace artimate::test
