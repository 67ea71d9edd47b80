#pragma once
/// \file
/// \brief The FEM reference of the tongue: a nearly incompressible hyperelastic body on the
/// audit's linear tetrahedra, with Dirichlet (glued) nodes, frictionless contact of its
/// boundary with posed rigid parts and an optional weak pull towards target positions.
///
/// Energy (joules, the mesh in metres):
///   E(x) = Σ_t V_t⁰ W(F_t) + U(x) + Σ_pull k/2 |x_i − target_i|² + contact penalty,
/// W the isochoric density of physics/material.h. With Formulation::nodal_incompressibility
/// (ArtiSynth's "nodal incompressibility", Lloyd, Stavness & Fels 2012) the volumetric energy
/// is carried by nodal volume ratios, U = Σ_n V_n⁰ κ/2 (J_n − 1)², J_n = Σ_{t∋n} V_t(x) /
/// Σ_{t∋n} V_t(X), which does not lock; Formulation::linear_tet puts κ/2 (J_t − 1)² on each
/// tet (the classical element, which locks: the baseline tests compare against).
/// Minimised by Newton's method: per-element Hessians projected to positive semidefinite, a
/// sparse Cholesky factorisation (CHOLMOD supernodal through Eigen's CholmodSupport when the
/// library was built with it, else Eigen's SimplicialLDLT) whose symbolic analysis is done
/// once per TongueFem, a backtracking line search on the energy, load steps when a step
/// fails. See docs/physics.md for every default and the contact rule.

