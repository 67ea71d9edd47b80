// Tests of pipeline/audit.h: frame lists, the output folder (report.json, frames.csv, .vtu
// and .pvd read back by VTK), bad input with nothing written, a bundle of the embedded
// default, and the ArtiSynth tongue.
#include "pipeline/audit.h"

#include "core/error.h"
#include "core/file_io.h"
#include "pipeline/compile.h"
#include "mesh/io.h"
#include "mesh/measures.h"
#include "rig/weights.h"

#include "helpers.h"
#include "rig_helpers.h"

#include <gtest/gtest.h>

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <Eigen/Geometry>

#include <cmath>
#include <fstream>
#include <sstream>

namespace artimate {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

/// The two-bone tube of rig_helpers.h, bone 1 twisting from 0 to `max_angle` over 20 frames.
pipeline::Bundle twisting_tube(double max_angle = kPi / 2, int frames = 20) {
  const test::TubeRig t = test::two_bone_tube();
  pipeline::Bundle in;
  in.dir = "tube.toml"; // what messages name the bundle by
  in.name = "tube";
  in.bindings = {pipeline::PartBinding::skinned};
  in.model.name = "tube";
  in.model.parts.push_back(t.mesh);
  in.model.parts.back().name = "tongue";
  in.model.weights.push_back(rig::bone_heat_weights(t.mesh, t.armature).weights);
  in.model.armature = t.armature;
  in.model.animation.frame_rate_hz = 100.0;
  in.model.animation.start_time_s = 1.5;
  for (int f = 0; f < frames; ++f) {
    const double angle = max_angle * f / (frames - 1);
    rig::Pose p = rig::rest_pose(t.armature);
    const Eigen::Matrix3d r = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()).toRotationMatrix();
    p.bones[1] = test::moved_state(t.armature.bones[1], r, t.joint - r * t.joint);
    in.model.animation.frames.push_back(p);
  }
  in.tongue_part = 0;
  in.virtual_coil_binding.rest.resize(1, 3);
  in.virtual_coil_binding.rest.row(0) = Eigen::RowVector3d(0.055, 0, 0.005);
  return in;
}

pipeline::AuditJobOptions options_for(const fs::path& out) {
  pipeline::AuditJobOptions o;
  o.out_dir = out;
  o.plots = false; // no display in unit tests; the CLI tests render under xvfb
  o.tetrahedralize.max_volume = 5e-9;
  return o;
}

vtkSmartPointer<vtkUnstructuredGrid> read_vtu(const fs::path& file) {
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName(file.string().c_str());
  reader->Update();
  return reader->GetOutput();
}

TEST(AuditPipelineTest, frame_selections_resolve_against_the_frame_count) {
  using V = std::vector<std::int64_t>;
  using pipeline::FrameSelection;
  EXPECT_EQ(FrameSelection::every_frame().resolve(3), (V{0, 1, 2}));
  FrameSelection s;
  s.all = false;
  s.ranges = {{5, 5, 1}, {0, 2, 1}, {10, 20, 5}, {1, 1, 1}};
  EXPECT_EQ(s.resolve(30), (V{5, 0, 1, 2, 10, 15, 20}));
  EXPECT_EQ(FrameSelection::of({3, 1, 3}).resolve(5), (V{3, 1}));
  FrameSelection far;
  far.what = "--frames";
  far.all = false;
  far.ranges = {{0, 100, 1}};
  try {
    far.resolve(50);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--frames: frame 100 is out of range (the animation has 50 frames, 0..49)"),
              std::string::npos)
        << e.what();
  }
  FrameSelection back;
  back.all = false;
  back.ranges = {{3, 1, 1}};
  EXPECT_THROW(back.resolve(5), InputError);
  FrameSelection zero;
  zero.all = false;
  zero.ranges = {{0, 4, 0}};
  EXPECT_THROW(zero.resolve(5), InputError);
  EXPECT_THROW(FrameSelection::of({-1}).resolve(5), InputError);
  EXPECT_THROW(FrameSelection::every_frame().resolve(0), InputError);
}

