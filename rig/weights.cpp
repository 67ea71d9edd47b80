#include "rig/weights.h"

#include "core/error.h"
#include "mesh/check.h"

#include "core/disjoint_sets.h"
#include "mesh/laplacian.h"
#include "mesh/triangle_tree.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <memory>
#include <numeric>
#include <sstream>
#include <string>
#include <utility>

namespace artimate::rig {

int VertexInfluences::count() const {
  int n = 0;
  for (double w : weight) {
    n += w != 0.0 ? 1 : 0;
  }
  return n;
}

Eigen::MatrixXd SkinWeights::dense() const {
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(num_vertices(), num_influences());
  for (Eigen::Index v = 0; v < num_vertices(); ++v) {
    const VertexInfluences& vi = vertices[static_cast<std::size_t>(v)];
    for (int k = 0; k < kMaxInfluences; ++k) {
      if (vi.weight[k] != 0.0) {
        d(v, vi.index[k]) += vi.weight[k];
      }
    }
  }
  return d;
}

int jaw_influence(const Armature& armature) { return static_cast<int>(armature.bones.size()); }

namespace {

std::string num(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

} // namespace

void require_valid_weights(const SkinWeights& weights, Eigen::Index num_vertices, int num_bones,
                           const std::string& what) {
  if (weights.num_bones != num_bones) {
    throw InputError(what + ": weights were made for " + std::to_string(weights.num_bones) +
                     " bones, the armature has " + std::to_string(num_bones));
  }
  if (weights.num_vertices() != num_vertices) {
    throw InputError(what + ": weights for " + std::to_string(weights.num_vertices()) +
                     " vertices, the mesh has " + std::to_string(num_vertices));
  }
  for (Eigen::Index v = 0; v < num_vertices; ++v) {
    const VertexInfluences& vi = weights.vertices[static_cast<std::size_t>(v)];
    double sum = 0.0;
    for (int k = 0; k < kMaxInfluences; ++k) {
      const double w = vi.weight[k];
      const int i = vi.index[k];
      if (!std::isfinite(w) || w < 0.0) {
        throw InputError(what + ": vertex " + std::to_string(v) + " slot " + std::to_string(k) +
                         ": weight " + num(w) + " (expected a finite value >= 0)");
      }
      if (i < 0 || i > num_bones) {
        throw InputError(what + ": vertex " + std::to_string(v) + " slot " + std::to_string(k) +
                         ": influence index " + std::to_string(i) + " (expected 0.." +
                         std::to_string(num_bones) + ", " + std::to_string(num_bones) +
                         " = the jaw)");
      }
      sum += w;
    }
    if (!(std::abs(sum - 1.0) <= 1e-6)) {
      throw InputError(what + ": vertex " + std::to_string(v) + ": weights sum to " + num(sum) +
                       " (expected 1 within 1e-6)");
    }
  }
}

namespace {

void check_sparsify_options(const SparsifyOptions& o) {
  if (!(o.prune_threshold >= 0.0 && o.prune_threshold < 1.0)) {
    throw InputError("prune_threshold " + num(o.prune_threshold) + " (expected 0 <= t < 1)");
  }
  if (o.max_influences < 1 || o.max_influences > kMaxInfluences) {
    throw InputError("max_influences " + std::to_string(o.max_influences) + " (expected 1.." +
                     std::to_string(kMaxInfluences) + ")");
  }
}

// Clamped, pruned, top-k, renormalised influences of one row; the caller has checked the
// options and that the row is finite with a positive entry.
VertexInfluences sparsify_row(const Eigen::Ref<const Eigen::RowVectorXd>& row,
                              const SparsifyOptions& o, std::vector<std::pair<double, int>>& buf) {
  buf.clear();
  int best = 0;
  double best_w = -1.0;
  for (Eigen::Index j = 0; j < row.size(); ++j) {
    const double w = std::clamp(row(j), 0.0, 1.0);
    if (w > best_w) {
      best_w = w;
      best = static_cast<int>(j);
    }
    if (w > 0.0 && w >= o.prune_threshold) {
      buf.emplace_back(w, static_cast<int>(j));
    }
  }
  if (buf.empty()) {
    buf.emplace_back(best_w, best);
  }
  // Largest first; equal weights keep the lower index first, so the result is deterministic.
  const auto keep = std::min<std::size_t>(buf.size(), static_cast<std::size_t>(o.max_influences));
  std::partial_sort(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(keep), buf.end(),
                    [](const auto& a, const auto& b) {
                      return a.first > b.first || (a.first == b.first && a.second < b.second);
                    });
  double sum = 0.0;
  for (std::size_t k = 0; k < keep; ++k) {
    sum += buf[k].first;
  }
  VertexInfluences vi;
  for (std::size_t k = 0; k < keep; ++k) {
    vi.index[k] = buf[k].second;
    vi.weight[k] = buf[k].first / sum;
  }
  return vi;
}

} // namespace

SkinWeights sparsify_weights(const Eigen::MatrixXd& dense, int num_bones,
                             const SparsifyOptions& options) {
  check_sparsify_options(options);
  if (num_bones < 0 || (dense.cols() != num_bones && dense.cols() != num_bones + 1)) {
    throw InputError("sparsify_weights: " + std::to_string(dense.cols()) + " columns for " +
                     std::to_string(num_bones) + " bones (expected " + std::to_string(num_bones) +
                     " or " + std::to_string(num_bones + 1) + ")");
  }
  for (Eigen::Index v = 0; v < dense.rows(); ++v) {
    if (!dense.row(v).allFinite()) {
      throw InputError("sparsify_weights: row " + std::to_string(v) + " has a non-finite weight");
    }
    if (!(dense.row(v).maxCoeff() > 0.0)) {
      throw InputError("sparsify_weights: row " + std::to_string(v) +
                       " has no positive weight (largest " + num(dense.row(v).maxCoeff()) + ")");
    }
  }
  SkinWeights out;
  out.num_bones = num_bones;
  out.vertices.resize(static_cast<std::size_t>(dense.rows()));
  std::vector<std::pair<double, int>> buf;
  for (Eigen::Index v = 0; v < dense.rows(); ++v) {
    out.vertices[static_cast<std::size_t>(v)] = sparsify_row(dense.row(v), options, buf);
  }
  return out;
}

SkinWeights rigid_weights(Eigen::Index num_vertices, const Armature& armature, int influence) {
  const int nb = static_cast<int>(armature.bones.size());
  if (influence < 0 || influence > nb) {
    throw InputError("rigid_weights: influence " + std::to_string(influence) + " (expected 0.." +
                     std::to_string(nb) + ": a bone, or " + std::to_string(nb) + " for the jaw)");
  }
  if (num_vertices < 0) {
    throw InputError("rigid_weights: negative vertex count " + std::to_string(num_vertices));
  }
  SkinWeights out;
  out.num_bones = nb;
  VertexInfluences vi;
  vi.index[0] = influence;
  vi.weight[0] = 1.0;
  out.vertices.assign(static_cast<std::size_t>(num_vertices), vi);
  return out;
}

SkinWeights jaw_weights(Eigen::Index num_vertices, const Armature& armature) {
  return rigid_weights(num_vertices, armature, jaw_influence(armature));
}

namespace {

void check_options(const BoneHeatOptions& o) {
  check_sparsify_options(o.sparsify);
  if (!(o.heat_constant > 0.0 && std::isfinite(o.heat_constant))) {
    throw InputError("bone heat: heat_constant " + num(o.heat_constant) +
                     " (expected a finite value > 0)");
  }
  if (!(o.tie_tolerance >= 0.0 && o.tie_tolerance <= 1.0)) {
    throw InputError("bone heat: tie_tolerance " + num(o.tie_tolerance) + " (expected 0..1)");
  }
  if (!(o.visibility_epsilon >= 0.0 && o.visibility_epsilon <= 0.01)) {
    throw InputError("bone heat: visibility_epsilon " + num(o.visibility_epsilon) +
                     " (expected 0..0.01 of the bounding-box diagonal)");
  }
  if (!(o.min_distance > 0.0 && o.min_distance <= 0.01)) {
    throw InputError("bone heat: min_distance " + num(o.min_distance) +
                     " (expected > 0 and <= 0.01 of the bounding-box diagonal)");
  }
}


Eigen::Vector3d closest_on_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                   const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double ab2 = ab.squaredNorm();
  if (!(ab2 > 0.0)) {
    return a; // a zero-length bone is a point
  }
  const double t = std::clamp((p - a).dot(ab) / ab2, 0.0, 1.0);
  return a + t * ab;
}

// Visible bones nearest a vertex: the bones sharing its heat and their common distance.
struct Nearest {
  double distance = 0.0;  // normalised units, floored at min_distance
  std::vector<int> bones; // empty: no bone visible
};

class HeatProblem {
public:
  HeatProblem(const mesh::SurfaceMesh& mesh, const Armature& armature, const BoneHeatOptions& o)
      : mesh_(mesh), options_(o), nv_(mesh.num_vertices()),
        nb_(static_cast<int>(armature.bones.size())) {
    normalise(armature);
    classify_faces();
  }

