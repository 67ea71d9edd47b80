#include "core/error.h"
#include "core/file_io.h"
#include "ema/read.h"
#include "ema/segmentation.h"
#include "pipeline/example.h"
#include "rig/armature.h"
#include "synth/audio.h"

#include "helpers.h"

#include <gtest/gtest.h>

using namespace artimate;

namespace {
pipeline::ExampleOptions small() {
  pipeline::ExampleOptions o;
  o.sentence = "Hello world.";
  o.tongue_vertices = 1500;
  return o;
}
} // namespace

TEST(ExampleTest, writes_a_complete_session_that_reads_back) {
  test::ScratchDir tmp;
  const auto dir = tmp / "example";
  const pipeline::ExampleResult r = pipeline::write_example(dir, small());
  for (const char* f : {"tongue.obj", "mandible.obj", "lower_teeth.obj", "maxilla.obj",
                        "upper_teeth.obj", "seeds.csv", "armature.dot", "session.pos",
                        "session.lab", "session.wav", "artimate.toml"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(dir / f)) << f;
  }
  // The recording is a real AG501 file, labelled as simulated, with the default coils.
  const ema::Recording rec = ema::read_recording(dir / "session.pos");
  EXPECT_EQ(rec.metadata().at("format"), "ag501");
  EXPECT_EQ(rec.metadata().at("header.Simulated"), "true");
  EXPECT_EQ(rec.num_frames(), r.num_frames);
  EXPECT_DOUBLE_EQ(rec.sample_rate_hz(), 250.0);
  EXPECT_GE(rec.find_channel("TTipC"), 0);
  EXPECT_GE(rec.find_channel("RefNasion"), 0);
  // Audio, labels and motion cover the same time span.
  const synth::Audio audio = synth::read_wav(dir / "session.wav");
  const ema::Segmentation lab = ema::read_segmentation(dir / "session.lab");
  ASSERT_FALSE(lab.tiers.empty());
  const double lab_end = lab.tiers[0].items.back().end_s;
  EXPECT_NEAR(lab_end, audio.duration_s(), 1e-3);
  EXPECT_NEAR(rec.duration_s(), audio.duration_s(), 2.0 / rec.sample_rate_hz());
  // The armature parses and the configuration reads back with the files in place.
  EXPECT_EQ(rig::read_armature_dot(dir / "armature.dot").nodes.size(), 8u);
  const pipeline::Config c = pipeline::read_config(dir / "artimate.toml");
  EXPECT_EQ(c.ema.file, dir / "session.pos");
  EXPECT_EQ(c.model.parts.size(), 5u);
  EXPECT_EQ(c.ema.jaw_coil, "Jaw");
}

TEST(ExampleTest, is_deterministic) {
  test::ScratchDir tmp;
  pipeline::write_example(tmp / "a", small());
  pipeline::write_example(tmp / "b", small());
  for (const char* f : {"tongue.obj", "maxilla.obj", "seeds.csv", "session.pos", "session.lab",
                        "session.wav", "armature.dot"}) {
    EXPECT_EQ(read_file(tmp / "a" / f), read_file(tmp / "b" / f)) << f;
  }
}

TEST(ExampleTest, refuses_an_existing_folder_and_leaves_it_untouched) {
  test::ScratchDir tmp;
  const auto dir = tmp / "example";
  std::filesystem::create_directories(dir);
  write_file_atomic(dir / "mine.txt", std::string_view("keep"));
  EXPECT_THROW(pipeline::write_example(dir, small()), IoError);
  EXPECT_EQ(read_file(dir / "mine.txt"), "keep");
  auto bad = small();
  bad.noise_mm = -1;
  EXPECT_THROW(pipeline::write_example(tmp / "other", bad), InputError);
  EXPECT_FALSE(std::filesystem::exists(tmp / "other"));
}