TEST(AuditPipelineTest, writes_report_csv_and_vtk_read_back_by_vtk) {
  test::ScratchDir dir;
  const pipeline::Bundle in = twisting_tube();
  pipeline::AuditJobOptions o = options_for(dir / "audit");
  o.modes = compare::parse_modes("lbs-vp,dqs-vp");
  o.vtk.mode = pipeline::VtkFrameChoice::Mode::listed;
  o.vtk.frames = pipeline::FrameSelection::of({0, 10, 19});
  const pipeline::AuditJobResult r = pipeline::audit(in, o);
  for (const char* f : {"report.json", "frames.csv", "vtk/lbs-vp.pvd", "vtk/lbs-vp/frame_000000.vtu",
                        "vtk/lbs-vp/frame_000010.vtu", "vtk/lbs-vp/frame_000019.vtu", "vtk/worst_lbs-vp.vtu"}) {
    EXPECT_TRUE(fs::is_regular_file(dir / "audit" / f)) << f;
  }
  EXPECT_FALSE(fs::exists(dir / "audit" / "vtk" / "dqs-vp.pvd")); // VTK of the first mode only
  const nlohmann::json report = nlohmann::json::parse(read_file(dir / "audit" / "report.json"));
  EXPECT_EQ(report["format"], "artimate-audit");
  EXPECT_EQ(report["volume_audit"]["modes"].size(), 2u);
  EXPECT_EQ(report["animation"]["audited_frames"], 20);
  EXPECT_EQ(report["tongue"]["vertices"], in.model.parts[0].num_vertices());
  EXPECT_NEAR(report["tet_mesh"]["volume_mm3"].get<double>(), report["tongue"]["surface_volume_mm3"].get<double>(),
              1e-9 * report["tongue"]["surface_volume_mm3"].get<double>());
  // LBS loses volume under the twist, DQS much less.
  const compare::ModeAudit& lbs = r.audit.modes[0];
  const compare::ModeAudit& dqs = r.audit.modes[1];
  EXPECT_LT(lbs.min_ratio, 0.98);
  EXPECT_LT(std::abs(dqs.min_ratio - 1.0), 0.25 * std::abs(lbs.min_ratio - 1.0));
  EXPECT_EQ(lbs.min_ratio_frame, 19u);
  // CSV: header + 20 frames × 2 modes; times on the recording's clock.
  const std::string csv = read_file(dir / "audit" / "frames.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 41);
  EXPECT_NE(csv.find("\n19,1.69,dqs-vp,"), std::string::npos);

  // .vtu: the tets in mm with J, dominant_bone, inverted per cell and displacement per point.
  const auto grid = read_vtu(dir / "audit" / "vtk" / "lbs-vp" / "frame_000019.vtu");
  ASSERT_NE(grid, nullptr);
  EXPECT_EQ(grid->GetNumberOfCells(), r.audit.num_tets);
  EXPECT_EQ(grid->GetNumberOfPoints(), r.audit.num_vertices);
  vtkDataArray* j = grid->GetCellData()->GetArray("J");
  vtkDataArray* bone = grid->GetCellData()->GetArray("dominant_bone");
  vtkDataArray* inverted = grid->GetCellData()->GetArray("inverted");
  vtkDataArray* disp = grid->GetPointData()->GetArray("displacement");
  ASSERT_TRUE(j && bone && inverted && disp);
  EXPECT_EQ(disp->GetNumberOfComponents(), 3);
  double total = 0.0;
  double rest_total = 0.0;
  for (vtkIdType c = 0; c < grid->GetNumberOfCells(); ++c) {
    const int b = static_cast<int>(bone->GetTuple1(c));
    EXPECT_TRUE(b == 0 || b == 1);
    (void)b;
    // Cell volumes from the file's points (mm) × J recover V/V0 with the rest volumes.
    vtkIdType n = 0;
    const vtkIdType* ids = nullptr;
    grid->GetCellPoints(c, n, ids);
    ASSERT_EQ(n, 4);
    Eigen::Vector3d p[4], q[4];
    for (int k = 0; k < 4; ++k) {
      double x[3];
      grid->GetPoint(ids[k], x);
      const double* d = disp->GetTuple3(ids[k]);
      p[k] = Eigen::Vector3d(x[0], x[1], x[2]);
      q[k] = p[k] - Eigen::Vector3d(d[0], d[1], d[2]);
    }
    const double v = (p[1] - p[0]).dot((p[2] - p[0]).cross(p[3] - p[0])) / 6.0;
    const double v0 = (q[1] - q[0]).dot((q[2] - q[0]).cross(q[3] - q[0])) / 6.0;
    EXPECT_NEAR(v / v0, j->GetTuple1(c), 1e-6);
    total += v;
    rest_total += v0;
  }
  EXPECT_NEAR(total / rest_total, lbs.frames[19].ratio, 1e-9);
  // .pvd: three timesteps on the recording's clock, relative file names.
  const std::string pvd = read_file(dir / "audit" / "vtk" / "lbs-vp.pvd");
  EXPECT_NE(pvd.find("lbs-vp/frame_000010.vtu"), std::string::npos);
  EXPECT_NE(pvd.find("timestep=\"1.6"), std::string::npos) << pvd;
  EXPECT_NE(r.summary.find("lbs-vp"), std::string::npos);
}

TEST(AuditPipelineTest, bad_input_is_one_clear_error_and_writes_nothing) {
  test::ScratchDir dir;
  const fs::path out = dir / "audit";
  pipeline::Bundle in = twisting_tube();
  // Frames out of range.
  pipeline::AuditJobOptions o = options_for(out);
  o.frames.all = false;
  o.frames.ranges = {{0, 25, 1}};
  EXPECT_THROW(pipeline::audit(in, o), InputError);
  EXPECT_FALSE(fs::exists(out));
  // Unknown mode, VTK frame or mode not audited.
  EXPECT_THROW(compare::parse_modes("lbs,wobbly"), InputError);
  o = options_for(out);
  o.frames.all = false;
  o.frames.ranges = {{0, 5, 1}};
  o.vtk.mode = pipeline::VtkFrameChoice::Mode::listed;
  o.vtk.frames = pipeline::FrameSelection::of({7});
  EXPECT_THROW(pipeline::audit(in, o), InputError);
  o = options_for(out);
  o.modes = compare::parse_modes("lbs-vp");
  o.vtk_modes = compare::parse_modes("dqs-vp");
  EXPECT_THROW(pipeline::audit(in, o), InputError);
  EXPECT_FALSE(fs::exists(out));
  // A model that does not match its weights.
  pipeline::Bundle mismatched = in;
  mismatched.model.weights[0]->vertices.pop_back();
  try {
    pipeline::audit(mismatched, options_for(out));
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("does not match its weights"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
  // An open tongue: not closed, named.
  pipeline::Bundle open = in;
  open.model.parts[0].faces.conservativeResize(open.model.parts[0].num_faces() - 3, 3);
  try {
    pipeline::audit(open, options_for(out));
    FAIL() << "no throw";
  } catch (const TopologyError& e) {
    EXPECT_NE(std::string(e.what()).find("tube.toml: tongue: cannot tetrahedralise: failed: not closed"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
  // A self-intersecting tongue: the faces are named.
  pipeline::Bundle crossing = in;
  mesh::SurfaceMesh& m = crossing.model.parts[0];
  // One vertex pushed through the axis and out of the opposite wall.
  m.vertices(50, 1) *= -1.5;
  m.vertices(50, 2) *= -1.5;
  try {
    pipeline::audit(crossing, options_for(out));
    FAIL() << "no throw";
  } catch (const TopologyError& e) {
    EXPECT_NE(std::string(e.what()).find("intersecting faces:"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
  // An existing output folder is kept unless replaced.
  fs::create_directories(out);
  write_file_atomic(out / "keep.txt", "old");
  EXPECT_THROW(pipeline::audit(in, options_for(out)), IoError);
  EXPECT_EQ(read_file(out / "keep.txt"), "old");
  pipeline::AuditJobOptions replace = options_for(out);
  replace.replace = true;
  replace.vtk.mode = pipeline::VtkFrameChoice::Mode::none;
  pipeline::audit(in, replace);
  EXPECT_FALSE(fs::exists(out / "keep.txt"));
  EXPECT_TRUE(fs::exists(out / "report.json"));
  EXPECT_FALSE(fs::exists(out / "vtk"));
  // The input is unchanged by all of this.
  const pipeline::Bundle fresh = twisting_tube();
  EXPECT_EQ(in.model.parts[0].vertices, fresh.model.parts[0].vertices);
}

TEST(AuditPipelineTest, audits_a_bundle_of_the_embedded_default) {
  test::ScratchDir dir;
  pipeline::compile_default(dir / "out");
  const fs::path bundle = dir / "out" / "default";
  const pipeline::Bundle in = pipeline::load_bundle_or_config(bundle);
  ASSERT_GE(in.tongue_part, 0);
  EXPECT_EQ(in.tongue().name, "tongue");
  EXPECT_GT(in.virtual_coil_binding.rest.rows(), 0);
  pipeline::AuditJobOptions o = options_for(dir / "audit");
  o.tetrahedralize = {};
  o.frames.all = false;
  o.frames.ranges = {{0, 500, 25}};
  o.vtk.mode = pipeline::VtkFrameChoice::Mode::none;
  o.modes = compare::parse_modes("lbs-vp,dqs-vp,corrected");
  const pipeline::AuditJobResult r = pipeline::audit(bundle, o);
  ASSERT_EQ(r.audit.modes.size(), 3u);
  EXPECT_EQ(r.audit.frames.size(), 21u);
  for (const auto& m : r.audit.modes) {
    EXPECT_LT(m.max_surface_discrepancy, 1e-9) << m.name;
  }
  // The skinned default loses volume (IK stretch with volume-preserving bones); the
  // correction restores it.
  EXPECT_LT(r.audit.modes[0].min_ratio, 0.99);
  EXPECT_LT(r.audit.modes[2].max_abs_change, 1e-9);
  // The same bundle with its frames out of range: one clear error.
  o.out_dir = dir / "audit2";
  o.frames.ranges = {{0, 100000, 1}};
  EXPECT_THROW(pipeline::audit(bundle, o), InputError);
  EXPECT_FALSE(fs::exists(dir / "audit2"));
  EXPECT_THROW(pipeline::load_bundle_or_config(dir / "no-such-bundle"), IoError);
}

TEST(AuditPipelineTest, artisynth_tongue) {
  ARTIMATE_REQUIRE_SHARED_DATA(data);
  mesh::SurfaceMesh tongue = mesh::read_mesh(data / "models/artisynth/badintongue.obj").mesh;
  tongue.name = "tongue";
  // A three-bone chain along the tongue's length (x, back at +x in ArtiSynth's frame) through
  // the middle of its bounding box, bent upward and stretched over 30 frames.
  const mesh::BoundingBox box = mesh::bounding_box(tongue);
  const Eigen::Vector3d c = box.centre();
  const double len = box.extent().x();
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 4; ++i) {
    pts.push_back(Eigen::Vector3d(c.x() + len * (0.35 - 0.7 * i / 3.0), c.y(), c.z()));
  }
  pipeline::Bundle in;
  in.dir = "badintongue.obj";
  in.name = "artisynth";
  in.bindings = {pipeline::PartBinding::skinned};
  in.model.parts.push_back(tongue);
  in.model.armature = test::chain_armature(pts);
  in.model.weights.push_back(rig::bone_heat_weights(tongue, in.model.armature).weights);
  in.model.animation.frame_rate_hz = 100;
  for (int f = 0; f < 30; ++f) {
    rig::Pose p = rig::rest_pose(in.model.armature);
    const double a = 0.6 * f / 29.0;
    for (std::size_t b = 1; b < p.bones.size(); ++b) {
      const rig::Bone& bone = in.model.armature.bones[b];
      const Eigen::Matrix3d r = Eigen::AngleAxisd(a * double(b), Eigen::Vector3d::UnitY()).toRotationMatrix();
      p.bones[b] = test::moved_state(bone, r, bone.head - r * bone.head);
      p.bones[b].head = rig::posed_tail(in.model.armature.bones[b - 1], p.bones[b - 1]);
      p.bones[b].stretch = 1.0 + 0.2 * a;
    }
    in.model.animation.frames.push_back(p);
  }
  in.tongue_part = 0;
  test::ScratchDir dir;
  pipeline::AuditJobOptions o = options_for(dir / "audit");
  o.tetrahedralize = {};
  const pipeline::AuditJobResult r = pipeline::audit(in, o);
  EXPECT_EQ(r.audit.num_surface_vertices, 370);
  EXPECT_NEAR(r.audit.rest_volume_m3 / mesh::signed_volume(tongue), 1.0, 1e-12);
  for (const auto& m : r.audit.modes) {
    EXPECT_LT(m.max_surface_discrepancy, 1e-9) << m.name;
    EXPECT_NEAR(m.frames[0].ratio, 1.0, 1e-12) << m.name;
  }
  EXPECT_TRUE(fs::is_regular_file(dir / "audit" / "vtk" / "worst_lbs-vp.vtu"));
}

} // namespace
} // namespace artimate
