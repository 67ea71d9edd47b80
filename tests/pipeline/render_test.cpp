// pipeline/render: frame lists, and the scenes of a bundle compiled from the embedded default
// (no display needed: scenes are data; the PNG side is tested in tests/viz and tests/cli).
#include "pipeline/render.h"

#include "core/error.h"
#include "helpers.h"
#include "pipeline/compile.h"
#include "rig/skinning.h"

#include <gtest/gtest.h>

#include <cmath>

namespace artimate::pipeline {
namespace {

class BundleScenesTest : public ::testing::Test {
protected:
  static void SetUpTestSuite() {
    dir_ = new test::ScratchDir();
    compile_default(dir_->path());
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::filesystem::path bundle() { return dir_->path() / "default"; }
  static test::ScratchDir* dir_;
};
test::ScratchDir* BundleScenesTest::dir_ = nullptr;

TEST_F(BundleScenesTest, colours_the_tongue_by_its_shape_measures) {
  SceneOptions o;
  o.measure = "displacement_mm";
  BundleScenes scenes(load_bundle(bundle()), o);
  const std::int64_t f = scenes.num_frames() / 2;
  const viz::Scene scene = scenes.scene(f, "displacement_mm", 5.0, true, true);
  ASSERT_EQ(scene.parts.size(), 5u);
  EXPECT_EQ(scene.parts[0].name, "tongue");
  const compare::ShapeFrame shape = scenes.shape(f);
  EXPECT_EQ(scene.parts[0].scalars, shape.displacement_mm);
  ASSERT_TRUE(scene.colour_map);
  EXPECT_EQ(scene.colour_map->min, 0.0);
  EXPECT_EQ(scene.colour_map->max, 5.0);
  EXPECT_FALSE(scene.colour_map->is_diverging);
  EXPECT_EQ(scene.colour_map->unit, "mm");
  // The posed tongue is the skinned rest tongue.
  const Bundle& b = scenes.bundle();
  const Eigen::MatrixX3d expected =
      rig::skin_vertices(b.model.parts[0].vertices, *b.model.weights[0], b.model.armature,
                         b.model.animation.frames[static_cast<std::size_t>(f)]);
  EXPECT_LT((scene.parts[0].vertices - expected).cwiseAbs().maxCoeff(), 1e-12);
  // Displacement is the distance from rest, in mm.
  EXPECT_NEAR(shape.displacement_mm[0],
              1e3 * (expected.row(0) - b.model.parts[0].vertices.row(0)).norm(), 1e-9);
  // Static parts stay at rest.
  EXPECT_EQ(scene.parts[3].vertices, b.model.parts[3].vertices);
  EXPECT_LT(scene.parts[3].opacity, 1.0); // maxilla see-through
  EXPECT_FALSE(scene.coils.empty());
  EXPECT_FALSE(scene.targets.empty());
  EXPECT_NE(scene.caption.find("t = "), std::string::npos);
  EXPECT_NE(scene.caption.find("frame " + std::to_string(f)), std::string::npos);
  EXPECT_NEAR(scenes.time_s(f), b.model.animation.start_time_s + double(f) / scenes.frame_rate_hz(),
              1e-12);
  // The rest frame of the default tongue is symmetric: asymmetry about the fitted plane ~ 0.
  EXPECT_LT(scenes.shape(0).summary.max_abs_asymmetry_mm, 0.05);
  // The measures are taken in the bundle's recorded shape frame (compile's vtk/ uses it too).
  const compare::ShapeReference ref(b.tongue(), b.tongue_frame.shape_options());
  const compare::ShapeFrame same = compare::shape_measures(ref, expected);
  EXPECT_EQ(same.groove_depth_mm, shape.groove_depth_mm);
  EXPECT_EQ(same.asymmetry_mm, shape.asymmetry_mm);
}

TEST_F(BundleScenesTest, auto_range_covers_the_frames) {
  BundleScenes scenes(load_bundle(bundle()), SceneOptions{});
  const std::vector<std::int64_t> frames{0, scenes.num_frames() / 3, scenes.num_frames() - 1};
  const double range = scenes.auto_range("asymmetry_mm", frames);
  double largest = 0.0;
  for (std::int64_t f : frames) {
    largest = std::max(largest, scenes.shape(f).asymmetry_mm.cwiseAbs().maxCoeff());
  }
  EXPECT_NEAR(range, std::max(largest, 1e-6), 1e-12);
  const viz::Scene plain = scenes.scene(0, "", 0.0, false, false);
  EXPECT_FALSE(plain.colour_map);
  EXPECT_EQ(plain.parts[0].scalars.size(), 0);
  EXPECT_TRUE(plain.coils.empty());
}

TEST_F(BundleScenesTest, rejects_bad_requests) {
  SceneOptions unknown;
  unknown.measure = "volume";
  EXPECT_THROW(BundleScenes(load_bundle(bundle()), unknown), InputError);
  SceneOptions hide;
  hide.hidden_parts = {"jaw"};
  EXPECT_THROW(BundleScenes(load_bundle(bundle()), hide), InputError);
  SceneOptions tier;
  tier.tier = "no-such-tier";
  EXPECT_THROW(BundleScenes(load_bundle(bundle()), tier), InputError);
  BundleScenes scenes(load_bundle(bundle()), SceneOptions{});
  EXPECT_THROW(scenes.scene(scenes.num_frames(), "", 0.0, false, false), InputError);
  EXPECT_THROW(scenes.shape(-1), InputError);
  EXPECT_THROW(scenes.scene(0, "volume", 1.0, false, false), InputError);
  SceneOptions hidden;
  hidden.hidden_parts = {"mandible"};
  BundleScenes h(load_bundle(bundle()), hidden);
  EXPECT_FALSE(h.scene(0, "", 0.0, false, false).parts[1].is_visible);

  RenderJobOptions job;
  job.frames = FrameSelection::of({0, 100000});
  test::ScratchDir out;
  EXPECT_THROW(render_bundle(bundle(), out / "r", job), InputError);
  EXPECT_FALSE(std::filesystem::exists(out / "r"));
}

} // namespace
} // namespace artimate::pipeline
