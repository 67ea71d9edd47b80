#include "mesh/vtk_detail.h"

#include <vtkCellArray.h>
#include <vtkNew.h>
#include <vtkObject.h>
#include <vtkPoints.h>

namespace artimate::mesh::detail {

namespace {

std::mutex& vtk_display_mutex() {
  static std::mutex m;
  return m;
}

} // namespace

SilentVtk::SilentVtk()
    : lock_(vtk_display_mutex()), previous_(vtkObject::GetGlobalWarningDisplay()) {
  vtkObject::GlobalWarningDisplayOff();
}

SilentVtk::~SilentVtk() { vtkObject::SetGlobalWarningDisplay(previous_); }

vtkSmartPointer<vtkPolyData> to_polydata(const SurfaceMesh& mesh) {
  auto data = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(mesh.num_vertices());
  for (Eigen::Index v = 0; v < mesh.num_vertices(); ++v) {
    points->SetPoint(v, mesh.vertices(v, 0), mesh.vertices(v, 1), mesh.vertices(v, 2));
  }
  vtkNew<vtkCellArray> polys;
  polys->AllocateExact(mesh.num_faces(), 3 * mesh.num_faces());
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    const vtkIdType ids[3] = {mesh.faces(f, 0), mesh.faces(f, 1), mesh.faces(f, 2)};
    polys->InsertNextCell(3, ids);
  }
  data->SetPoints(points);
  data->SetPolys(polys);
  return data;
}

} // namespace artimate::mesh::detail
