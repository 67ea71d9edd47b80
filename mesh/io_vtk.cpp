// VTK PolyData through VTK itself: the XML reader and writer (.vtp) and the legacy writer
// (.vtk), so that files are exactly what ParaView reads and writes. Polygons are
// fan-triangulated and triangle strips unrolled; vertex and line cells are ignored with a
// warning. Legacy files are read by io_vtk_legacy.cpp instead: VTK 9.1's legacy reader
// crashes on simple malformed input (too few POINTS values).
//
// Known limitation (VTK 9.1, found by fuzzing under AddressSanitizer): the XML reader can
// crash on corrupted binary content (vtkXMLDataParser::ReadBlock on a damaged compression
// header). Truncated files and malformed XML are reported as FormatError.

#include "core/error.h"
#include "core/limits.h"
#include "core/text.h"
#include "mesh/io_formats.h"
#include "mesh/vtk_detail.h"

#include <vtkCellArray.h>
#include <vtkExecutive.h>
#include <vtkNew.h>
#include <vtkObject.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataWriter.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace artimate::mesh::detail {

namespace {

ParsedMesh from_polydata(vtkPolyData* data, const std::filesystem::path& file) {
  ParsedMesh parsed;
  parsed.encoding = MeshEncoding::binary;
  MeshBuilder builder;
  const vtkIdType nv = data->GetNumberOfPoints();
  for (vtkIdType v = 0; v < nv; ++v) {
    double p[3];
    data->GetPoint(v, p);
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
      throw FormatError(file, "point " + std::to_string(v) + " has a non-finite coordinate");
    }
    builder.add_vertex(p[0], p[1], p[2]);
  }
  auto check_ids = [&](vtkIdType n, const vtkIdType* ids, vtkIdType cell, const char* kind) {
    for (vtkIdType k = 0; k < n; ++k) {
      if (ids[k] < 0 || ids[k] >= nv) {
        throw FormatError(file, std::string(kind) + " " + std::to_string(cell) +
                                    " refers to point " + std::to_string(ids[k]) +
                                    ", expected 0.." + std::to_string(nv - 1));
      }
    }
  };
  vtkCellArray* polys = data->GetPolys();
  vtkCellArray* strips = data->GetStrips();
  // A malformed file can leave offsets that run past the connectivity array.
  if (!polys->IsValid() || !strips->IsValid()) {
    throw FormatError(file, "polygon or strip cell arrays are inconsistent (offsets do not "
                            "match the connectivity)");
  }
  std::vector<int> polygon;
  vtkIdType cell = 0;
  vtkIdType n = 0;
  const vtkIdType* ids = nullptr;
  for (polys->InitTraversal(); polys->GetNextCell(n, ids); ++cell) {
    if (n < 3) {
      throw FormatError(file, "polygon " + std::to_string(cell) + " has " + std::to_string(n) +
                                  " points, expected at least 3");
    }
    check_ids(n, ids, cell, "polygon");
    polygon.assign(ids, ids + n);
    if (builder.add_polygon(polygon)) {
      ++parsed.num_polygons_triangulated;
    }
  }
  cell = 0;
  for (strips->InitTraversal(); strips->GetNextCell(n, ids); ++cell) {
    check_ids(n, ids, cell, "triangle strip");
    for (vtkIdType k = 0; k + 2 < n; ++k) {
      // Every other triangle of a strip is flipped to keep one orientation.
      if (k % 2 == 0) {
        polygon = {static_cast<int>(ids[k]), static_cast<int>(ids[k + 1]),
                   static_cast<int>(ids[k + 2])};
      } else {
        polygon = {static_cast<int>(ids[k + 1]), static_cast<int>(ids[k]),
                   static_cast<int>(ids[k + 2])};
      }
      builder.add_polygon(polygon);
    }
  }
  const vtkIdType ignored = data->GetNumberOfVerts() + data->GetNumberOfLines();
  if (ignored > 0) {
    parsed.warnings.push_back("ignored " + std::to_string(ignored) + " vertex and line cells");
  }
  parsed.mesh = builder.build();
  return parsed;
}

} // namespace

