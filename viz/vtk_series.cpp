#include "viz/vtk_series.h"

#include "core/error.h"
#include "core/file_io.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkFieldData.h>
#include <vtkIdTypeArray.h>
#include <vtkTypeInt32Array.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkObject.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include "mesh/vtk_polydata.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <mutex>
#include <sstream>

namespace artimate::viz {
namespace {

using mesh::QuietVtk;

std::string where(const std::filesystem::path& path) { return path.string() + ": "; }

constexpr double kFloatMax = static_cast<double>(std::numeric_limits<float>::max());

mesh::PolyDataOptions vtk_options(const std::filesystem::path& path, double scale, bool float32,
                                  bool int32_ids) {
  mesh::PolyDataOptions o;
  o.scale = scale;
  o.float32 = float32;
  o.int32_ids = int32_ids;
  o.what = path.string();
  return o;
}

void add_arrays(const std::filesystem::path& path, vtkDataSetAttributes* attributes,
                const std::vector<DataArray>& arrays, Eigen::Index count, const char* what,
                bool float32) {
  for (const DataArray& a : arrays) {
    if (a.name.empty()) {
      throw InputError(where(path) + "a " + std::string(what) + " array has no name");
    }
    if (a.components < 1) {
      throw InputError(where(path) + std::string(what) + " array '" + a.name +
                       "' has " + std::to_string(a.components) + " components; expected >= 1");
    }
    const auto expected = static_cast<std::size_t>(count) * static_cast<std::size_t>(a.components);
    if (a.values.size() != expected) {
      throw InputError(where(path) + std::string(what) + " array '" + a.name + "' has " +
                       std::to_string(a.values.size()) + " values; expected " +
                       std::to_string(expected) + " (" + std::to_string(count) + " × " +
                       std::to_string(a.components) + ")");
    }
    vtkSmartPointer<vtkDataArray> array;
    if (a.integer) {
      auto ints = vtkSmartPointer<vtkIntArray>::New();
      ints->SetNumberOfComponents(a.components);
      ints->SetNumberOfValues(static_cast<vtkIdType>(expected));
      for (std::size_t i = 0; i < expected; ++i) {
        const double v = a.values[i];
        if (!std::isfinite(v) || v != std::round(v) || std::abs(v) > 2147483647.0) {
          throw InputError(where(path) + std::string(what) + " array '" + a.name +
                           "' is integer but value " + std::to_string(i) + " is " +
                           std::to_string(v));
        }
        ints->SetValue(static_cast<vtkIdType>(i), static_cast<int>(v));
      }
      array = ints;
    } else if (float32) {
      auto floats = vtkSmartPointer<vtkFloatArray>::New();
      floats->SetNumberOfComponents(a.components);
      floats->SetNumberOfValues(static_cast<vtkIdType>(expected));
      for (std::size_t i = 0; i < expected; ++i) {
        if (!std::isfinite(a.values[i]) || std::abs(a.values[i]) > kFloatMax) {
          throw InputError(where(path) + std::string(what) + " array '" + a.name +
                           "' value " + std::to_string(i) + " is not a finite Float32");
        }
        floats->SetValue(static_cast<vtkIdType>(i), static_cast<float>(a.values[i]));
      }
      array = floats;
    } else {
      auto doubles = vtkSmartPointer<vtkDoubleArray>::New();
      doubles->SetNumberOfComponents(a.components);
      doubles->SetNumberOfValues(static_cast<vtkIdType>(expected));
      for (std::size_t i = 0; i < expected; ++i) {
        if (!std::isfinite(a.values[i])) {
          throw InputError(where(path) + std::string(what) + " array '" + a.name +
                           "' value " + std::to_string(i) + " is not finite");
        }
        doubles->SetValue(static_cast<vtkIdType>(i), a.values[i]);
      }
      array = doubles;
    }
    array->SetName(a.name.c_str());
    if (attributes->HasArray(a.name.c_str())) {
      throw InputError(where(path) + std::string(what) + " array name '" + a.name +
                       "' is used twice");
    }
    attributes->AddArray(array);
  }
}

void add_field_data(vtkDataObject* data, const VtkWriteOptions& options) {
  vtkNew<vtkStringArray> unit;
  unit->SetName("unit");
  unit->InsertNextValue(options.unit);
  data->GetFieldData()->AddArray(unit);
  if (options.write_time) {
    vtkNew<vtkDoubleArray> time;
    time->SetName("TimeValue");
    time->InsertNextValue(options.time_s);
    data->GetFieldData()->AddArray(time);
  }
}

template <typename Writer>
void write_with(const std::filesystem::path& path, vtkDataObject* data) {
  vtkNew<Writer> writer;
  writer->SetInputData(data);
  writer->WriteToOutputStringOn();
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff(); // raw bytes: exact, and no base64/zlib cost per frame
  writer->SetCompressorTypeToNone();
  if (writer->Write() != 1) {
    throw IoError(where(path) + "VTK's XML writer failed to write to memory");
  }
  write_file_atomic(path, writer->GetOutputString());
}

} // namespace

void write_vtp(const std::filesystem::path& path, const Eigen::MatrixX3d& vertices,
               const Eigen::MatrixX3i& faces, const std::vector<DataArray>& point_data,
               const std::vector<DataArray>& cell_data, const VtkWriteOptions& options) {
  QuietVtk quiet;
  const vtkSmartPointer<vtkPolyData> data = mesh::to_polydata(
      vertices, faces, vtk_options(path, options.scale, options.float32, options.int32_ids));
  add_arrays(path, data->GetPointData(), point_data, vertices.rows(), "point", options.float32);
  add_arrays(path, data->GetCellData(), cell_data, faces.rows(), "cell", options.float32);
  add_field_data(data, options);
  write_with<vtkXMLPolyDataWriter>(path, data);
}

void write_vtu(const std::filesystem::path& path, const Eigen::MatrixX3d& vertices,
               const Eigen::MatrixX4i& tets, const std::vector<DataArray>& point_data,
               const std::vector<DataArray>& cell_data, const VtkWriteOptions& options) {
  QuietVtk quiet;
  vtkNew<vtkUnstructuredGrid> data;
  const mesh::PolyDataOptions vo = vtk_options(path, options.scale, options.float32, options.int32_ids);
  data->SetPoints(mesh::to_vtk_points(vertices, vo));
  data->SetCells(VTK_TETRA, mesh::to_vtk_cells(tets, vertices.rows(), vo));
  add_arrays(path, data->GetPointData(), point_data, vertices.rows(), "point", options.float32);
  add_arrays(path, data->GetCellData(), cell_data, tets.rows(), "cell", options.float32);
  add_field_data(data, options);
  write_with<vtkXMLUnstructuredGridWriter>(path, data);
}

namespace {

std::string xml_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
    case '&': out += "&amp;"; break;
    case '<': out += "&lt;"; break;
    case '>': out += "&gt;"; break;
    case '"': out += "&quot;"; break;
    default: out += c;
    }
  }
  return out;
}

} // namespace

std::string pvd_text(const std::vector<PvdEntry>& entries) {
  std::ostringstream out;
  out.precision(17);
  out << "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
         "  <Collection>\n";
  for (const PvdEntry& e : entries) {
    if (!std::isfinite(e.time_s)) {
      throw InputError("pvd entry '" + e.file + "' has a time that is not finite");
    }
    if (e.file.empty()) {
      throw InputError("pvd entry at time " + std::to_string(e.time_s) + " names no file");
    }
    out << "    <DataSet timestep=\"" << e.time_s << "\" group=\"\" part=\"" << e.part << "\"";
    if (!e.name.empty()) {
      out << " name=\"" << xml_escape(e.name) << "\"";
    }
    out << " file=\"" << xml_escape(e.file) << "\"/>\n";
  }
  out << "  </Collection>\n</VTKFile>\n";
  return out.str();
}

void write_pvd(const std::filesystem::path& path, const std::vector<PvdEntry>& entries) {
  write_file_atomic(path, pvd_text(entries));
}

} // namespace artimate::viz
