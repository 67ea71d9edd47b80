// viz/vtk_series: files read back by VTK's own XML readers and parser.
#include "viz/vtk_series.h"

#include "core/error.h"
#include "core/file_io.h"
#include "helpers.h"

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUtilities.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>

namespace {

using artimate::test::ScratchDir;
using artimate::viz::DataArray;

Eigen::MatrixX3d tet_vertices() {
  Eigen::MatrixX3d v(4, 3);
  v << 0, 0, 0, 0.01, 0, 0, 0, 0.02, 0, 0, 0, 0.03;
  return v;
}

Eigen::MatrixX3i tet_faces() {
  Eigen::MatrixX3i f(4, 3);
  f << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  return f;
}

TEST(VtkSeriesTest, vtp_reads_back_with_positions_in_chosen_unit_and_arrays) {
  ScratchDir dir;
  const auto path = dir.path() / "tongue_000001.vtp";
  artimate::viz::VtkWriteOptions options;
  options.scale = 1000.0;
  options.unit = "mm";
  options.time_s = 0.125;
  options.write_time = true;
  std::vector<DataArray> points{{"displacement_mm", 1, {0.0, 1.5, -2.25, 3.0}, false},
                                {"velocity", 3, std::vector<double>(12, 0.5), false}};
  std::vector<DataArray> cells{{"bone", 1, {0, 1, 2, 7}, true}};
  artimate::viz::write_vtp(path, tet_vertices(), tet_faces(), points, cells, options);

  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkPolyData* data = reader->GetOutput();
  ASSERT_EQ(data->GetNumberOfPoints(), 4);
  ASSERT_EQ(data->GetNumberOfPolys(), 4);
  double p[3];
  data->GetPoint(3, p);
  EXPECT_DOUBLE_EQ(p[2], 30.0); // 0.03 m in mm, exact in Float64
  vtkDataArray* disp = data->GetPointData()->GetArray("displacement_mm");
  ASSERT_NE(disp, nullptr);
  EXPECT_DOUBLE_EQ(disp->GetTuple1(2), -2.25);
  ASSERT_NE(data->GetPointData()->GetArray("velocity"), nullptr);
  EXPECT_EQ(data->GetPointData()->GetArray("velocity")->GetNumberOfComponents(), 3);
  vtkDataArray* bone = data->GetCellData()->GetArray("bone");
  ASSERT_NE(bone, nullptr);
  EXPECT_EQ(bone->GetDataType(), VTK_INT);
  EXPECT_EQ(bone->GetTuple1(3), 7.0);
  auto* unit = vtkStringArray::SafeDownCast(data->GetFieldData()->GetAbstractArray("unit"));
  ASSERT_NE(unit, nullptr);
  EXPECT_EQ(unit->GetValue(0), "mm");
  vtkDataArray* time = data->GetFieldData()->GetArray("TimeValue");
  ASSERT_NE(time, nullptr);
  EXPECT_DOUBLE_EQ(time->GetTuple1(0), 0.125);
  // Face orientation and order survive.
  vtkIdType n = 0;
  const vtkIdType* ids = nullptr;
  data->GetPolys()->InitTraversal();
  data->GetPolys()->GetNextCell(n, ids);
  ASSERT_EQ(n, 3);
  EXPECT_EQ(ids[0], 0);
  EXPECT_EQ(ids[1], 2);
  EXPECT_EQ(ids[2], 1);
}

// VtkWriteOptions::float32 / int32_ids: Float32 points and arrays, Int32 connectivity and
// offsets in the file, values equal to the doubles rounded to float, integer arrays kept.
TEST(VtkSeriesTest, float32_option_writes_single_precision_and_int32_ids) {
  ScratchDir dir;
  const auto path = dir.path() / "compact.vtp";
  artimate::viz::VtkWriteOptions options;
  options.scale = 1000.0;
  options.float32 = true;
  options.int32_ids = true;
  Eigen::MatrixX3d v = tet_vertices();
  v(1, 0) = 0.0123456789012; // 12.3456789012 mm: not a float
  std::vector<DataArray> points{{"displacement_mm", 1, {0.1, 1.5, -2.25, 1.0 / 3.0}, false}};
  std::vector<DataArray> cells{{"bone", 1, {0, 1, 2, 7}, true}};
  artimate::viz::write_vtp(path, v, tet_faces(), points, cells, options);

  const std::string text = artimate::read_file(path);
  EXPECT_NE(text.find("type=\"Float32\" Name=\"Points\""), std::string::npos);
  // The triangles' ids (VTK writes the empty Verts/Lines/Strips arrays with its own type).
  const std::size_t polys = text.find("<Polys>");
  ASSERT_NE(polys, std::string::npos);
  EXPECT_EQ(text.find("type=\"Int32\" Name=\"connectivity\"", polys),
            text.find("Name=\"connectivity\"", polys) - 13);
  EXPECT_EQ(text.find("type=\"Int32\" Name=\"offsets\"", polys),
            text.find("Name=\"offsets\"", polys) - 13);
  EXPECT_EQ(text.find("type=\"Float64\" Name=\"Points\""), std::string::npos);

  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkPolyData* data = reader->GetOutput();
  ASSERT_EQ(data->GetNumberOfPoints(), 4);
  ASSERT_EQ(data->GetNumberOfPolys(), 4);
  EXPECT_EQ(data->GetPoints()->GetDataType(), VTK_FLOAT);
  double p[3];
  data->GetPoint(1, p);
  EXPECT_EQ(p[0], static_cast<double>(static_cast<float>(12.3456789012)));
  EXPECT_NEAR(p[0], 12.3456789012, 1e-6);
  vtkDataArray* disp = data->GetPointData()->GetArray("displacement_mm");
  ASSERT_NE(disp, nullptr);
  EXPECT_EQ(disp->GetDataType(), VTK_FLOAT);
  EXPECT_EQ(disp->GetTuple1(3), static_cast<double>(static_cast<float>(1.0 / 3.0)));
  EXPECT_EQ(data->GetCellData()->GetArray("bone")->GetDataType(), VTK_INT);
  const Eigen::MatrixX3i f = tet_faces();
  for (vtkIdType c = 0; c < 4; ++c) {
    vtkNew<vtkIdList> ids;
    data->GetCellPoints(c, ids);
    ASSERT_EQ(ids->GetNumberOfIds(), 3);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(ids->GetId(k), f(c, k));
    }
  }
  // Beyond Float32's range: an error, nothing written.
  const auto big = dir.path() / "big.vtp";
  std::vector<DataArray> huge{{"x", 1, {1e39, 0.0, 0.0, 0.0}, false}};
  EXPECT_THROW(artimate::viz::write_vtp(big, v, tet_faces(), huge, {}, options),
               artimate::InputError);
  EXPECT_FALSE(std::filesystem::exists(big));
}

