#include "core/error.h"
#include "pipeline/config.h"

#include <gtest/gtest.h>

using namespace artimate;
using namespace artimate::pipeline;

namespace {
const char* kConfig = R"(name = "speaker1"
[model]
unit = "mm"
seeds = "seeds.csv"
armature = "rig/armature.dot"
[[model.parts]]
name = "tongue"
file = "tongue.obj"
binding = "skinned"
[[model.parts]]
name = "jaw"
file = "/abs/jaw.stl"
binding = "jaw"
[ema]
file = "s1.pos"
reference_coils = ["A", "B", "C"]
jaw_coil = "LI"
reference_frame = 10
max_gap_ms = 40
smooth_hz = 15
[ema.node_coils]
TTipC = "TT"
[output]
skinning = "dqs"
vtk = true
)";

std::string error_of(const std::string& text) {
  try {
    parse_config(text, "/data/c.toml");
  } catch (const FormatError& e) {
    return e.what();
  }
  return "no error";
}
} // namespace

TEST(ConfigTest, parses_keys_and_resolves_paths_against_the_file) {
  const Config c = parse_config(kConfig, "/data/c.toml");
  EXPECT_EQ(c.name, "speaker1");
  EXPECT_EQ(c.model_unit, LengthUnit::millimetre);
  EXPECT_EQ(c.seeds, "/data/seeds.csv");
  EXPECT_EQ(c.armature, "/data/rig/armature.dot");
  ASSERT_EQ(c.parts.size(), 2u);
  EXPECT_EQ(c.parts[0].binding, PartBinding::skinned);
  EXPECT_EQ(c.parts[1].file, "/abs/jaw.stl");
  EXPECT_EQ(c.parts[1].binding, PartBinding::jaw);
  EXPECT_EQ(c.ema_file, "/data/s1.pos");
  EXPECT_EQ(c.reference_coils.size(), 3u);
  EXPECT_EQ(c.jaw_coil, "LI");
  EXPECT_EQ(c.reference_frame, 10);
  EXPECT_DOUBLE_EQ(c.max_gap_s, 0.04);
  EXPECT_DOUBLE_EQ(c.smooth_hz, 15.0);
  EXPECT_EQ(c.node_coils.at("TTipC"), "TT");
  EXPECT_EQ(c.skinning, "dqs");
  EXPECT_TRUE(c.vtk);
  EXPECT_TRUE(c.out_dir.empty());
}

TEST(ConfigTest, to_toml_round_trips) {
  const Config c = parse_config(kConfig, "/data/c.toml");
  const Config back = parse_config(to_toml(c, "/data"), "/data/c.toml");
  EXPECT_EQ(back.name, c.name);
  EXPECT_EQ(back.seeds, c.seeds);
  EXPECT_EQ(back.parts.size(), c.parts.size());
  EXPECT_EQ(back.parts[1].file, c.parts[1].file);
  EXPECT_EQ(back.parts[1].binding, c.parts[1].binding);
  EXPECT_EQ(back.reference_coils, c.reference_coils);
  EXPECT_EQ(back.node_coils, c.node_coils);
  EXPECT_DOUBLE_EQ(back.max_gap_s, c.max_gap_s);
  EXPECT_EQ(back.model_unit, c.model_unit);
  EXPECT_EQ(back.skinning, c.skinning);
  EXPECT_EQ(back.vtk, c.vtk);
}

TEST(ConfigTest, errors_name_file_line_and_key) {
  EXPECT_EQ(error_of("name = \"x\"\n[model]\nsedes = \"s.csv\"\n").substr(0, 15), "/data/c.toml:3:");
  EXPECT_NE(error_of("[model]\nsedes = \"s.csv\"\n").find("unknown key 'sedes'"), std::string::npos);
  EXPECT_NE(error_of("[ema]\nreference_coils = [\"A\", \"B\"]\n").find("at least 3"),
            std::string::npos);
  EXPECT_NE(error_of("[output]\nskinning = \"xyz\"\n").find("\"lbs\" or \"dqs\""), std::string::npos);
  EXPECT_NE(error_of("[ema]\nsmooth_hz = \"fast\"\n").find("must be a number"), std::string::npos);
  EXPECT_NE(error_of("[ema]\nmax_gap_ms = -1\n").find("out of range"), std::string::npos);
  EXPECT_NE(error_of("name = \n").find("TOML"), std::string::npos);
  EXPECT_NE(error_of("[model]\nunit = \"furlong\"\n").find("unknown length unit"), std::string::npos);
  EXPECT_NE(error_of("[[model.parts]]\nname = \"t\"\n").find("needs a 'name' and a 'file'"),
            std::string::npos);
  EXPECT_NE(error_of("name = \"../x\"\n").find("plain folder name"), std::string::npos);
}