ParsedMesh read_vtp(std::string_view bytes, const std::filesystem::path& file) {
  const std::string_view head = bytes.substr(0, 4096);
  const auto root = head.find("<VTKFile");
  if (root == std::string_view::npos) {
    throw FormatError(file, "not a VTK XML file (no <VTKFile> element near the start)");
  }
  const std::string_view tag = head.substr(root, head.find('>', root) - root);
  if (tag.find("type=\"PolyData\"") == std::string_view::npos) {
    throw FormatError(file, "VTK XML file is not PolyData (" + std::string(tag.substr(0, 80)) +
                                "...); expected type=\"PolyData\"");
  }
  // The pieces' declared counts against the memory limit before VTK allocates them (data
  // compressed with zlib can be far smaller than what it declares, so not the file's size).
  const std::string_view xml = bytes.substr(0, bytes.find("<AppendedData"));
  for (const char* attribute :
       {"NumberOfPoints", "NumberOfVerts", "NumberOfLines", "NumberOfStrips", "NumberOfPolys"}) {
    const std::string key = std::string(attribute) + "=\"";
    for (std::size_t at = xml.find(key); at != std::string_view::npos; at = xml.find(key, at)) {
      at += key.size();
      const auto n = parse_int(xml.substr(at, xml.find('"', at) - at));
      if (n && *n > 0) {
        // A point is 3 doubles in VTK and in the mesh; a cell at least an offset and 3 ids.
        require_allocation(file, attribute, static_cast<std::uint64_t>(*n),
                           std::strcmp(attribute, "NumberOfPoints") == 0 ? 48 : 32);
      }
    }
  }
  SilentVtk silent;
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->ReadFromInputStringOn();
  reader->SetInputString(std::string(bytes));
  const int ok = reader->GetExecutive()->Update();
  vtkPolyData* data = reader->GetOutput();
  if (ok != 1 || reader->GetErrorCode() != 0 || !data) {
    const bool closed = bytes.rfind("</VTKFile>") != std::string_view::npos;
    throw FormatError(file, std::string("VTK's XML PolyData reader failed: ") +
                                (closed ? "malformed XML or corrupt data arrays"
                                        : "the file is truncated (no closing </VTKFile>)"));
  }
  ParsedMesh parsed = from_polydata(data, file);
  parsed.encoding = head.find("format=\"ascii\"") != std::string_view::npos &&
                            head.find("format=\"appended\"") == std::string_view::npos &&
                            head.find("format=\"binary\"") == std::string_view::npos
                        ? MeshEncoding::ascii
                        : MeshEncoding::binary;
  return parsed;
}

std::string write_vtp(const SurfaceMesh& mesh, const WriteMeshOptions& options) {
  SilentVtk silent;
  const vtkSmartPointer<vtkPolyData> data = to_polydata(mesh);
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetInputData(data);
  writer->WriteToOutputStringOn();
  if (options.encoding == MeshEncoding::ascii) {
    writer->SetDataModeToAscii();
  } else {
    writer->SetDataModeToAppended();
    writer->EncodeAppendedDataOff(); // raw bytes: smaller, and exact
  }
  if (writer->Write() != 1) {
    throw IoError("VTK's XML PolyData writer failed to write to memory");
  }
  return writer->GetOutputString();
}

std::string write_vtk_legacy(const SurfaceMesh& mesh, const WriteMeshOptions& options) {
  SilentVtk silent;
  const vtkSmartPointer<vtkPolyData> data = to_polydata(mesh);
  vtkNew<vtkPolyDataWriter> writer;
  writer->SetInputData(data);
  writer->WriteToOutputStringOn();
  const std::string header = "Artimate mesh" +
                             (mesh.name.empty() ? std::string() : " " + printable_name(mesh.name)) +
                             ", unit " + to_string(options.unit);
  writer->SetHeader(header.c_str());
  if (options.encoding == MeshEncoding::ascii) {
    writer->SetFileTypeToASCII();
  } else {
    writer->SetFileTypeToBinary();
  }
  if (writer->Write() != 1) {
    throw IoError("VTK's legacy PolyData writer failed to write to memory");
  }
  return writer->GetOutputStdString();
}

} // namespace artimate::mesh::detail
