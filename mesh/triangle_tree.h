#pragma once
/// \file
/// \brief The one AABB structure over a triangle surface, on plain (V, F): closest points,
/// signed distances and segment blocking. Used for virtual coils and volume-correction
/// anchors (closest point), shape measures and contact with rigid parts (signed distance)
/// and bone-heat visibility (segment blocking).
///
/// closest_point_on_triangle() is Ericson's Voronoi-region test ("Real-Time Collision
/// Detection", 2005, 5.1.5), which also reports the feature (face, edge, vertex) the point
/// lies on; TriangleTree finds the nearest face with a CGAL AABB tree built once (exact
/// predicates, double constructions); SignedDistance signs the distance by the
/// angle-weighted pseudo-normal of that feature (Bærentzen & Aanæs 2005), exact for a
/// closed, outward-oriented, manifold surface. Queries are const and safe to run from
/// several threads at once.

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace artimate::mesh {

/// \brief Where on a triangle (a, b, c) the closest point lies.
enum class TriangleFeature { face, edge_ab, edge_bc, edge_ca, vertex_a, vertex_b, vertex_c };

/// \brief The closest point of one triangle.
struct TrianglePoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero(); ///< same frame and unit as the input
  Eigen::Vector3d bary{1.0, 0.0, 0.0};             ///< weights of a, b, c; sum 1
  TriangleFeature feature = TriangleFeature::vertex_a;
};

/// \brief The point of triangle (a, b, c) closest to `p`. A degenerate triangle still gives
/// a point on it (its vertex and edge regions are tested first).
TrianglePoint closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                        const Eigen::Vector3d& b, const Eigen::Vector3d& c);

/// \brief A point on a surface: its face, barycentric coordinates and distance to the query.
struct SurfacePoint {
  Eigen::Index face = -1;                          ///< row of F (the caller's face list)
  Eigen::Vector3d bary{1.0, 0.0, 0.0};             ///< weights of the face's corners, sum 1
  Eigen::Vector3d point = Eigen::Vector3d::Zero(); ///< the closest point, frame of V
  double distance = 0.0;                           ///< |query − point|, unit of V
  TriangleFeature feature = TriangleFeature::face;
};

/// \brief An AABB tree over the faces of (V, F), built once: closest points in O(log #F)
/// and segment–surface tests. The surface is copied (the tree keeps no reference to the
/// caller's matrices). Faces whose corners are exactly collinear (or repeat a vertex) are
/// left out of the tree — they have no interior and CGAL's triangle predicates need one —
/// so no query returns them; face indices in results always index the F given here.
class TriangleTree {
public:
  /// \param vertices #V×3, any unit and frame
  /// \param faces #F×3 indices into vertices
  /// \throws InputError if no face has three non-collinear corners, an index is out of
  ///         range or a corner of a face is not finite
  TriangleTree(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces);
  ~TriangleTree();
  TriangleTree(TriangleTree&&) noexcept;
  TriangleTree& operator=(TriangleTree&&) noexcept;

  /// \brief The closest point of the surface to `p` (same frame and unit as V). Where
  /// several faces share the closest point (an edge or a vertex), which of them is returned
  /// is unspecified; the point, the distance and the blend of corner values are the same.
  SurfacePoint closest(const Eigen::Vector3d& p) const;

  /// \brief Whether the segment a→b meets a face of the tree other than those incident to
  /// vertex `ignore_vertex` (−1: none ignored). Exact predicate.
  bool is_segment_blocked(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                          Eigen::Index ignore_vertex = -1) const;

  const Eigen::MatrixX3d& vertices() const;
  const Eigen::MatrixX3i& faces() const;   ///< F as given (all faces)
  Eigen::Index num_tree_faces() const;     ///< faces in the tree (the non-degenerate ones)

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// \brief Signed distance to a closed, outward-oriented triangle surface: positive outside,
/// negative inside, by the angle-weighted pseudo-normal of the closest feature. On an open
/// surface the sign is that of the side of the nearest feature (one-sided, by the face
/// normals' orientation), which is how contact with open shells is defined.
class SignedDistance {
public:
  /// \throws InputError as TriangleTree
  SignedDistance(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces);
  ~SignedDistance();
  SignedDistance(SignedDistance&&) noexcept;
  SignedDistance& operator=(SignedDistance&&) noexcept;

  /// \brief Signed distance of `p` (unit of V); the closest point in `closest` when given.
  double operator()(const Eigen::Vector3d& p, SurfacePoint* closest = nullptr) const;
  /// \brief The pseudo-normal (unit, outward) of the feature a closest point lies on.
  Eigen::Vector3d pseudo_normal(const SurfacePoint& s) const;

  const TriangleTree& tree() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

} // namespace artimate::mesh
