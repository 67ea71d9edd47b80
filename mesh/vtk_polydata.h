#pragma once
/// \file
/// \brief The one conversion from Artimate's plain (V, F) arrays to VTK, and the one switch
/// that keeps VTK quiet: used by the mesh readers and writers (mesh/), the MRI pipeline, the
/// `.vtp`/`.vtu` writers and the renderer (viz/).

#include <Eigen/Core>

#include <vtkCellArray.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include <string>

namespace artimate::mesh {

/// \brief VTK prints errors and warnings to stderr through its global output window, and
/// library code must not print. While any QuietVtk exists (on any thread), VTK's global
/// warning display is off; the last one to go restores the previous setting. Failures are
/// then detected from VTK's return values and explained from the input.
class QuietVtk {
public:
  QuietVtk();
  ~QuietVtk();
  QuietVtk(const QuietVtk&) = delete;
  QuietVtk& operator=(const QuietVtk&) = delete;
};

struct PolyDataOptions {
  double scale = 1.0;     ///< positions are multiplied by this (1000: metres → millimetres); > 0
  bool float32 = false;   ///< Float32 points instead of Float64
  bool int32_ids = false; ///< Int32 connectivity and offsets (when they fit) instead of vtkIdType
  std::string what;       ///< names the data in messages (e.g. a file); may be empty
};

/// \brief The vertices (#V×3) as VTK points, times options.scale.
/// \throws InputError naming `what` and the vertex when one is not finite (or beyond Float32)
vtkSmartPointer<vtkPoints> to_vtk_points(const Eigen::MatrixX3d& vertices, const PolyDataOptions& options = {});

/// \brief Triangles (#F×3) or tetrahedra (#T×4) as a VTK cell array.
/// \throws InputError naming `what` and the cell when an index is out of [0, num_vertices)
vtkSmartPointer<vtkCellArray> to_vtk_cells(const Eigen::MatrixX3i& cells, Eigen::Index num_vertices,
                                           const PolyDataOptions& options = {});
vtkSmartPointer<vtkCellArray> to_vtk_cells(const Eigen::MatrixX4i& cells, Eigen::Index num_vertices,
                                           const PolyDataOptions& options = {});

/// \brief A triangle surface as vtkPolyData: one point per vertex, one triangle per face, in
/// order.
/// \throws InputError as to_vtk_points() and to_vtk_cells()
vtkSmartPointer<vtkPolyData> to_polydata(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces,
                                         const PolyDataOptions& options = {});

} // namespace artimate::mesh