TEST(ConfigTest, parses_vtk_selection_and_target_smoothing) {
  const Config c = parse_config("[ik]\ntarget_smooth_hz = 12.5\n[output]\nvtk = true\n"
                                "vtk_every = 25\nvtk_frames = [0, 10, 400]\n",
                                "/data/c.toml");
  EXPECT_DOUBLE_EQ(c.target_smooth_hz, 12.5);
  EXPECT_TRUE(c.vtk);
  EXPECT_EQ(c.vtk_every, 25);
  EXPECT_EQ(c.vtk_frames, (std::vector<std::int64_t>{0, 10, 400}));
  // Defaults: off, every frame, no list.
  const Config d = parse_config("", "/data/c.toml");
  EXPECT_DOUBLE_EQ(d.target_smooth_hz, 0.0);
  EXPECT_EQ(d.vtk_every, 1);
  EXPECT_TRUE(d.vtk_frames.empty());
  EXPECT_EQ(d.skinning, "lbs");
}

TEST(ConfigTest, new_keys_round_trip_through_to_toml) {
  Config c = parse_config(kConfig, "/data/c.toml");
  c.target_smooth_hz = 8.0;
  c.vtk_every = 7;
  c.vtk_frames = {3, 9};
  const Config back = parse_config(to_toml(c, "/data"), "/data/c.toml");
  EXPECT_DOUBLE_EQ(back.target_smooth_hz, 8.0);
  EXPECT_EQ(back.vtk_every, 7);
  EXPECT_EQ(back.vtk_frames, c.vtk_frames);
  c.vtk_frames.clear();
  EXPECT_TRUE(parse_config(to_toml(c, "/data"), "/data/c.toml").vtk_frames.empty());
}

TEST(ConfigTest, bad_vtk_and_smoothing_values_name_the_line) {
  EXPECT_EQ(error_of("[output]\nvtk_every = 0\n").substr(0, 15), "/data/c.toml:2:");
  EXPECT_NE(error_of("[output]\nvtk_every = 0\n").find("out of range"), std::string::npos);
  EXPECT_NE(error_of("[output]\nvtk_every = 2.5\n").find("must be an integer"), std::string::npos);
  EXPECT_NE(error_of("[output]\nvtk_frames = 3\n").find("array of output frame numbers"),
            std::string::npos);
  EXPECT_NE(error_of("[output]\nvtk_frames = [1, -2]\n").find("frame numbers >= 0"),
            std::string::npos);
  EXPECT_NE(error_of("[output]\nvtk_frames = [\"a\"]\n").find("frame numbers >= 0"),
            std::string::npos);
  EXPECT_NE(error_of("[ik]\ntarget_smooth_hz = -1\n").find("out of range"), std::string::npos);
  EXPECT_NE(error_of("[ik]\nsmooth = 3\n").find("unknown key 'smooth' in [ik]"),
            std::string::npos);
}

TEST(ConfigTest, volume_correction_is_off_by_default_parsed_and_round_tripped) {
  EXPECT_FALSE(parse_config("", "/data/c.toml").volume_correction);
  EXPECT_FALSE(parse_config(kConfig, "/data/c.toml").volume_correction);
  EXPECT_TRUE(parse_config("[output]\nvolume_correction = true\n", "/data/c.toml").volume_correction);
  Config c = parse_config(kConfig, "/data/c.toml");
  c.volume_correction = true;
  EXPECT_TRUE(parse_config(to_toml(c, "/data"), "/data/c.toml").volume_correction);
  Config off = c;
  off.volume_correction = false;
  EXPECT_FALSE(parse_config(to_toml(off, "/data"), "/data/c.toml").volume_correction);
  EXPECT_EQ(error_of("[output]\nvolume_correction = 1\n").substr(0, 15), "/data/c.toml:2:");
  EXPECT_NE(error_of("[output]\nvolume_correction = 1\n").find("must be true or false"),
            std::string::npos);
}
