#pragma once
/// \file
/// \brief Measures of a tetrahedral mesh: signed tet volumes, total volume, per-tet volume
/// ratio J against a rest configuration, the boundary triangles, and quality statistics
/// (dihedral angles, radius–edge ratio) of the kind TetGen's `q` bounds.

#include "mesh/tet_mesh.h"

#include <Eigen/Core>

namespace artimate::mesh {

/// \brief Signed volume of the tetrahedron (a, b, c, d), m³: (b − a)·((c − a)×(d − a)) / 6,
/// positive when (a, b, c, d) is positively oriented. Points in metres, any common frame.
double tet_signed_volume(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                         const Eigen::Vector3d& c, const Eigen::Vector3d& d);

/// \brief Throws unless every tet index lies in [0, #V), every coordinate is finite,
/// num_surface_vertices is in [0, #V], boundary faces index surface vertices, and every tet
/// has a positive volume.
/// \throws InputError naming the mesh, the tet (or vertex, face) and the value found
void require_valid_tet_mesh(const TetMesh& mesh);

/// \brief Signed volume of every tet, #T, m³, for `vertices` (#V×3, metres) — the rest
/// positions or any posed positions with the same tets.
/// \throws InputError if an index is out of range (naming the tet); non-finite positions give
///         non-finite volumes (not checked: this is the per-frame hot path)
Eigen::VectorXd tet_volumes(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX4i& tets);

/// \brief Signed volume of every tet of `mesh`, #T, m³.
Eigen::VectorXd tet_volumes(const TetMesh& mesh);

/// \brief Sum of the signed tet volumes, m³ (equals the boundary's divergence volume up to
/// rounding, whatever the positions of interior vertices).
double total_volume(const TetMesh& mesh);

/// \brief Per-tet volume ratio J_t = V_t(posed) / V_t(rest) (the mean Jacobian determinant of
/// the piecewise-linear deformation over tet t); J ≤ 0 means the tet is inverted.
/// \param rest_volumes #T rest volumes, m³, all > 0 (tet_volumes() of the rest mesh)
/// \param posed #V×3 posed positions, metres
/// \throws InputError if sizes differ or an index is out of range
Eigen::VectorXd volume_ratios(const Eigen::VectorXd& rest_volumes, const Eigen::MatrixX3d& posed,
                              const Eigen::MatrixX4i& tets);

/// \brief Triangles used by exactly one tet, oriented outward (counter-clockwise from outside
/// for positively oriented tets), sorted by their sorted vertex triple.
/// \throws TopologyError if a triangle is shared by more than two tets
Eigen::MatrixX3i tet_boundary_faces(const Eigen::MatrixX4i& tets);

/// \brief Size and quality of a tet mesh.
struct TetMeshStats {
  Eigen::Index num_vertices = 0;
  Eigen::Index num_interior_vertices = 0; ///< #V − num_surface_vertices
  Eigen::Index num_tets = 0;
  double volume_m3 = 0.0;          ///< Σ signed tet volumes
  double min_tet_volume_m3 = 0.0;
  double max_tet_volume_m3 = 0.0;
  double min_dihedral_deg = 0.0;   ///< smallest dihedral angle over all tets, degrees
  double max_dihedral_deg = 0.0;   ///< largest, degrees
  double max_radius_edge_ratio = 0.0; ///< circumradius / shortest edge, worst tet (≥ 0.612)
  double mean_radius_edge_ratio = 0.0;
};

/// \brief Counts, volume and quality of `mesh`.
/// \throws InputError as require_valid_tet_mesh()
TetMeshStats tet_mesh_stats(const TetMesh& mesh);

} // namespace artimate::mesh
