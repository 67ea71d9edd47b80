#pragma once
/// \file
/// \brief Internal to mesh/ (not installed API): what the VTK-based sources share —
/// silencing VTK's global output while it runs, and SurfaceMesh → vtkPolyData.
/// Used by mesh/io_vtk.cpp and mesh/mri_volume.cpp.

#include "mesh/surface_mesh.h"

#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include <mutex>

namespace artimate::mesh::detail {

/// VTK prints errors and warnings to stderr (through vtkLogger) and library code must not
/// print. Observers would catch the messages of a reader itself, but not those of the
/// objects it creates (XML elements, decompressors) nor vtkGenericWarningMacro's, so VTK's
/// global display switch is turned off for this object's lifetime and the previous setting
/// restored. The switch is process-wide, hence one mutex for all of mesh/. Failures are
/// detected from the pipeline's result and explained from the input's structure.
class SilentVtk {
public:
  SilentVtk();
  ~SilentVtk();
  SilentVtk(const SilentVtk&) = delete;
  SilentVtk& operator=(const SilentVtk&) = delete;

private:
  std::lock_guard<std::mutex> lock_;
  int previous_;
};

/// \brief The mesh as PolyData: double points in the mesh's frame and unit, one triangle
/// cell per face, in order.
vtkSmartPointer<vtkPolyData> to_polydata(const SurfaceMesh& mesh);

} // namespace artimate::mesh::detail
