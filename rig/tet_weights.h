#pragma once
/// \file
/// \brief Skin weights for the interior of a tetrahedralised part: harmonic extension of the
/// surface weights, so that the tet mesh deforms with the same skinning as its surface
/// (the volume audit, compare/audit.h, carries the tets this way).

#include "mesh/tet_mesh.h"
#include "rig/weights.h"

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace artimate::rig {

/// \brief The P1 finite-element stiffness matrix of the tet mesh (the "cotangent" Laplacian
/// in 3-D): #V×#V, symmetric positive semi-definite, L_ij = Σ_t V_t ∇φ_i·∇φ_j over the
/// tets t containing i and j; every row sums to 0 and L x = 0 at interior vertices for any
/// linear function x (linear precision).
/// \throws InputError as mesh::require_valid_tet_mesh()
Eigen::SparseMatrix<double> tet_laplacian(const mesh::TetMesh& tets);

/// \brief Harmonic extension: the columns of `surface_values` (#S × k, rows = the first #S =
/// num_surface_vertices vertices) extended to every vertex by solving L_II x_I = −L_IS x_S
/// (sparse LDLᵀ); rows [0, #S) of the result equal `surface_values` exactly.
/// \returns #V × k
/// \throws InputError if the row count is not num_surface_vertices, a value is not finite, an
///         interior vertex belongs to no tet, or the mesh is invalid
/// \throws SolverError if the factorisation fails (interior vertices cut off from the surface)
Eigen::MatrixXd harmonic_extension(const mesh::TetMesh& tets, const Eigen::MatrixXd& surface_values);

struct TetWeightsOptions {
  SparsifyOptions sparsify; ///< interior weights: clamp, prune (0.01), ≤ 4 influences, renormalise
};

/// \brief Skin weights of every tet-mesh vertex: the surface vertices keep `surface_weights`
/// unchanged (bit for bit), the interior vertices get the harmonic extension of the surface
/// weights (all influences, bones and jaw, at once), clamped, pruned, limited to 4
/// influences and renormalised (sparsify_weights()). By the maximum principle the harmonic
/// weights lie in [0, 1] and sum to 1 for meshes without obtuse dihedral angles; small
/// violations on other meshes are removed by the clamping.
/// \param tets the tetrahedralised part (mesh::tetrahedralize()), metres
/// \param surface_weights the part's surface weights, one per surface vertex
/// \throws InputError if the weights do not fit the surface (require_valid_weights(), naming
///         the part), the mesh is invalid or an option is out of range; nothing is modified
/// \throws SolverError as harmonic_extension()
SkinWeights tet_weights(const mesh::TetMesh& tets, const SkinWeights& surface_weights,
                        const TetWeightsOptions& options = {});

} // namespace artimate::rig