TEST(VtkSeriesTest, vtu_reads_back_as_tetrahedra_with_cell_data) {
  ScratchDir dir;
  const auto path = dir.path() / "tets.vtu";
  Eigen::MatrixX4i tets(1, 4);
  tets << 0, 1, 2, 3;
  artimate::viz::write_vtu(path, tet_vertices(), tets, {{"displacement_mm", 3, std::vector<double>(12, 1.0), false}},
                           {{"J", 1, {0.97}, false}, {"dominant_bone", 1, {3}, true}});
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkUnstructuredGrid* grid = reader->GetOutput();
  ASSERT_EQ(grid->GetNumberOfCells(), 1);
  EXPECT_EQ(grid->GetCellType(0), VTK_TETRA);
  EXPECT_DOUBLE_EQ(grid->GetCellData()->GetArray("J")->GetTuple1(0), 0.97);
  EXPECT_EQ(grid->GetCellData()->GetArray("dominant_bone")->GetTuple1(0), 3.0);
  EXPECT_EQ(grid->GetPointData()->GetArray("displacement_mm")->GetNumberOfComponents(), 3);
  double p[3];
  grid->GetPoint(2, p);
  EXPECT_DOUBLE_EQ(p[1], 0.02); // default scale: metres
}

TEST(VtkSeriesTest, pvd_lists_timesteps_parts_and_files_in_order) {
  ScratchDir dir;
  const auto path = dir.path() / "model.pvd";
  artimate::viz::write_pvd(path, {{0.0, 0, "tongue", "tongue_000000.vtp"},
                                  {0.0, 1, "jaw & teeth", "jaw_000000.vtp"},
                                  {0.005, 0, "tongue", "tongue_000001.vtp"}});
  vtkXMLDataElement* root = vtkXMLUtilities::ReadElementFromFile(path.c_str());
  ASSERT_NE(root, nullptr);
  std::unique_ptr<vtkXMLDataElement, void (*)(vtkXMLDataElement*)> owner(
      root, [](vtkXMLDataElement* e) { e->Delete(); });
  EXPECT_STREQ(root->GetAttribute("type"), "Collection");
  vtkXMLDataElement* collection = root->FindNestedElementWithName("Collection");
  ASSERT_NE(collection, nullptr);
  ASSERT_EQ(collection->GetNumberOfNestedElements(), 3);
  vtkXMLDataElement* last = collection->GetNestedElement(2);
  double t = -1;
  ASSERT_TRUE(last->GetScalarAttribute("timestep", t));
  EXPECT_DOUBLE_EQ(t, 0.005);
  EXPECT_STREQ(last->GetAttribute("file"), "tongue_000001.vtp");
  EXPECT_STREQ(collection->GetNestedElement(1)->GetAttribute("name"), "jaw & teeth");
  int part = -1;
  ASSERT_TRUE(collection->GetNestedElement(1)->GetScalarAttribute("part", part));
  EXPECT_EQ(part, 1);
}