  BoneHeatResult solve() {
    BoneHeatResult result;
    result.num_components = num_components_;
    if (options_.use_visibility) {
      build_tree();
    }

    // Per vertex: the nearest visible bones; per component: whether any vertex saw a bone.
    std::vector<Nearest> nearest(static_cast<std::size_t>(nv_));
    std::vector<char> component_sees(static_cast<std::size_t>(num_components_), 0);
    std::vector<std::pair<double, int>> order;
    for (Eigen::Index v = 0; v < nv_; ++v) {
      Nearest& n = nearest[static_cast<std::size_t>(v)];
      const int c = component_[static_cast<std::size_t>(v)];
      if (c < 0) {
        ++result.num_unreferenced_vertices;
        n = nearest_bones(v, false, order);
        continue;
      }
      n = nearest_bones(v, options_.use_visibility, order);
      if (n.bones.empty()) {
        ++result.num_vertices_without_visible_bone;
      } else {
        component_sees[static_cast<std::size_t>(c)] = 1;
      }
    }
    // A component that sees no bone at all (a separate part outside the armature, or a mesh
    // whose scale was never applied) would get no heat and make the system singular: it
    // takes its heat from the nearest bones, visibility ignored.
    for (int c = 0; c < num_components_; ++c) {
      if (!component_sees[static_cast<std::size_t>(c)]) {
        ++result.num_fallback_components;
      }
    }
    result.used_fallback = result.num_fallback_components > 0;
    if (result.used_fallback) {
      for (Eigen::Index v = 0; v < nv_; ++v) {
        const int c = component_[static_cast<std::size_t>(v)];
        if (c >= 0 && !component_sees[static_cast<std::size_t>(c)]) {
          nearest[static_cast<std::size_t>(v)] = nearest_bones(v, false, order);
        }
      }
    }

    // (A·H + L_c) w_b = A·H·p_b; rows of unreferenced vertices are w_b = p_b.
    std::vector<Eigen::Triplet<double>> triplets = laplacian_.triplets;
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(nv_, nb_);
    for (Eigen::Index v = 0; v < nv_; ++v) {
      const Nearest& n = nearest[static_cast<std::size_t>(v)];
      const bool is_unreferenced = component_[static_cast<std::size_t>(v)] < 0;
      const double k = static_cast<double>(n.bones.size());
      // Baran & Popović: k equidistant bones each get p = 1/k and H = k·c/d², so each
      // contributes c/d² to the right-hand side.
      // A vertex that sees no bone (in a component that does) gets no heat: H = 0.
      const double ah = is_unreferenced ? 1.0
                        : n.bones.empty()
                            ? 0.0
                            : laplacian_.areas[v] * options_.heat_constant * k /
                                  (n.distance * n.distance);
      if (ah != 0.0) {
        triplets.emplace_back(static_cast<int>(v), static_cast<int>(v), ah);
      }
      for (int b : n.bones) {
        rhs(v, b) = ah / k;
      }
    }
    Eigen::SparseMatrix<double> m(nv_, nv_);
    m.setFromTriplets(triplets.begin(), triplets.end());
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt;
    ldlt.compute(m);
    if (ldlt.info() != Eigen::Success) {
      throw SolverError(mesh_label() + ": bone heat: the sparse LDLT factorisation of the " +
                        std::to_string(nv_) + "x" + std::to_string(nv_) +
                        " heat system failed (degenerate triangles?)");
    }
    const Eigen::MatrixXd w = ldlt.solve(rhs);
    if (ldlt.info() != Eigen::Success || !w.allFinite()) {
      throw SolverError(mesh_label() + ": bone heat: back-substitution gave no finite solution");
    }

    // Every row should have a positive weight: the solution sums to 1 over the bones (the
    // right-hand sides sum to A·H·1), so after clamping the largest is at least 1/#bones.
    // Should round-off on a badly conditioned system leave a row without one, the vertex
    // goes to its nearest bones (visibility ignored).
    Eigen::MatrixXd clamped = w.cwiseMax(0.0).cwiseMin(1.0);
    for (Eigen::Index v = 0; v < nv_; ++v) {
      if (!(clamped.row(v).maxCoeff() > 0.0)) {
        for (int b : nearest_bones(v, false, order).bones) {
          clamped(v, b) = 1.0;
        }
      }
    }
    result.weights = sparsify_weights(clamped, nb_, options_.sparsify);
    result.influenced_vertices.assign(static_cast<std::size_t>(nb_), 0);
    for (const VertexInfluences& vi : result.weights.vertices) {
      for (int k = 0; k < kMaxInfluences; ++k) {
        if (vi.weight[k] != 0.0) {
          ++result.influenced_vertices[static_cast<std::size_t>(vi.index[k])];
        }
      }
    }
    return result;
  }

private:
  std::string mesh_label() const {
    return mesh_.name.empty() ? std::string("mesh") : "mesh '" + mesh_.name + "'";
  }

