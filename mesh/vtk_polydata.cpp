#include "mesh/vtk_polydata.h"

#include "core/error.h"
#include "mesh/vtk_detail.h"

#include <vtkIdTypeArray.h>
#include <vtkNew.h>
#include <vtkObject.h>
#include <vtkTypeInt32Array.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <mutex>
#include <vector>

namespace artimate::mesh {

namespace {

std::mutex quiet_mutex;
int quiet_depth = 0;
int quiet_previous = 0;

constexpr double kFloatMax = static_cast<double>(std::numeric_limits<float>::max());

std::string prefix(const PolyDataOptions& o) { return o.what.empty() ? std::string() : o.what + ": "; }

// VTK's XML writers store a cell array's offsets and connectivity with the arrays' own type,
// so 32-bit storage is what makes a file's ids Int32.
template <int N, typename IdArray>
vtkSmartPointer<vtkCellArray> cells_as(const Eigen::Matrix<int, Eigen::Dynamic, N>& cells,
                                       Eigen::Index num_vertices, const PolyDataOptions& o) {
  vtkNew<IdArray> offsets;
  vtkNew<IdArray> connectivity;
  offsets->SetNumberOfValues(cells.rows() + 1);
  connectivity->SetNumberOfValues(cells.rows() * N);
  offsets->SetValue(0, 0);
  for (Eigen::Index c = 0; c < cells.rows(); ++c) {
    for (int k = 0; k < N; ++k) {
      const int v = cells(c, k);
      if (v < 0 || v >= num_vertices) {
        throw InputError(prefix(o) + (N == 3 ? "face " : "tetrahedron ") + std::to_string(c) +
                         " refers to vertex " + std::to_string(v) + ", but there are " +
                         std::to_string(num_vertices) + " vertices");
      }
      connectivity->SetValue(c * N + k, v);
    }
    offsets->SetValue(c + 1, (c + 1) * N);
  }
  auto array = vtkSmartPointer<vtkCellArray>::New();
  array->SetData(offsets, connectivity);
  return array;
}

template <int N>
vtkSmartPointer<vtkCellArray> cells_of(const Eigen::Matrix<int, Eigen::Dynamic, N>& cells,
                                       Eigen::Index num_vertices, const PolyDataOptions& o) {
  const bool fits = static_cast<std::int64_t>(cells.rows()) * N <= std::numeric_limits<std::int32_t>::max();
  if (o.int32_ids && fits) {
    return cells_as<N, vtkTypeInt32Array>(cells, num_vertices, o);
  }
  return cells_as<N, vtkIdTypeArray>(cells, num_vertices, o);
}

} // namespace

QuietVtk::QuietVtk() {
  const std::lock_guard<std::mutex> lock(quiet_mutex);
  if (quiet_depth++ == 0) {
    quiet_previous = vtkObject::GetGlobalWarningDisplay();
    vtkObject::GlobalWarningDisplayOff();
  }
}

QuietVtk::~QuietVtk() {
  const std::lock_guard<std::mutex> lock(quiet_mutex);
  if (--quiet_depth == 0) {
    vtkObject::SetGlobalWarningDisplay(quiet_previous);
  }
}

vtkSmartPointer<vtkPoints> to_vtk_points(const Eigen::MatrixX3d& vertices, const PolyDataOptions& o) {
  if (!std::isfinite(o.scale) || o.scale <= 0.0) {
    throw InputError(prefix(o) + "position scale must be finite and > 0, got " + std::to_string(o.scale));
  }
  auto points = vtkSmartPointer<vtkPoints>::New();
  if (o.float32) {
    points->SetDataTypeToFloat();
  } else {
    points->SetDataTypeToDouble();
  }
  points->SetNumberOfPoints(vertices.rows());
  for (Eigen::Index i = 0; i < vertices.rows(); ++i) {
    const Eigen::Vector3d p = vertices.row(i).transpose() * o.scale;
    if (!p.allFinite()) {
      throw InputError(prefix(o) + "vertex " + std::to_string(i) + " is not finite");
    }
    if (o.float32 && p.cwiseAbs().maxCoeff() > kFloatMax) {
      throw InputError(prefix(o) + "vertex " + std::to_string(i) + " is beyond the range of Float32");
    }
    points->SetPoint(i, p.data());
  }
  return points;
}

vtkSmartPointer<vtkCellArray> to_vtk_cells(const Eigen::MatrixX3i& cells, Eigen::Index num_vertices,
                                           const PolyDataOptions& options) {
  return cells_of<3>(cells, num_vertices, options);
}

vtkSmartPointer<vtkCellArray> to_vtk_cells(const Eigen::MatrixX4i& cells, Eigen::Index num_vertices,
                                           const PolyDataOptions& options) {
  return cells_of<4>(cells, num_vertices, options);
}

vtkSmartPointer<vtkPolyData> to_polydata(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces,
                                         const PolyDataOptions& options) {
  auto data = vtkSmartPointer<vtkPolyData>::New();
  data->SetPoints(to_vtk_points(vertices, options));
  data->SetPolys(to_vtk_cells(faces, vertices.rows(), options));
  return data;
}

namespace detail {

SurfaceMesh from_polydata(vtkPolyData* data, const std::string& name) {
  SurfaceMesh m;
  m.name = name;
  const vtkIdType nv = data->GetNumberOfPoints();
  m.vertices.resize(nv, 3);
  for (vtkIdType v = 0; v < nv; ++v) {
    double p[3];
    data->GetPoint(v, p);
    m.vertices.row(v) << p[0], p[1], p[2];
  }
  vtkCellArray* polys = data->GetPolys();
  std::vector<Eigen::Vector3i> faces;
  faces.reserve(static_cast<std::size_t>(polys ? polys->GetNumberOfCells() : 0));
  if (polys != nullptr) {
    vtkIdType n = 0;
    const vtkIdType* ids = nullptr;
    for (polys->InitTraversal(); polys->GetNextCell(n, ids);) {
      for (vtkIdType k = 0; k + 2 < n; ++k) {
        faces.emplace_back(int(ids[0]), int(ids[k + 1]), int(ids[k + 2]));
      }
    }
  }
  m.faces.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f) {
    m.faces.row(static_cast<Eigen::Index>(f)) = faces[f].transpose();
  }
  return m;
}

} // namespace detail

} // namespace artimate::mesh
