// Bundle loading: a bundle compiled from the embedded default loads with its manifest,
// model, segmentation and validation recordings consistent with each other and with the
// files read independently; damaged or missing files are errors naming the file.

#include "helpers.h"

#include "core/error.h"
#include "core/file_io.h"
#include "ema/read.h"
#include "ema/segmentation.h"
#include "pipeline/bundle.h"
#include "pipeline/compile.h"
#include "rig/gltf_read.h"
#include "rig/skinning.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>
#include <memory>
#include <string>

namespace artimate {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class BundleReadTest : public ::testing::Test {
protected:
  static void SetUpTestSuite() {
    out_ = std::make_unique<test::ScratchDir>();
    pipeline::compile_default(out_->path());
    bundle_ = out_->path() / "default";
  }
  static void TearDownTestSuite() { out_.reset(); }

  /// A private copy of the compiled bundle to damage.
  fs::path copy(const test::ScratchDir& dir) const {
    const fs::path to = dir.path() / "b";
    fs::copy(bundle_, to, fs::copy_options::recursive);
    return to;
  }

  static std::unique_ptr<test::ScratchDir> out_;
  static fs::path bundle_;
};

std::unique_ptr<test::ScratchDir> BundleReadTest::out_;
fs::path BundleReadTest::bundle_;

std::string what_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const FormatError& e) {
    return std::string("FormatError: ") + e.what();
  } catch (const IoError& e) {
    return std::string("IoError: ") + e.what();
  } catch (const std::exception& e) {
    return std::string("other: ") + e.what();
  }
  return "no error";
}

void edit_manifest(const fs::path& b, const std::function<void(json&)>& edit) {
  json m = json::parse(read_file(b / "manifest.json"));
  edit(m);
  write_file_atomic(b / "manifest.json", m.dump(2));
}

TEST_F(BundleReadTest, loads_the_compiled_default_consistently) {
  const pipeline::Bundle b = pipeline::load_bundle(bundle_);
  const json manifest = json::parse(read_file(bundle_ / "manifest.json"));
  EXPECT_EQ(b.dir, bundle_);
  EXPECT_EQ(b.name, "default");
  EXPECT_FALSE(b.production.has_value());
  EXPECT_EQ(b.frame_rate_hz(), manifest["frame_rate_hz"].get<double>());
  EXPECT_EQ(b.num_frames(), manifest["num_frames"].get<std::int64_t>());
  EXPECT_GT(b.num_frames(), 10);
  EXPECT_EQ(b.files, manifest["files"].get<std::vector<std::string>>());

  // The model is model.glb as the glTF reader gives it; the manifest names the tongue.
  const rig::SkinnedModel glb = rig::read_gltf(bundle_ / "model.glb");
  ASSERT_EQ(b.model.parts.size(), 5u);
  const char* names[] = {"tongue", "mandible", "lower_teeth", "maxilla", "upper_teeth"};
  const bool skinned[] = {true, true, true, false, false};
  const pipeline::PartBinding bindings[] = {pipeline::PartBinding::skinned, pipeline::PartBinding::jaw,
                                            pipeline::PartBinding::jaw, pipeline::PartBinding::fixed,
                                            pipeline::PartBinding::fixed};
  for (std::size_t p = 0; p < 5; ++p) {
    EXPECT_EQ(b.model.parts[p].name, names[p]);
    EXPECT_EQ(b.model.weights[p].has_value(), skinned[p]) << names[p];
    EXPECT_EQ(b.model.parts[p].vertices, glb.parts[p].vertices);
    EXPECT_EQ(b.bindings[p], bindings[p]) << names[p];
  }
  EXPECT_EQ(b.tongue_part, 0);
  EXPECT_EQ(b.model.armature.bones.size(), 7u); // 8 nodes, rooted at TRoot
  EXPECT_EQ(b.model.armature.root_node, "TRoot");
  // The virtual coils' seeds come from the manifest: the tongue coils and the fixed TRoot.
  EXPECT_EQ(b.virtual_coil_binding.rest.rows(), 8);

  // Validation trajectories: one point per coil of the manifest (tongue, fixed and jaw), one
  // sample per frame, the same as reading the files directly.
  std::size_t moving = 0;
  for (const json& c : manifest["coils"]) {
    moving += c["role"] != "reference" ? 1 : 0;
  }
  for (const PointTrajectories* t : {&b.coils, &b.targets, &b.virtual_coils}) {
    EXPECT_EQ(static_cast<std::size_t>(t->num_points()), moving);
    EXPECT_EQ(t->num_frames(), b.num_frames());
    EXPECT_NEAR(t->rate_hz(), b.frame_rate_hz(), 1e-9);
  }
  const ema::Recording direct = ema::read_recording(bundle_ / "validation" / "virtual_coils.pos");
  EXPECT_EQ(b.virtual_coils.names(), direct.channel_names());
  EXPECT_EQ(Eigen::Vector3d(b.virtual_coils.position(b.num_frames() - 1, 0)), direct.position(b.num_frames() - 1, 0));

  // The virtual coil of the tongue tip follows the skinned tongue: at the last frame it is
  // within a few millimetres of the nearest skinned tongue vertex.
  const int tip = b.virtual_coils.find("TTipC");
  ASSERT_GE(tip, 0);
  const Eigen::MatrixX3d posed = rig::skin_vertices(b.model.parts[0].vertices, *b.model.weights[0],
                                                    b.model.armature, b.model.animation.frames.back());
  const Eigen::Vector3d vc = b.virtual_coils.position(b.num_frames() - 1, tip);
  EXPECT_LT((posed.rowwise() - vc.transpose()).rowwise().norm().minCoeff(), 0.003);

  ASSERT_TRUE(b.segmentation.has_value());
  EXPECT_EQ(*b.segmentation, ema::read_segmentation(bundle_ / "segmentation.lab"));
  EXPECT_EQ(!b.audio.empty(), fs::exists(bundle_ / "audio.wav"));
}