  // Everything in units of the bounding-box diagonal about its centre: thresholds and the
  // visibility epsilon then mean the same for a mesh in metres, in millimetres or scaled.
  void normalise(const Armature& armature) {
    const Eigen::Vector3d lo = mesh_.vertices.colwise().minCoeff().transpose();
    const Eigen::Vector3d hi = mesh_.vertices.colwise().maxCoeff().transpose();
    const double diagonal = (hi - lo).norm();
    if (!(diagonal > 0.0) || !std::isfinite(diagonal)) {
      throw InputError(mesh_label() + ": bone heat: all " + std::to_string(nv_) +
                       " vertices coincide (bounding-box diagonal " + num(diagonal) + ")");
    }
    const Eigen::Vector3d centre = 0.5 * (lo + hi);
    points_ = (mesh_.vertices.rowwise() - centre.transpose()) / diagonal;
    heads_.resize(static_cast<std::size_t>(nb_));
    tails_.resize(static_cast<std::size_t>(nb_));
    for (int b = 0; b < nb_; ++b) {
      const Bone& bone = armature.bones[static_cast<std::size_t>(b)];
      heads_[static_cast<std::size_t>(b)] = (bone.head - centre) / diagonal;
      tails_[static_cast<std::size_t>(b)] = (bone.tail - centre) / diagonal;
    }
  }

