#include "mesh/triangle_tree.h"

#include "core/error.h"
#include "mesh/measures.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <unordered_map>

namespace artimate::mesh {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Triangle = Kernel::Triangle_3;
using Segment = Kernel::Segment_3;
using TriangleIt = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, TriangleIt>;
using Traits = CGAL::AABB_traits<Kernel, Primitive>;
using Tree = CGAL::AABB_tree<Traits>;

std::uint64_t edge_key(int i, int j) {
  const auto lo = static_cast<std::uint32_t>(std::min(i, j));
  const auto hi = static_cast<std::uint32_t>(std::max(i, j));
  return (std::uint64_t(lo) << 32) | hi;
}

} // namespace

TrianglePoint closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                        const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) {
    return {a, {1, 0, 0}, TriangleFeature::vertex_a};
  }
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) {
    return {b, {0, 1, 0}, TriangleFeature::vertex_b};
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double v = d1 / (d1 - d3);
    return {a + v * ab, {1 - v, v, 0}, TriangleFeature::edge_ab};
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) {
    return {c, {0, 0, 1}, TriangleFeature::vertex_c};
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double w = d2 / (d2 - d6);
    return {a + w * ac, {1 - w, 0, w}, TriangleFeature::edge_ca};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {b + w * (c - b), {0, 1 - w, w}, TriangleFeature::edge_bc};
  }
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0.0)) {
    return {a, {1, 0, 0}, TriangleFeature::vertex_a}; // degenerate: every region test failed
  }
  const double v = vb / denom, w = vc / denom;
  return {a + ab * v + ac * w, {1 - v - w, v, w}, TriangleFeature::face};
}

// ---- TriangleTree ---------------------------------------------------------------------

struct TriangleTree::Impl {
  Eigen::MatrixX3d vertices;
  Eigen::MatrixX3i faces;
  std::vector<Triangle> triangles;       // the non-degenerate faces, in face order
  std::vector<Eigen::Index> tree_face;   // triangle -> row of faces
  Tree tree;

  Eigen::Index face_of(const Primitive::Id& id) const {
    return tree_face[static_cast<std::size_t>(id - triangles.cbegin())];
  }
};

namespace {

// AABB_tree::traversal() protocol (as CGAL's Do_intersect_traits) that stops at the first
// face met, skipping the faces incident to one vertex.
class BlockedTraversal {
public:
  BlockedTraversal(const Traits& traits, const std::vector<Triangle>& triangles,
                   const std::vector<Eigen::Index>& tree_face, const Eigen::MatrixX3i& faces,
                   Eigen::Index vertex)
      : traits_(traits), triangles_(triangles), tree_face_(tree_face), faces_(faces),
        vertex_(vertex) {}

  bool go_further() const { return !is_blocked_; }

  void intersection(const Segment& query, const Primitive& primitive) {
    const Eigen::Index f =
        tree_face_[static_cast<std::size_t>(primitive.id() - triangles_.cbegin())];
    if (vertex_ >= 0 &&
        (faces_(f, 0) == vertex_ || faces_(f, 1) == vertex_ || faces_(f, 2) == vertex_)) {
      return;
    }
    if (traits_.do_intersect_object()(query, primitive)) {
      is_blocked_ = true;
    }
  }

  template <class Node>
  bool do_intersect(const Segment& query, const Node& node) const {
    return traits_.do_intersect_object()(query, node.bbox());
  }

  bool is_blocked() const { return is_blocked_; }

private:
  const Traits& traits_;
  const std::vector<Triangle>& triangles_;
  const std::vector<Eigen::Index>& tree_face_;
  const Eigen::MatrixX3i& faces_;
  Eigen::Index vertex_;
  bool is_blocked_ = false;
};

} // namespace

TriangleTree::TriangleTree(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces)
    : impl_(std::make_unique<Impl>()) {
  const Eigen::Index nv = vertices.rows();
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int i = faces(f, k);
      if (i < 0 || i >= nv) {
        throw InputError("triangle tree: face " + std::to_string(f) + " refers to vertex " +
                         std::to_string(i) + " but the surface has " + std::to_string(nv) +
                         " vertices");
      }
      if (!vertices.row(i).allFinite()) {
        throw InputError("triangle tree: vertex " + std::to_string(i) + " of face " +
                         std::to_string(f) + " is not finite");
      }
    }
  }
  impl_->vertices = vertices;
  impl_->faces = faces;
  impl_->triangles.reserve(static_cast<std::size_t>(faces.rows()));
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    Point q[3];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Index i = faces(f, k);
      q[k] = Point(vertices(i, 0), vertices(i, 1), vertices(i, 2));
    }
    if (CGAL::collinear(q[0], q[1], q[2])) {
      continue;
    }
    impl_->triangles.emplace_back(q[0], q[1], q[2]);
    impl_->tree_face.push_back(f);
  }
  if (impl_->triangles.empty()) {
    throw InputError("triangle tree: the surface has no face of non-zero area (" +
                     std::to_string(faces.rows()) + " faces)");
  }
  impl_->tree.insert(impl_->triangles.cbegin(), impl_->triangles.cend());
  impl_->tree.build();
  // Built now, not lazily on the first query: later queries are then read-only and may run
  // on several threads at once.
  impl_->tree.accelerate_distance_queries();
}