TEST_F(BundleReadTest, optional_files_may_be_absent) {
  test::ScratchDir dir;
  const fs::path b = copy(dir);
  fs::remove(b / "segmentation.lab");
  fs::remove_all(b / "validation");
  fs::remove(b / "audio.wav");
  const pipeline::Bundle l = pipeline::load_bundle(b);
  EXPECT_FALSE(l.segmentation.has_value());
  EXPECT_EQ(l.coils.num_points() + l.targets.num_points() + l.virtual_coils.num_points(), 0);
  EXPECT_TRUE(l.audio.empty());

  pipeline::LoadBundleOptions o;
  o.read_validation = false;
  o.read_segmentation = false;
  const pipeline::Bundle m = pipeline::load_bundle(bundle_, o);
  EXPECT_FALSE(m.segmentation.has_value());
  EXPECT_EQ(m.virtual_coils.num_points(), 0);
}

TEST_F(BundleReadTest, a_version_1_manifest_derives_the_tongue_frame_and_seeds_as_compile_does) {
  test::ScratchDir dir;
  const fs::path b = copy(dir);
  const pipeline::Bundle v2 = pipeline::load_bundle(b);
  edit_manifest(b, [](json& m) {
    m["format_version"] = 1;
    m.erase("tongue");
    for (json& c : m["coils"]) {
      c.erase("seed_m");
    }
    for (json& p : m["parts"]) {
      p.erase("tongue");
    }
  });
  const pipeline::Bundle v1 = pipeline::load_bundle(b);
  EXPECT_EQ(v1.tongue_part, 0); // the part with binding "skinned"
  // Fitted the same way (to model.glb's float32 tongue, so not to the last bit).
  EXPECT_LT((v1.tongue_frame.plane.normal - v2.tongue_frame.plane.normal).norm(), 1e-6);
  EXPECT_LT((v1.tongue_frame.long_axis - v2.tongue_frame.long_axis).norm(), 1e-6);
  // Without recorded seeds: the moving bones' tails (the tongue coils, not the fixed TRoot).
  EXPECT_EQ(v1.virtual_coil_binding.rest.rows(), 7);
}

