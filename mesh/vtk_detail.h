#pragma once
/// \file
/// \brief Internal to mesh/ (not installed API): the names mesh/'s VTK-based sources use for
/// the public kernels of mesh/vtk_polydata.h.

#include "mesh/surface_mesh.h"
#include "mesh/vtk_polydata.h"

#include <string>

namespace artimate::mesh::detail {

/// VTK's global warning display is off while one exists (mesh/vtk_polydata.h).
using SilentVtk = QuietVtk;

/// \brief The mesh as PolyData: double points in the mesh's frame and unit, one triangle
/// cell per face, in order.
inline vtkSmartPointer<vtkPolyData> to_polydata(const SurfaceMesh& mesh) {
  return mesh::to_polydata(mesh.vertices, mesh.faces);
}

/// \brief The triangles of PolyData as a SurfaceMesh named `name` (polygons fanned into
/// triangles, points in order, double precision).
SurfaceMesh from_polydata(vtkPolyData* data, const std::string& name);

} // namespace artimate::mesh::detail
