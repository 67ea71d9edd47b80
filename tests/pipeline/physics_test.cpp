// Tests of pipeline/physics.h: the FEM reference of the embedded default (its first frames;
// a warm-started frame costs seconds here, see docs/physics.md),
// its output folder read back by VTK, and bad input with nothing written.
#include "pipeline/physics.h"

#include "core/error.h"
#include "core/file_io.h"
#include "pipeline/audit.h"
#include "pipeline/compile.h"

#include "helpers.h"

#include <gtest/gtest.h>

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <cmath>

namespace artimate {
namespace {

namespace fs = std::filesystem;

/// The default bundle, compiled once for the whole suite.
const fs::path& default_bundle() {
  static test::ScratchDir dir;
  static const fs::path bundle = [] {
    pipeline::compile_default(dir / "out");
    return dir / "out" / "default";
  }();
  return bundle;
}

TEST(PhysicsPipelineTest, references_parse) {
  using R = pipeline::PhysicsReference;
  EXPECT_EQ(pipeline::parse_references("both"), (std::vector<R>{R::passive, R::projection}));
  EXPECT_EQ(pipeline::parse_references("projection"), (std::vector<R>{R::projection}));
  try {
    pipeline::parse_references("fem");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'fem'"), std::string::npos) << e.what();
  }
}

TEST(PhysicsPipelineTest, default_session_first_frames) {
  test::ScratchDir dir;
  pipeline::PhysicsJobOptions o;
  o.out_dir = dir / "physics";
  o.frames = pipeline::FrameSelection::of({0, 1, 2});
  o.plots = false;  // no display in unit tests; the CLI test renders under xvfb
  o.vtk.mode = pipeline::VtkFrameChoice::Mode::listed;
  o.vtk.frames = pipeline::FrameSelection::of({0, 2});
  const pipeline::PhysicsJobResult r = pipeline::run_physics(default_bundle(), o);
  ASSERT_EQ(r.frames.size(), 3u);
  EXPECT_EQ(r.frames_not_converged, 0) << r.summary;
  const double tol = o.setup.contact_tolerance_m;
  for (const pipeline::PhysicsFrame& f : r.frames) {
    ASSERT_EQ(f.references.size(), 2u);
    for (const pipeline::ReferenceFrame& rf : f.references) {
      EXPECT_TRUE(rf.converged) << "frame " << f.frame << ": " << rf.failure;
      // Nearly incompressible: the FEM tongue keeps its volume, no tet inverts, and it does
      // not pass into the rigid parts beyond the contact tolerance.
      EXPECT_NEAR(rf.measures.volume_ratio, 1.0, 1e-2) << "frame " << f.frame;
      EXPECT_GT(rf.measures.min_j, 0.0) << "frame " << f.frame;
      EXPECT_LE(rf.measures.max_penetration_m, tol + 1e-6) << "frame " << f.frame;
      EXPECT_GE(rf.distance_max_m, rf.distance_rms_m);
    }
    // The projection is pulled towards the skinned pose: closer to it than the passive one.
    EXPECT_LE(f.references[1].distance_rms_m, f.references[0].distance_rms_m + 1e-9) << "frame " << f.frame;
  }
  for (const char* file : {"report.json", "frames.csv", "vtk/skinned.pvd", "vtk/passive.pvd", "vtk/projection.pvd",
                           "vtk/passive/frame_000002.vtu", "vtk/skinned/frame_000000.vtu"}) {
    EXPECT_TRUE(fs::is_regular_file(dir / "physics" / file)) << file;
  }
  const nlohmann::json report = nlohmann::json::parse(read_file(dir / "physics" / "report.json"));
  EXPECT_EQ(report["format"], "artimate-physics");
  EXPECT_EQ(report["per_frame"].size(), 3u);
  EXPECT_EQ(report["model"]["c10_pa"], 1037.0);
  EXPECT_EQ(report["constraints"]["coils"].size(), 7u);  // the default's seven tongue coils
  EXPECT_GT(report["constraints"]["attachment"]["nodes"].get<int>(), 0);
  const std::string csv = read_file(dir / "physics" / "frames.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 3 * 3);
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName((dir / "physics" / "vtk" / "passive" / "frame_000002.vtu").c_str());
  reader->Update();
  vtkUnstructuredGrid* g = reader->GetOutput();
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(g->GetNumberOfCells(), static_cast<vtkIdType>(report["tet_mesh"]["tets"].get<long long>()));
  for (const char* a : {"J", "von_mises_kPa"}) {
    EXPECT_NE(g->GetCellData()->GetArray(a), nullptr) << a;
  }
  for (const char* a : {"displacement_mm", "distance_to_skinning_mm", "contact_gap_mm"}) {
    EXPECT_NE(g->GetPointData()->GetArray(a), nullptr) << a;
  }
  double range[2];
  g->GetCellData()->GetArray("J")->GetRange(range);
  EXPECT_GT(range[0], 0.0);
}

TEST(PhysicsPipelineTest, bad_input_is_one_clear_error_and_writes_nothing) {
  test::ScratchDir dir;
  pipeline::PhysicsJobOptions o;
  o.out_dir = dir / "physics";
  o.frames = pipeline::FrameSelection::of({0});
  o.plots = false;
  // A bundle read without its validation trajectories has no targets to glue the coils to.
  const pipeline::Bundle without = pipeline::load_bundle_or_config(default_bundle());
  try {
    pipeline::run_physics(without, o);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no IK targets"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(o.out_dir));
  // A coil patch radius too small to reach any surface node names the coil.
  pipeline::PhysicsJobOptions tiny = o;
  tiny.setup.coil_patch_radius_m = 1e-7;
  try {
    pipeline::run_physics(default_bundle(), tiny);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no tongue surface node within"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(o.out_dir));
  pipeline::PhysicsJobOptions part = o;
  part.setup.attachment_part = "hyoid";
  try {
    pipeline::run_physics(default_bundle(), part);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'hyoid' is not a rigid part"), std::string::npos) << e.what();
  }
  // Frames out of range, no reference, an existing output folder.
  pipeline::PhysicsJobOptions far = o;
  far.frames = pipeline::FrameSelection::of({100000});
  EXPECT_THROW(pipeline::run_physics(default_bundle(), far), InputError);
  pipeline::PhysicsJobOptions none = o;
  none.references.clear();
  EXPECT_THROW(pipeline::run_physics(default_bundle(), none), InputError);
  fs::create_directories(o.out_dir);
  EXPECT_THROW(pipeline::run_physics(default_bundle(), o), OutputExistsError);
  EXPECT_TRUE(fs::is_empty(o.out_dir));
}

} // namespace
} // namespace artimate
