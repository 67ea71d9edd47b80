#include "rig/surface_points.h"

#include "core/error.h"

#include <algorithm>
#include <functional>
#include <map>
#include <utility>

namespace artimate::rig {

SurfacePointBinding bind_surface_points(const mesh::SurfaceMesh& surface,
                                        const SkinWeights& surface_weights,
                                        const Eigen::MatrixX3d& points) {
  return bind_surface_points(mesh::TriangleTree(surface.vertices, surface.faces), surface_weights,
                             points);
}

SurfacePointBinding bind_surface_points(const mesh::TriangleTree& tree,
                                        const SkinWeights& surface_weights,
                                        const Eigen::MatrixX3d& points) {
  if (surface_weights.num_vertices() != tree.vertices().rows()) {
    throw InputError("surface points: " + std::to_string(surface_weights.num_vertices()) +
                     " skin weights for a surface of " + std::to_string(tree.vertices().rows()) +
                     " vertices");
  }
  SurfacePointBinding out;
  out.rest = points;
  out.weights.num_bones = surface_weights.num_bones;
  const Eigen::MatrixX3i& faces = tree.faces();
  for (Eigen::Index k = 0; k < points.rows(); ++k) {
    const Eigen::Vector3d p = points.row(k).transpose();
    if (!p.allFinite()) {
      throw InputError("surface points: point " + std::to_string(k) + " is not finite");
    }
    const mesh::SurfacePoint sp = tree.closest(p);
    std::map<int, double> blend;
    for (int corner = 0; corner < 3; ++corner) {
      const VertexInfluences& vi =
          surface_weights.vertices[static_cast<std::size_t>(faces(sp.face, corner))];
      for (int slot = 0; slot < kMaxInfluences; ++slot) {
        if (vi.weight[slot] > 0.0) {
          blend[vi.index[slot]] += sp.bary[corner] * vi.weight[slot];
        }
      }
    }
    std::vector<std::pair<double, int>> ranked;
    for (const auto& [bone, w] : blend) {
      ranked.emplace_back(w, bone);
    }
    std::sort(ranked.begin(), ranked.end(), std::greater<>());
    VertexInfluences vi;
    double total = 0.0;
    for (std::size_t slot = 0; slot < ranked.size() && slot < kMaxInfluences; ++slot) {
      total += ranked[slot].first;
    }
    for (std::size_t slot = 0; slot < ranked.size() && slot < kMaxInfluences; ++slot) {
      vi.index[slot] = ranked[slot].second;
      vi.weight[slot] = ranked[slot].first / total;
    }
    out.weights.vertices.push_back(vi);
    out.anchors.push_back(sp);
  }
  return out;
}

} // namespace artimate::rig
