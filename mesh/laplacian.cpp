#include "mesh/laplacian.h"

#include <Eigen/Geometry>

#include <algorithm>

namespace artimate::mesh {

Eigen::SparseMatrix<double> CotangentLaplacian::matrix(Eigen::Index num_vertices) const {
  Eigen::SparseMatrix<double> l(num_vertices, num_vertices);
  l.setFromTriplets(triplets.begin(), triplets.end());
  return l;
}

CotangentLaplacian cotangent_laplacian(const Eigen::MatrixX3d& vertices,
                                       const Eigen::MatrixX3i& faces,
                                       const LaplacianOptions& options) {
  CotangentLaplacian out;
  out.areas = Eigen::VectorXd::Zero(vertices.rows());
  out.is_used_face.assign(static_cast<std::size_t>(faces.rows()), 0);
  out.triplets.reserve(static_cast<std::size_t>(12 * faces.rows()));
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    const int idx[3] = {faces(f, 0), faces(f, 1), faces(f, 2)};
    if (idx[0] == idx[1] || idx[1] == idx[2] || idx[2] == idx[0]) {
      continue;
    }
    const Eigen::Vector3d p[3] = {vertices.row(idx[0]).transpose(), vertices.row(idx[1]).transpose(),
                                  vertices.row(idx[2]).transpose()};
    const double longest = std::max(
        {(p[1] - p[0]).squaredNorm(), (p[2] - p[1]).squaredNorm(), (p[0] - p[2]).squaredNorm()});
    const double twice_area = (p[1] - p[0]).cross(p[2] - p[0]).norm();
    // Degenerate triangles (no area to speak of) would give infinite cotangents.
    if (!(twice_area > options.degenerate_ratio * longest)) {
      continue;
    }
    out.is_used_face[static_cast<std::size_t>(f)] = 1;
    double cot[3];
    double dots[3];
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d e1 = p[(c + 1) % 3] - p[c];
      const Eigen::Vector3d e2 = p[(c + 2) % 3] - p[c];
      dots[c] = e1.dot(e2);
      cot[c] = dots[c] / twice_area; // |e1 × e2| is twice the area at every corner
    }
    for (int c = 0; c < 3; ++c) {
      // Corner c is opposite the edge (c+1, c+2).
      const int i = idx[(c + 1) % 3], j = idx[(c + 2) % 3];
      const double w = 0.5 * cot[c];
      out.triplets.emplace_back(i, j, -w);
      out.triplets.emplace_back(j, i, -w);
      out.triplets.emplace_back(i, i, w);
      out.triplets.emplace_back(j, j, w);
    }
    const double area = 0.5 * twice_area;
    if (options.vertex_area == VertexArea::barycentric) {
      for (int c = 0; c < 3; ++c) {
        out.areas[idx[c]] += area / 3.0;
      }
      continue;
    }
    // Meyer et al. 2003, "mixed" area: the Voronoi region where the triangle is not obtuse,
    // else half the triangle to the obtuse corner and a quarter to the others.
    const int obtuse = dots[0] < 0.0 ? 0 : dots[1] < 0.0 ? 1 : dots[2] < 0.0 ? 2 : -1;
    for (int c = 0; c < 3; ++c) {
      double a = 0.0;
      if (obtuse < 0) {
        const int n1 = (c + 1) % 3, n2 = (c + 2) % 3;
        // |P Q|² cot R + |P R|² cot Q over 8, Q and R the other corners.
        a = ((p[n1] - p[c]).squaredNorm() * cot[n2] + (p[n2] - p[c]).squaredNorm() * cot[n1]) / 8.0;
      } else {
        a = c == obtuse ? area / 2.0 : area / 4.0;
      }
      out.areas[idx[c]] += a;
    }
  }
  return out;
}

} // namespace artimate::mesh
