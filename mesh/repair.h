#pragma once
/// \file
/// \brief Surface repair and isotropic remeshing with CGAL's Polygon Mesh Processing:
/// orientation fixed outward, holes filled and faired, degenerate faces and
/// self-intersections removed, remeshing to a target edge length, and a final check.
///
/// Both functions take any well-formed mesh (a triangle soup included: exactly coincident
/// vertices are merged, faces are re-oriented consistently, non-manifold vertices split)
/// and return a new mesh; the input is never modified.
/// \cite Botsch & Kobbelt 2004 (isotropic remeshing); Liepa 2003 (hole filling and fairing)

#include "mesh/check.h"
#include "mesh/measures.h"
#include "mesh/surface_mesh.h"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace artimate::mesh {

struct RepairOptions {
  bool fill_holes = true;        ///< close boundary loops (triangulate, refine, fair)
  bool fair_holes = true;        ///< fair the filled patches (smooth, tangent-continuous)
  std::optional<Eigen::Index> max_hole_edges; ///< leave larger holes open; unset fills all
  bool remove_degenerate_faces = true;        ///< collapse zero-area faces first
  bool remove_self_intersections = true;      ///< CGAL's local remove-and-refill repair
  bool orient_outward = true;                 ///< make every shell bound its volume outward
  bool require_valid = true; ///< throw TopologyError unless the result passes check_mesh()
  CheckOptions check;        ///< options of the final check
};

/// \brief What repair_mesh() did.
struct RepairReport {
  Eigen::Index num_merged_vertices = 0;     ///< exactly coincident vertices merged
  Eigen::Index num_removed_faces = 0;       ///< duplicate or degenerate faces dropped
  bool was_orientable = true;               ///< the soup could be oriented consistently
  Eigen::Index num_holes = 0;               ///< boundary loops found
  Eigen::Index num_holes_filled = 0;
  Eigen::Index num_hole_faces_added = 0;
  bool all_fairings_succeeded = true;       ///< false if a patch was left unfaired
  Eigen::Index num_self_intersecting_pairs_before = 0;
  bool self_intersections_removed = false;  ///< there were some and none are left
  bool was_reoriented = false;              ///< some or all faces were flipped to face outward
  MeshCheck check;                          ///< check_mesh() of the result
};

struct RepairResult {
  SurfaceMesh mesh; ///< repaired copy (name and landmarks kept), metres
  RepairReport report;
};

/// \brief Repairs a surface into a closed, manifold, outward-oriented, self-intersection-
/// free one, as far as CGAL can.
/// \throws InputError if the mesh is not well formed, has no faces, or the options are
/// invalid; TopologyError "<name>: cannot be closed: <failed checks>" when
/// options.require_valid and the result fails the final check (nothing is returned)
RepairResult repair_mesh(const SurfaceMesh& mesh, const RepairOptions& options = {});

struct RemeshOptions {
  int iterations = 5;          ///< split/collapse/flip/relax rounds
  int relaxation_steps = 1;    ///< tangential relaxation steps per round
  /// Keep creases: edges whose dihedral angle exceeds sharp_angle_deg are constrained (split
  /// and collapsed along the crease, never flipped or smoothed away).
  bool keep_sharp_edges = true;
  double sharp_angle_deg = 30.0; ///< crease angle, degrees, in (0, 180)
  bool require_valid = true; ///< throw TopologyError unless the result passes check_mesh()
  CheckOptions check;        ///< options of the final check
};

struct RemeshResult {
  SurfaceMesh mesh;            ///< remeshed copy (name and landmarks kept), metres
  EdgeLengthStats before;      ///< edge lengths of the input, metres
  EdgeLengthStats after;       ///< edge lengths of the result, metres
  MeshCheck check;             ///< check_mesh() of the result
};

/// \brief Isotropic remeshing (CGAL::Polygon_mesh_processing::isotropic_remeshing): edges
/// split above 4/3 and collapsed below 4/5 of the target, valences equalised by flips,
/// vertices relaxed tangentially and projected back onto the input surface.
/// \param mesh a manifold, consistently oriented surface (run repair_mesh() first)
/// \param target_edge_length metres, > 0 and ≥ 1e-4 × the bounding-box diagonal
/// \throws InputError for a malformed mesh, a non-manifold or inconsistently oriented one,
/// or bad options; TopologyError when options.require_valid and the result fails the check
RemeshResult remesh_isotropic(const SurfaceMesh& mesh, double target_edge_length,
                              const RemeshOptions& options = {});

} // namespace artimate::mesh