TEST(VtkSeriesTest, rejects_bad_arrays_and_indices_without_writing) {
  ScratchDir dir;
  const auto path = dir.path() / "bad.vtp";
  const Eigen::MatrixX3d v = tet_vertices();
  const Eigen::MatrixX3i f = tet_faces();
  EXPECT_THROW(artimate::viz::write_vtp(path, v, f, {{"short", 1, {1.0, 2.0}, false}}, {}),
               artimate::InputError);
  EXPECT_THROW(artimate::viz::write_vtp(path, v, f, {{"", 1, {1, 2, 3, 4}, false}}, {}),
               artimate::InputError);
  EXPECT_THROW(artimate::viz::write_vtp(path, v, f, {{"nan", 1, {1, 2, NAN, 4}, false}}, {}),
               artimate::InputError);
  EXPECT_THROW(artimate::viz::write_vtp(path, v, f, {}, {{"bone", 1, {0, 1, 2.5, 3}, true}}),
               artimate::InputError);
  EXPECT_THROW(artimate::viz::write_vtp(path, v, f, {{"a", 1, {1, 2, 3, 4}, false},
                                                     {"a", 1, {1, 2, 3, 4}, false}}, {}),
               artimate::InputError);
  Eigen::MatrixX3i bad = f;
  bad(2, 1) = 4;
  try {
    artimate::viz::write_vtp(path, v, bad, {}, {});
    FAIL() << "expected InputError";
  } catch (const artimate::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("face 2 refers to vertex 4"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("bad.vtp"), std::string::npos) << e.what();
  }
  Eigen::MatrixX3d nan_vertices = v;
  nan_vertices(1, 1) = NAN;
  EXPECT_THROW(artimate::viz::write_vtp(path, nan_vertices, f, {}, {}), artimate::InputError);
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_THROW(artimate::viz::write_pvd(dir.path() / "bad.pvd", {{NAN, 0, "", "x.vtp"}}),
               artimate::InputError);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "bad.pvd"));
}

TEST(VtkSeriesTest, missing_folder_is_io_error) {
  ScratchDir dir;
  EXPECT_THROW(artimate::viz::write_vtp(dir.path() / "no" / "such" / "x.vtp", tet_vertices(),
                                        tet_faces(), {}, {}),
               artimate::IoError);
}

} // namespace