TEST_F(BundleReadTest, bad_manifests_are_format_errors_naming_it) {
  struct Case {
    std::function<void(json&)> edit;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {[](json& m) { m["format"] = "other"; }, "\"format\" is \"other\", expected \"artimate-bundle\""},
      {[](json& m) { m["format_version"] = 3; }, "\"format_version\" is 3, this reader knows versions 1 and 2"},
      {[](json& m) { m["coils"][0]["role"] = "lip"; }, "coil role \"lip\""},
      {[](json& m) { m["tongue"]["long_axis"] = {1, 0}; }, "tongue.long_axis"},
      {[](json& m) { m["units"]["length"] = "mm"; }, "\"units\".\"length\" is \"mm\", expected \"m\""},
      {[](json& m) { m.erase("units"); }, "no \"units\""},
      {[](json& m) { m["frame_rate_hz"] = -5; }, "\"frame_rate_hz\" is -5, expected a number > 0"},
      {[](json& m) { m.erase("frame_rate_hz"); }, "no \"frame_rate_hz\""},
  };
  for (const Case& c : cases) {
    test::ScratchDir dir;
    const fs::path b = copy(dir);
    edit_manifest(b, c.edit);
    const std::string before = read_file(b / "manifest.json");
    const std::string w = what_of([&] { pipeline::load_bundle(b); });
    EXPECT_EQ(w.rfind("FormatError: " + (b / "manifest.json").string() + ": ", 0), 0u) << w;
    EXPECT_NE(w.find(c.expected), std::string::npos) << "expected '" << c.expected << "' in " << w;
    EXPECT_EQ(read_file(b / "manifest.json"), before); // inputs untouched
  }
  test::ScratchDir dir;
  const fs::path b = copy(dir);
  write_file_atomic(b / "manifest.json", "{\"format\": ");
  EXPECT_NE(what_of([&] { pipeline::load_bundle(b); })
                .find((b / "manifest.json").string() + ": byte"),
            std::string::npos);
}

TEST_F(BundleReadTest, inconsistent_or_damaged_files_are_named) {
  {
    test::ScratchDir dir;
    const fs::path b = copy(dir);
    edit_manifest(b, [](json& m) { m["frame_rate_hz"] = 123.0; });
    const std::string w = what_of([&] { pipeline::load_bundle(b); });
    EXPECT_NE(w.find("FormatError: " + (b / "model.glb").string() + ": frame rate"), std::string::npos)
        << w;
  }
  {
    test::ScratchDir dir;
    const fs::path b = copy(dir);
    edit_manifest(b, [](json& m) { m["num_frames"] = 3; });
    EXPECT_NE(what_of([&] { pipeline::load_bundle(b); }).find("says 3"), std::string::npos);
  }
  {
    test::ScratchDir dir;
    const fs::path b = copy(dir);
    const std::string glb = read_file(b / "model.glb");
    write_file_atomic(b / "model.glb", glb.substr(0, glb.size() / 2));
    const std::string w = what_of([&] { pipeline::load_bundle(b); });
    EXPECT_EQ(w.rfind("FormatError: " + (b / "model.glb").string() + ": truncated", 0), 0u) << w;
  }
  {
    test::ScratchDir dir;
    const fs::path b = copy(dir);
    const std::string pos = read_file(b / "validation" / "targets.pos");
    write_file_atomic(b / "validation" / "targets.pos", pos.substr(0, 40));
    const std::string w = what_of([&] { pipeline::load_bundle(b); });
    EXPECT_EQ(w.rfind("FormatError: " + (b / "validation" / "targets.pos").string(), 0), 0u) << w;
  }
}

TEST_F(BundleReadTest, missing_folder_manifest_or_model_are_io_errors) {
  test::ScratchDir dir;
  EXPECT_THROW(pipeline::load_bundle(dir.path() / "nothing"), IoError);
  const fs::path b = copy(dir);
  fs::remove(b / "model.glb");
  EXPECT_NE(what_of([&] { pipeline::load_bundle(b); })
                .find("IoError: " + (b / "model.glb").string() + ": no such file"),
            std::string::npos);
  fs::remove(b / "manifest.json");
  EXPECT_NE(what_of([&] { pipeline::load_bundle(b); })
                .find("IoError: " + (b / "manifest.json").string() + ": no such file"),
            std::string::npos);
}

} // namespace
} // namespace artimate