#include "mesh/tet_mesh.h"
#include "mesh/triangle_tree.h"
#include "physics/material.h"

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace artimate::physics {

enum class Formulation {
  nodal_incompressibility, ///< volumetric energy on nodal volume ratios (locking-free)
  linear_tet,              ///< volumetric energy per tet (locks under near incompressibility)
};

/// "nodal_incompressibility", "linear_tet".
std::string to_string(Formulation formulation);
/// \throws InputError naming the text and the accepted names
Formulation parse_formulation(const std::string& text);

struct FemOptions {
  Formulation formulation = Formulation::nodal_incompressibility; ///< volumetric discretisation
};

/// \brief A posed rigid part: contact is one-sided by its signed distance (outside > 0). On
/// an open shell "inside" is the side its face normals point away from (mesh::SignedDistance).
struct Obstacle {
  std::string name;                              ///< for messages ("maxilla")
  const mesh::SignedDistance* surface = nullptr; ///< metres, same frame as the tongue; not owned
};

/// \brief What one frame prescribes.
struct FrameConstraints {
  /// Dirichlet nodes (glued coil patches, the attachment) and their positions, metres, one row
  /// per fixed node.
  std::vector<Eigen::Index> fixed_nodes;
  Eigen::MatrixX3d fixed_positions;
  /// Contact of the tet boundary (surface) nodes that are not fixed with these parts.
  std::vector<Obstacle> obstacles;
  double contact_tolerance_m = 0.05e-3; ///< m: no surface node more than this inside an obstacle
  /// m: a surface node already deeper than this inside an obstacle in `initial` is exempt from
  /// contact with that obstacle for this solve (listed in SolveResult::contact_exempt_nodes;
  /// a rest-pose intersection or the far side of an open shell); shallower ones are pushed out.
  double max_resolved_depth_m = 1.0e-3;
  /// Weak pull (the projection reference): energy k/2 Σ |x_i − target_i|², metres.
  std::vector<Eigen::Index> pull_nodes;
  Eigen::MatrixX3d pull_targets;
  double pull_stiffness_n_per_m = 0.0; ///< N/m per node; 0 = passive reference
  /// Single-coordinate Dirichlet conditions (rollers, symmetry planes): coordinate
  /// `roller_dofs[i] % 3` (0 x, 1 y, 2 z) of node `roller_dofs[i] / 3` is held at
  /// `roller_values_m[i]`, metres. A node in fixed_nodes must not also be listed here.
  std::vector<Eigen::Index> roller_dofs;
  std::vector<double> roller_values_m;
};

struct SolveOptions {
  int max_newton_iterations = 50; ///< per load step, over all contact rounds
  /// Relative residual: |free gradient| / max(|elastic forces over all nodes|, μ h̄² 1e-3),
  /// h̄ the mean edge length; converged below this (and contact within tolerance).
  double residual_tolerance = 1e-6;
  int max_load_steps = 8; ///< Dirichlet displacements split into 1, 2, 4, ... ≤ this steps
  /// N/m, contact penalty per node; 0 = automatic: κ h̄ (bulk modulus × mean edge length).
  double contact_stiffness_n_per_m = 0.0;
  int max_contact_rounds = 6; ///< the penalty is multiplied by 10 per round until within tolerance
  int threads = 0;            ///< assembly workers (core/parallel.h); 0 = one per hardware thread
};

struct SolveResult {
  Eigen::MatrixX3d positions;   ///< #V×3, metres (the last iterate when not converged)
  bool converged = false;
  std::string failure;          ///< why not, when not converged
  int newton_iterations = 0;    ///< over all load steps and contact rounds
  int load_steps = 0;           ///< steps of the last attempt (1 = all at once)
  int contact_rounds = 0;       ///< penalty increases needed (0 = initial penalty sufficed)
  double residual_norm = 0.0;   ///< relative, as SolveOptions::residual_tolerance
  double elastic_energy_j = 0.0; ///< elastic energy only (no pull, no contact terms), J
  /// m, deepest non-fixed surface node inside any obstacle, exempt pairs left out (0 if none)
  double max_penetration_m = 0.0;
  double max_penetration_all_m = 0.0; ///< m, over every surface node (fixed and exempt too)
  std::vector<Eigen::Index> contact_exempt_nodes; ///< sorted, see max_resolved_depth_m
  double contact_stiffness_n_per_m = 0.0; ///< N/m, the penalty of the last round
  Eigen::VectorXd tet_j;        ///< #T, J = det F per tet
  Eigen::VectorXd node_j;       ///< #V, nodal volume ratio J_n
  Eigen::VectorXd von_mises_pa; ///< #T, von Mises of the Cauchy stress, Pa
};

/// \brief The FEM model of one rest tet mesh; solve() per frame with warm start.
///
/// Thread-compatible: const methods may run concurrently. solve() keeps the sparse Cholesky
/// symbolic analysis (which depends only on the mesh) in a mutable cache guarded by a mutex;
/// a solve() that finds the cache busy analyses its own copy.
class TongueFem {
public:
  /// \param rest metres; every tet positive (mesh::require_valid_tet_mesh) and every vertex in
  ///        a tet
  /// \throws InputError on a bad mesh or material
  TongueFem(const mesh::TetMesh& rest, const Material& material, const FemOptions& options = {});
  ~TongueFem();
  TongueFem(const TongueFem&) = delete;
  TongueFem& operator=(const TongueFem&) = delete;

  /// \brief Minimises the energy under `constraints`, starting from `initial` (#V×3, metres:
  /// the previous frame's solution, or the rest or skinned pose). Non-convergence is a result
  /// (converged = false, failure set), never an exception.
  /// \throws InputError if sizes differ, an index is out of range or repeated, a value is not
  ///         finite, an obstacle has no surface, or `initial` inverts a tet
  SolveResult solve(const FrameConstraints& constraints, const Eigen::MatrixX3d& initial,
                    const SolveOptions& options = {}) const;

  /// \brief Elastic energy (isochoric + volumetric), J, of `positions` (#V×3, metres) as a
  /// displacement of the rest tets; +∞ if a tet is inverted (J_t ≤ 0).
  /// \throws InputError if positions has the wrong size
  double elastic_energy(const Eigen::MatrixX3d& positions) const;
  /// \brief ∂E/∂x, 3·#V (node i's coordinates at 3i, 3i+1, 3i+2), N; NaN-free only when no
  /// tet is inverted.
  Eigen::VectorXd elastic_gradient(const Eigen::MatrixX3d& positions) const;
  /// \brief ∂²E/∂x², 3·#V square, full (both triangles); `projected` = the positive
  /// semidefinite approximation the solver uses instead of the exact Hessian.
  Eigen::SparseMatrix<double> elastic_hessian(const Eigen::MatrixX3d& positions,
                                              bool projected = false) const;
  /// \brief J = det F per tet, #T.
  Eigen::VectorXd tet_jacobians(const Eigen::MatrixX3d& positions) const;
  /// \brief Nodal volume ratio J_n, #V.
  Eigen::VectorXd nodal_jacobians(const Eigen::MatrixX3d& positions) const;
  /// \brief Von Mises of the Cauchy stress per tet, Pa (NaN for an inverted tet).
  Eigen::VectorXd von_mises(const Eigen::MatrixX3d& positions) const;

  const mesh::TetMesh& rest() const { return rest_; }
  const Material& material() const { return material_; }
  const FemOptions& options() const { return options_; }
  double mean_edge_length() const { return mean_edge_; } ///< m, rest mesh

  struct Assembly; // internal (fem.cpp)
  struct Cache;    // internal (fem.cpp)

private:
  mesh::TetMesh rest_;
  Material material_;
  FemOptions options_;
  std::vector<Eigen::Matrix3d> dm_inv_;   // per tet, inverse of the rest edge matrix
  Eigen::VectorXd tet_volume0_;           // m³
  Eigen::VectorXd node_volume0_;          // m³, Σ_{t∋n} V_t / 4
  std::vector<Eigen::Index> node_tet_offsets_, node_tets_; // CSR: tets around each node
  std::vector<Eigen::Index> star_offsets_, star_nodes_;    // CSR: sorted nodes of those tets
  std::vector<Eigen::Index> col_offsets_, col_nodes_;      // CSR: coupled nodes i ≥ j per j
  Eigen::SparseMatrix<double> pattern_;   // 3#V square, lower triangle, zeros
  double mean_edge_ = 0.0;
  mutable std::mutex cache_mutex_;
  mutable std::unique_ptr<Cache> cache_;

  friend struct Assembly;
};

/// \brief Surface nodes (rows < num_surface_vertices) within radius_m of `anchor` (metres) in
/// the rest pose, ascending; empty if none.
/// \throws InputError if the anchor or radius is not finite or radius < 0
std::vector<Eigen::Index> surface_patch(const mesh::TetMesh& rest, const Eigen::Vector3d& anchor,
                                        double radius_m);

} // namespace artimate::physics