  Eigen::Vector3d point(Eigen::Index v) const { return points_.row(v).transpose(); }

  // Degenerate triangles (no area to speak of) would give infinite cotangents; they are left
  // out of the Laplacian, the areas and the tree. Components are those of the rest.
  void classify_faces() {
    mesh::LaplacianOptions lo;
    lo.degenerate_ratio = 1e-10;
    lo.vertex_area = options_.vertex_area;
    laplacian_ = mesh::cotangent_laplacian(points_, mesh_.faces, lo);
    DisjointSets sets(static_cast<int>(nv_));
    std::vector<char> used(static_cast<std::size_t>(nv_), 0);
    for (Eigen::Index f = 0; f < mesh_.num_faces(); ++f) {
      if (!laplacian_.is_used_face[static_cast<std::size_t>(f)]) {
        continue;
      }
      const int i = mesh_.faces(f, 0), j = mesh_.faces(f, 1), k = mesh_.faces(f, 2);
      used[static_cast<std::size_t>(i)] = used[static_cast<std::size_t>(j)] =
          used[static_cast<std::size_t>(k)] = 1;
      sets.unite(i, j);
      sets.unite(i, k);
    }
    component_.assign(static_cast<std::size_t>(nv_), -1);
    std::vector<int> label(static_cast<std::size_t>(nv_), -1);
    num_components_ = 0;
    for (Eigen::Index v = 0; v < nv_; ++v) {
      if (!used[static_cast<std::size_t>(v)]) {
        continue;
      }
      const int r = sets.find(static_cast<int>(v));
      if (label[static_cast<std::size_t>(r)] < 0) {
        label[static_cast<std::size_t>(r)] = num_components_++;
      }
      component_[static_cast<std::size_t>(v)] = label[static_cast<std::size_t>(r)];
    }
  }

