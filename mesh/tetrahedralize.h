#pragma once
/// \file
/// \brief Quality tetrahedralisation of a closed surface with TetGen 1.5, boundary preserved.
///
/// TetGen (Si 2015, "TetGen, a Delaunay-based quality tetrahedral mesh generator", ACM TOMS
/// 41(2)) is called through its library interface, built with -DTETLIBRARY so that its
/// errors throw instead of calling exit(); they are turned into core/error.h exceptions.

#include "mesh/surface_mesh.h"
#include "mesh/tet_mesh.h"

#include <string>

namespace artimate::mesh {

struct TetrahedralizeOptions {
  /// Quality refinement (TetGen `q`): add Steiner points until every tet's radius–edge
  /// ratio is at most max_radius_edge_ratio. Off: a constrained Delaunay mesh of the
  /// surface vertices only (no interior vertices unless TetGen needs them).
  bool quality = true;
  double max_radius_edge_ratio = 2.0; ///< TetGen `q<ratio>`; > 1 (TetGen's own bound is ~1.1)
  double min_dihedral_angle = 0.0;    ///< degrees, TetGen `q<ratio>/<angle>`; 0 = TetGen default; [0, 70)
  /// Largest tet volume, m³ (TetGen `a<maxvol>`); 0 = no limit. Tets touching the boundary
  /// may exceed it (no Steiner points on the boundary, `Y`). For a ~50,000-tet tongue of
  /// ~40 cm³ use ~1e-9.
  double max_volume = 0.0;
  /// Cap on the added Steiner points (TetGen `S<n>`); -1 = no cap.
  long max_steiner_points = -1;
  /// Check for self-intersections first (CGAL, as TetGen's `d` detects them) and report the
  /// offending faces; turn off only for a surface already checked.
  bool check_self_intersections = true;
};

/// \brief Tetrahedralises the volume enclosed by a closed, outward-oriented, manifold surface
/// without self-intersections, preserving its boundary (TetGen `pYQ`, plus `q`, `a`, `S`).
///
/// The result's first #V rows are `surface.vertices` unchanged, its boundary faces are
/// `surface.faces` and every tet is positively oriented. Coordinates are normalised (centred,
/// unit bounding-box diagonal) before TetGen runs so its tolerances do not depend on the unit;
/// Steiner points are mapped back. Several shells are allowed: disjoint solids, and
/// cavities (inner shells with inverted faces), which get a TetGen hole point so they stay
/// empty. Unreferenced surface vertices are kept as rows but may belong to no tet.
/// \param surface #V×3 vertices (metres, model frame), #F×3 faces CCW from outside
/// \throws InputError if the surface is not well formed (mesh::require_well_formed) or an
///         option is out of range
/// \throws TopologyError "<name>: ..." if the surface is not closed, manifold and outward
///         oriented, or self-intersects (the message lists the first intersecting face pairs
///         "faces 12 and 345, ...")
/// \throws SolverError if TetGen fails (its error code and meaning in the message) or its
///         output does not preserve the surface
TetMesh tetrahedralize(const SurfaceMesh& surface, const TetrahedralizeOptions& options = {});

/// \brief The TetGen switch string tetrahedralize() uses for `options` on coordinates scaled
/// by `scale` (volume bound × scale³), e.g. "pYQq2/0a0.001". For reports and the CLI tests
/// that rerun the `tetgen` program on the same input.
/// \throws InputError if an option is out of range
std::string tetgen_switches(const TetrahedralizeOptions& options, double scale = 1.0);

} // namespace artimate::mesh
