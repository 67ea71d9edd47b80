// The tongue's shape frame is recorded in the bundle, so compile's vtk/ and render/view
// measure alike — also on the ArtiSynth tongue, whose front is −x (before, render sliced the
// groove along +x and found the tongue by its name, while vtk/ used the armature's axis).
#include "core/file_io.h"
#include "pipeline/bundle.h"
#include "pipeline/compile.h"
#include "pipeline/render.h"

#include "helpers.h"

#include <gtest/gtest.h>

#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataReader.h>

#include <cstdio>
#include <string>

namespace artimate::pipeline {
namespace {

namespace fs = std::filesystem;

Config artisynth_config(const fs::path& data, const fs::path& out) {
  const fs::path inputs = fs::path(ARTIMATE_SOURCE_DIR) / "tests" / "data" / "artisynth";
  std::string toml = read_file(inputs / "artimate.toml.in");
  auto replace_all = [&](const std::string& from, const std::string& to) {
    for (std::size_t at = toml.find(from); at != std::string::npos; at = toml.find(from, at + to.size())) {
      toml.replace(at, from.size(), to);
    }
  };
  replace_all("@ARTISYNTH_INPUTS@", inputs.string());
  replace_all("@ARTIMATE_SHARED_DATA@", data.string());
  Config c = parse_config(toml, out / "artisynth.toml");
  c.output.dir = out;
  c.output.vtk = true;
  c.output.vtk_every = 1;
  c.output.vtk_frames = {0, 10, 19};
  return c;
}

Eigen::VectorXd point_array(const fs::path& vtp, const char* name) {
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(vtp.string().c_str());
  reader->Update();
  vtkDataArray* a = reader->GetOutput()->GetPointData()->GetArray(name);
  EXPECT_NE(a, nullptr) << vtp << " " << name;
  Eigen::VectorXd v(a ? a->GetNumberOfTuples() : 0);
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    v[i] = a->GetTuple1(i);
  }
  return v;
}

TEST(ShapeFrameTest, artisynth_tongue_facing_minus_x_gets_the_same_measures_from_vtk_and_render) {
  ARTIMATE_REQUIRE_SHARED_DATA(data);
  test::ScratchDir tmp;
  const CompileResult r = compile(artisynth_config(data, tmp.path()));
  // The ArtiSynth head faces −x: the recorded long axis says so.
  EXPECT_LT(r.bundle.tongue_frame.long_axis.x(), -0.9);
  BundleScenes scenes(load_bundle(r.bundle_dir), SceneOptions{});
  for (const std::int64_t f : {0, 10, 19}) {
    char file[64];
    std::snprintf(file, sizeof file, "tongue_%06lld.vtp", static_cast<long long>(f));
    const fs::path vtp = r.bundle_dir / "vtk" / file;
    const compare::ShapeFrame shape = scenes.shape(f);
    // vtk/ holds Float32 of the DQS analysis surface; render poses by LBS (as exported):
    // compare where the two methods agree closely, in the same frame.
    const Eigen::VectorXd groove = point_array(vtp, "groove_depth_mm");
    const Eigen::VectorXd asym = point_array(vtp, "asymmetry_mm");
    ASSERT_EQ(groove.size(), shape.groove_depth_mm.size());
    EXPECT_LT((groove - shape.groove_depth_mm).cwiseAbs().maxCoeff(), 0.5) << "frame " << f;
    EXPECT_LT((asym - shape.asymmetry_mm).cwiseAbs().maxCoeff(), 0.5) << "frame " << f;
  }
}

TEST(ShapeFrameTest, lbs_bundles_give_identical_measures_in_vtk_and_render) {
  ARTIMATE_REQUIRE_SHARED_DATA(data);
  test::ScratchDir tmp;
  Config c = artisynth_config(data, tmp.path());
  c.output.skinning = rig::SkinningMethod::lbs; // as render poses
  const CompileResult r = compile(c);
  BundleScenes scenes(load_bundle(r.bundle_dir), SceneOptions{});
  const compare::ShapeFrame shape = scenes.shape(10);
  const Eigen::VectorXd groove = point_array(r.bundle_dir / "vtk" / "tongue_000010.vtp", "groove_depth_mm");
  const Eigen::VectorXd asym = point_array(r.bundle_dir / "vtk" / "tongue_000010.vtp", "asymmetry_mm");
  // Float32 in the file, model.glb's float32 rest tongue in render: agreement to ~1e-4 mm.
  EXPECT_LT((groove - shape.groove_depth_mm).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT((asym - shape.asymmetry_mm).cwiseAbs().maxCoeff(), 1e-3);
}

} // namespace
} // namespace artimate::pipeline
