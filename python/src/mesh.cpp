// Surface meshes (mesh::SurfaceMesh as `artimate.Mesh`, arrays as views into it), mesh file
// I/O and the MRI import job.
#include "common.h"

#include "core/units.h"
#include "mesh/io.h"
#include "pipeline/mri_import.h"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

namespace artimate::python {

namespace {

namespace fs = std::filesystem;

mesh::SurfaceMesh make_mesh(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& faces,
                            const std::string& name) {
  mesh::SurfaceMesh out;
  out.name = name;
  out.vertices = vertices;
  out.faces = faces;
  return out;
}

} // namespace

void bind_mesh(py::module_& m) {
  py::class_<mesh::Landmark>(m, "Landmark", "A named point on a mesh (e.g. a coil seed), metres.")
      .def_readonly("name", &mesh::Landmark::name)
      .def_readonly("position", &mesh::Landmark::position);

  py::class_<mesh::SurfaceMesh>(m, "Mesh", R"doc(
An indexed triangle surface: vertices (V, 3) float64 in metres, faces (F, 3) int32 vertex
indices, counter-clockwise seen from outside. The array attributes are views into the mesh
(no copies); assigning an array replaces them.)doc")
      .def(py::init(&make_mesh), py::arg("vertices"), py::arg("faces"), py::arg("name") = "",
           "vertices: (V, 3) metres; faces: (F, 3) vertex indices; name: the part name.")
      .def_readwrite("name", &mesh::SurfaceMesh::name, "Part name ('tongue', 'mandible', ...).")
      // Non-const getters: pybind11 then returns writeable views into the mesh.
      .def_property(
          "vertices", [](mesh::SurfaceMesh& s) -> Eigen::MatrixX3d& { return s.vertices; },
          [](mesh::SurfaceMesh& s, const Eigen::MatrixX3d& v) { s.vertices = v; },
          py::return_value_policy::reference_internal, "(V, 3) float64, metres (a view).")
      .def_property(
          "faces", [](mesh::SurfaceMesh& s) -> Eigen::MatrixX3i& { return s.faces; },
          [](mesh::SurfaceMesh& s, const Eigen::MatrixX3i& f) { s.faces = f; },
          py::return_value_policy::reference_internal, "(F, 3) int32 vertex indices (a view).")
      .def_readonly("landmarks", &mesh::SurfaceMesh::landmarks, "Named points (metres).")
      .def_property_readonly("num_vertices", &mesh::SurfaceMesh::num_vertices)
      .def_property_readonly("num_faces", &mesh::SurfaceMesh::num_faces)
      .def("__repr__", [](const mesh::SurfaceMesh& s) {
        return "<artimate.Mesh '" + s.name + "' " + std::to_string(s.num_vertices()) +
               " vertices, " + std::to_string(s.num_faces()) + " faces>";
      });

  m.def(
      "read_mesh",
      [](const fs::path& path, std::optional<std::string> unit, std::optional<bool> weld) {
        mesh::ReadMeshOptions options;
        if (unit) {
          options.unit = parse_length_unit(*unit);
        }
        options.weld = weld;
        py::gil_scoped_release release;
        return mesh::read_mesh(path, options).mesh;
      },
      py::arg("path"), py::kw_only(), py::arg("unit") = py::none(), py::arg("weld") = py::none(),
      R"doc(
Reads a surface mesh (OBJ, PLY, STL, OFF, VTP, legacy VTK) in metres.

unit: the file's length unit ('m', 'cm', 'mm'); inferred from the bounding box when None.
weld: merge duplicate vertices (default: for STL only).)doc");

  m.def(
      "write_mesh",
      [](const mesh::SurfaceMesh& mesh, const fs::path& path, const std::string& unit,
         bool binary, std::optional<std::string> format) {
        mesh::WriteMeshOptions options;
        options.unit = parse_length_unit(unit);
        options.encoding = binary ? mesh::MeshEncoding::binary : mesh::MeshEncoding::ascii;
        if (format) {
          options.format = mesh::mesh_format_from_extension(fs::path("x." + *format));
        }
        py::gil_scoped_release release;
        mesh::write_mesh(mesh, path, options);
      },
      py::arg("mesh"), py::arg("path"), py::kw_only(), py::arg("unit") = "m",
      py::arg("binary") = true, py::arg("format") = py::none(),
      R"doc(
Writes a mesh atomically; the format comes from the extension unless given ('obj', 'off',
'ply', 'stl', 'vtp', 'vtk'). unit: the unit of the written coordinates; binary: PLY, STL,
VTP and VTK encoding (OBJ and OFF are text).)doc");

  m.def(
      "mri_import",
      [](const fs::path& input, std::optional<fs::path> out, std::vector<int> labels,
         std::optional<double> threshold, std::optional<double> edge_length_mm,
         std::optional<std::string> surface_unit, bool hausdorff, py::object progress) {
        pipeline::MriImportOptions options;
        options.labels = std::move(labels);
        options.threshold = threshold;
        if (edge_length_mm) {
          options.edge_length_m = mm_to_m(*edge_length_mm);
        }
        if (surface_unit) {
          options.surface_unit = parse_length_unit(*surface_unit);
        }
        options.compute_hausdorff = hausdorff;
        PythonProgress p(progress);
        options.progress = p.callback();
        pipeline::MriImportResult result = p.run([&] {
          pipeline::MriImportResult r = pipeline::mri_import(input, options);
          if (out) {
            pipeline::write_parts(r, *out);
          }
          return r;
        });
        py::list parts;
        for (auto& part : result.parts) {
          parts.append(py::cast(std::move(part.mesh)));
        }
        py::dict report = to_python(result.report);
        report["warnings"] = result.warnings;
        if (out) {
          py::list files;
          for (const auto& f : pipeline::part_output_paths(*out, result)) {
            files.append(f.string());
          }
          report["files"] = files;
        }
        return py::make_tuple(parts, report);
      },
      py::arg("input"), py::arg("out") = py::none(), py::kw_only(),
      py::arg("labels") = std::vector<int>{}, py::arg("threshold") = py::none(),
      py::arg("edge_length_mm") = py::none(), py::arg("surface_unit") = py::none(),
      py::arg("hausdorff") = true, py::arg("progress") = py::none(),
      R"doc(
Clean static models from an MRI volume (NIfTI, MetaImage, DICOM folder) or an MRI-derived
surface: closed, manifold, outward-oriented, in metres, in the file's world frame.

labels: label values of a label map (one part each); threshold: an intensity iso-value
(volumes need one of the two). edge_length_mm: isotropic remeshing target. surface_unit:
the unit of a surface input (inferred when None). out: also write the parts (one file, or
<stem>_label<N><ext> beside it for several). progress: callable(stage, fraction).
Returns (meshes, report): a list of Mesh and the report as a dict (with 'warnings', and
'files' when out is given).)doc");
}

} // namespace artimate::python