TriangleTree::~TriangleTree() = default;
TriangleTree::TriangleTree(TriangleTree&&) noexcept = default;
TriangleTree& TriangleTree::operator=(TriangleTree&&) noexcept = default;

SurfacePoint TriangleTree::closest(const Eigen::Vector3d& p) const {
  const auto hit = impl_->tree.closest_point_and_primitive(Point(p.x(), p.y(), p.z()));
  SurfacePoint s;
  s.face = impl_->face_of(hit.second);
  const Eigen::Vector3d a = impl_->vertices.row(impl_->faces(s.face, 0)).transpose();
  const Eigen::Vector3d b = impl_->vertices.row(impl_->faces(s.face, 1)).transpose();
  const Eigen::Vector3d c = impl_->vertices.row(impl_->faces(s.face, 2)).transpose();
  // CGAL finds the face; the point, feature and weights come from the same Voronoi test
  // every other caller uses, so one kernel decides what "closest" means.
  const TrianglePoint t = closest_point_on_triangle(p, a, b, c);
  s.bary = t.bary;
  s.point = t.point;
  s.feature = t.feature;
  s.distance = (p - t.point).norm();
  return s;
}

bool TriangleTree::is_segment_blocked(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                      Eigen::Index ignore_vertex) const {
  const Segment seg(Point(a.x(), a.y(), a.z()), Point(b.x(), b.y(), b.z()));
  BlockedTraversal traversal(impl_->tree.traits(), impl_->triangles, impl_->tree_face,
                             impl_->faces, ignore_vertex);
  impl_->tree.traversal(seg, traversal);
  return traversal.is_blocked();
}

const Eigen::MatrixX3d& TriangleTree::vertices() const { return impl_->vertices; }
const Eigen::MatrixX3i& TriangleTree::faces() const { return impl_->faces; }
Eigen::Index TriangleTree::num_tree_faces() const {
  return static_cast<Eigen::Index>(impl_->triangles.size());
}

// ---- SignedDistance -------------------------------------------------------------------

struct SignedDistance::Impl {
  std::unique_ptr<TriangleTree> tree;
  Eigen::MatrixX3d face_normals;   // per face of F (zero rows: zero area)
  Eigen::MatrixX3d vertex_normals; // angle-weighted
  std::unordered_map<std::uint64_t, Eigen::Vector3d> edge_normals;

  Eigen::Vector3d edge_normal(int i, int j) const {
    const auto it = edge_normals.find(edge_key(i, j));
    return it == edge_normals.end() ? Eigen::Vector3d::Zero() : it->second;
  }
};

SignedDistance::SignedDistance(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces)
    : impl_(std::make_unique<Impl>()) {
  impl_->tree = std::make_unique<TriangleTree>(vertices, faces); // checks the input
  SurfaceMesh m;
  m.vertices = vertices;
  m.faces = faces;
  impl_->face_normals = face_normals(m);
  impl_->vertex_normals = vertex_normals(m);
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    if (impl_->face_normals.row(f).squaredNorm() == 0.0) {
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      // try_emplace with an explicit zero: a default-constructed Eigen vector is
      // uninitialised, and summing into it gave random signs (compare/shape.cpp had that bug).
      auto it = impl_->edge_normals.try_emplace(edge_key(faces(f, k), faces(f, (k + 1) % 3)),
                                                Eigen::Vector3d::Zero()).first;
      it->second += impl_->face_normals.row(f).transpose();
    }
  }
}

SignedDistance::~SignedDistance() = default;
SignedDistance::SignedDistance(SignedDistance&&) noexcept = default;
SignedDistance& SignedDistance::operator=(SignedDistance&&) noexcept = default;

Eigen::Vector3d SignedDistance::pseudo_normal(const SurfacePoint& s) const {
  const Eigen::MatrixX3i& f = impl_->tree->faces();
  const int ia = f(s.face, 0), ib = f(s.face, 1), ic = f(s.face, 2);
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  switch (s.feature) {
  case TriangleFeature::face: n = impl_->face_normals.row(s.face).transpose(); break;
  case TriangleFeature::edge_ab: n = impl_->edge_normal(ia, ib); break;
  case TriangleFeature::edge_bc: n = impl_->edge_normal(ib, ic); break;
  case TriangleFeature::edge_ca: n = impl_->edge_normal(ic, ia); break;
  case TriangleFeature::vertex_a: n = impl_->vertex_normals.row(ia).transpose(); break;
  case TriangleFeature::vertex_b: n = impl_->vertex_normals.row(ib).transpose(); break;
  case TriangleFeature::vertex_c: n = impl_->vertex_normals.row(ic).transpose(); break;
  }
  const double len = n.norm();
  return len > 0.0 ? Eigen::Vector3d(n / len) : n;
}

double SignedDistance::operator()(const Eigen::Vector3d& p, SurfacePoint* closest) const {
  const SurfacePoint s = impl_->tree->closest(p);
  if (closest != nullptr) {
    *closest = s;
  }
  return (p - s.point).dot(pseudo_normal(s)) < 0.0 ? -s.distance : s.distance;
}

const TriangleTree& SignedDistance::tree() const { return *impl_->tree; }

} // namespace artimate::mesh