  void build_tree() {
    std::vector<Eigen::Index> good;
    for (Eigen::Index f = 0; f < mesh_.num_faces(); ++f) {
      if (laplacian_.is_used_face[static_cast<std::size_t>(f)]) {
        good.push_back(f);
      }
    }
    Eigen::MatrixX3i faces(static_cast<Eigen::Index>(good.size()), 3);
    for (std::size_t k = 0; k < good.size(); ++k) {
      faces.row(static_cast<Eigen::Index>(k)) = mesh_.faces.row(good[k]);
    }
    try {
      tree_ = std::make_unique<mesh::TriangleTree>(points_, faces);
    } catch (const InputError&) {
      tree_.reset(); // no face with an interior: nothing can block a segment
    }
  }

  // Whether the segment from vertex v to point q (on a bone) crosses no triangle of the
  // mesh. The segment is shortened by epsilon at both ends (the start lies on the vertex's
  // own triangles, the end may lie on the surface), and the vertex's own triangles are
  // ignored in any case (a segment tangent to them would touch them).
  bool is_visible(Eigen::Index v, const Eigen::Vector3d& q) const {
    const Eigen::Vector3d p = point(v);
    const double length = (q - p).norm();
    const double eps = options_.visibility_epsilon;
    if (length <= 2.0 * eps || !tree_) {
      return true;
    }
    const Eigen::Vector3d u = (q - p) / length;
    return !tree_->is_segment_blocked(p + eps * u, q - eps * u, v);
  }

  // The bones nearest vertex v (among the visible ones when `check_visibility`), with the
  // bones within the tie tolerance of the nearest.
  Nearest nearest_bones(Eigen::Index v, bool check_visibility,
                        std::vector<std::pair<double, int>>& order) const {
    const Eigen::Vector3d p = point(v);
    order.clear();
    for (int b = 0; b < nb_; ++b) {
      const Eigen::Vector3d q = closest_on_segment(p, heads_[static_cast<std::size_t>(b)],
                                                   tails_[static_cast<std::size_t>(b)]);
      order.emplace_back(std::max((q - p).norm(), options_.min_distance), b);
    }
    std::sort(order.begin(), order.end());
    Nearest n;
    std::size_t first = 0;
    if (check_visibility) {
      while (first < order.size() && !is_visible(v, closest(p, order[first].second))) {
        ++first;
      }
      if (first == order.size()) {
        return n;
      }
    }
    n.distance = order[first].first;
    n.bones.push_back(order[first].second);
    const double limit = n.distance * (1.0 + options_.tie_tolerance);
    for (std::size_t i = first + 1; i < order.size() && order[i].first <= limit; ++i) {
      if (!check_visibility || is_visible(v, closest(p, order[i].second))) {
        n.bones.push_back(order[i].second);
      }
    }
    std::sort(n.bones.begin(), n.bones.end());
    return n;
  }

  Eigen::Vector3d closest(const Eigen::Vector3d& p, int b) const {
    return closest_on_segment(p, heads_[static_cast<std::size_t>(b)],
                              tails_[static_cast<std::size_t>(b)]);
  }

  const mesh::SurfaceMesh& mesh_;
  const BoneHeatOptions& options_;
  Eigen::Index nv_;
  int nb_;
  Eigen::MatrixX3d points_;
  std::vector<Eigen::Vector3d> heads_, tails_;
  mesh::CotangentLaplacian laplacian_; // triplets, lumped areas, the faces used
  std::vector<int> component_;
  int num_components_ = 0;
  std::unique_ptr<mesh::TriangleTree> tree_;
};

} // namespace

BoneHeatResult bone_heat_weights(const mesh::SurfaceMesh& mesh, const Armature& armature,
                                 const BoneHeatOptions& options) {
  const std::string label = mesh.name.empty() ? std::string("mesh") : "mesh '" + mesh.name + "'";
  if (armature.bones.empty()) {
    throw InputError(label + ": bone heat: the armature has no bones");
  }
  for (const Bone& b : armature.bones) {
    if (!b.head.allFinite() || !b.tail.allFinite()) {
      throw InputError(label + ": bone heat: bone '" + b.name + "' has a non-finite head or tail");
    }
  }
  check_options(options);
  mesh::require_well_formed(mesh);
  if (mesh.num_faces() == 0) {
    throw InputError(label + ": bone heat: the mesh has no faces (" +
                     std::to_string(mesh.num_vertices()) + " vertices)");
  }
  HeatProblem problem(mesh, armature, options);
  return problem.solve();
}

} // namespace artimate::rig
