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
  EXPECT_EQ(c.model.unit, LengthUnit::millimetre);
  EXPECT_EQ(c.model.seeds, "/data/seeds.csv");
  EXPECT_EQ(c.model.armature, "/data/rig/armature.dot");
  ASSERT_EQ(c.model.parts.size(), 2u);
  EXPECT_EQ(c.model.parts[0].binding, PartBinding::skinned);
  EXPECT_EQ(c.model.parts[1].file, "/abs/jaw.stl");
  EXPECT_EQ(c.model.parts[1].binding, PartBinding::jaw);
  EXPECT_EQ(c.ema.file, "/data/s1.pos");
  EXPECT_EQ(c.ema.preprocess.reference_coils.size(), 3u);
  EXPECT_EQ(c.ema.jaw_coil, "LI");
  EXPECT_EQ(c.ik.targets.reference_frame, 10);
  EXPECT_DOUBLE_EQ(c.ema.preprocess.repair->max_gap_s, 0.04);
  EXPECT_DOUBLE_EQ(c.ema.preprocess.smooth_hz, 15.0);
  EXPECT_EQ(c.ema.node_coils.at("TTipC"), "TT");
  EXPECT_EQ(c.output.skinning, rig::SkinningMethod::dqs);
  EXPECT_TRUE(c.output.vtk);
  EXPECT_TRUE(c.output.dir.empty());
}

TEST(ConfigTest, to_toml_round_trips) {
  const Config c = parse_config(kConfig, "/data/c.toml");
  const Config back = parse_config(to_toml(c, "/data"), "/data/c.toml");
  EXPECT_EQ(back.name, c.name);
  EXPECT_EQ(back.model.seeds, c.model.seeds);
  EXPECT_EQ(back.model.parts.size(), c.model.parts.size());
  EXPECT_EQ(back.model.parts[1].file, c.model.parts[1].file);
  EXPECT_EQ(back.model.parts[1].binding, c.model.parts[1].binding);
  EXPECT_EQ(back.ema.preprocess.reference_coils, c.ema.preprocess.reference_coils);
  EXPECT_EQ(back.ema.node_coils, c.ema.node_coils);
  EXPECT_DOUBLE_EQ(back.ema.preprocess.repair->max_gap_s, c.ema.preprocess.repair->max_gap_s);
  EXPECT_EQ(back.model.unit, c.model.unit);
  EXPECT_EQ(back.output.skinning, c.output.skinning);
  EXPECT_EQ(back.output.vtk, c.output.vtk);
}

TEST(ConfigTest, errors_name_file_line_and_key) {
  EXPECT_EQ(error_of("name = \"x\"\n[model]\nsedes = \"s.csv\"\n").substr(0, 15), "/data/c.toml:3:");
  EXPECT_NE(error_of("[model]\nsedes = \"s.csv\"\n").find("unknown key 'sedes'"), std::string::npos);
  EXPECT_NE(error_of("[ema]\nreference_coils = [\"A\", \"B\"]\n").find("at least 3"),
            std::string::npos);
  EXPECT_NE(error_of("[output]\nskinning = \"xyz\"\n").find("is not one of lbs, dqs"), std::string::npos);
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
  EXPECT_DOUBLE_EQ(c.ik.targets.smooth_hz, 12.5);
  EXPECT_TRUE(c.output.vtk);
  EXPECT_EQ(c.output.vtk_every, 25);
  EXPECT_EQ(c.output.vtk_frames, (std::vector<std::int64_t>{0, 10, 400}));
  // Defaults: off, every frame, no list.
  const Config d = parse_config("", "/data/c.toml");
  EXPECT_DOUBLE_EQ(d.ik.targets.smooth_hz, 0.0);
  EXPECT_EQ(d.output.vtk_every, 1);
  EXPECT_TRUE(d.output.vtk_frames.empty());
  EXPECT_EQ(d.output.skinning, rig::SkinningMethod::lbs);
}

TEST(ConfigTest, new_keys_round_trip_through_to_toml) {
  Config c = parse_config(kConfig, "/data/c.toml");
  c.ik.targets.smooth_hz = 8.0;
  c.output.vtk_every = 7;
  c.output.vtk_frames = {3, 9};
  const Config back = parse_config(to_toml(c, "/data"), "/data/c.toml");
  EXPECT_DOUBLE_EQ(back.ik.targets.smooth_hz, 8.0);
  EXPECT_EQ(back.output.vtk_every, 7);
  EXPECT_EQ(back.output.vtk_frames, c.output.vtk_frames);
  c.output.vtk_frames.clear();
  EXPECT_TRUE(parse_config(to_toml(c, "/data"), "/data/c.toml").output.vtk_frames.empty());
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
  EXPECT_FALSE(parse_config("", "/data/c.toml").output.volume_correction);
  EXPECT_FALSE(parse_config(kConfig, "/data/c.toml").output.volume_correction);
  EXPECT_TRUE(parse_config("[output]\nvolume_correction = true\n", "/data/c.toml").output.volume_correction);
  Config c = parse_config(kConfig, "/data/c.toml");
  c.output.volume_correction = true;
  EXPECT_TRUE(parse_config(to_toml(c, "/data"), "/data/c.toml").output.volume_correction);
  Config off = c;
  off.output.volume_correction = false;
  EXPECT_FALSE(parse_config(to_toml(off, "/data"), "/data/c.toml").output.volume_correction);
  EXPECT_EQ(error_of("[output]\nvolume_correction = 1\n").substr(0, 15), "/data/c.toml:2:");
  EXPECT_NE(error_of("[output]\nvolume_correction = 1\n").find("must be true or false"),
            std::string::npos);
}

TEST(ConfigTest, every_library_option_has_a_key_and_round_trips) {
  const char* text = R"(
[ema]
head_reference = "mean"
max_rms = 20
check_ndi_status = false
valid_ndi_status = 7
smooth_order = 3
repair = false
[ik]
reference_samples = 4
weight = 2.5
min_stretch = 0.6
max_stretch = 1.7
tolerance_mm = 0.02
max_iterations = 40
goal_residual_mm = 1e-5
min_relative_improvement = 1e-10
initial_damping_mm = 2
max_step_angle_deg = 20
jaw_attach_weight = 0.5
orientation_weight_mm = 4
[jaw]
model = "hinge"
hinge_axis = [0, 0.9, 0.1]
[weights]
heat_constant = 2
tie_tolerance = 0.05
use_visibility = false
visibility_epsilon = 1e-6
min_distance = 1e-4
vertex_area = "barycentric"
prune_threshold = 0.02
max_influences = 3
[output]
anti_alias = false
anti_alias_fraction = 0.7
anti_alias_order = 6
volume_preserving = false
correction_inner_mm = 3
correction_outer_mm = 9
)";
  const Config c = parse_config(text, "/data/c.toml");
  const ema::PreprocessOptions& p = c.ema.preprocess;
  EXPECT_EQ(p.head.reference, ema::HeadReference::mean);
  EXPECT_EQ(p.bad_samples->max_rms, 20.0);
  EXPECT_FALSE(p.bad_samples->check_ndi_status);
  EXPECT_EQ(p.bad_samples->valid_ndi_status, 7);
  EXPECT_EQ(p.smooth.order, 3);
  EXPECT_FALSE(p.repair->interpolate);
  EXPECT_FALSE(p.resample.anti_alias);
  EXPECT_DOUBLE_EQ(p.resample.anti_alias_fraction, 0.7);
  EXPECT_EQ(p.resample.anti_alias_order, 6);
  const ik::TargetOptions& t = c.ik.targets;
  EXPECT_EQ(t.reference_frames, 4);
  EXPECT_DOUBLE_EQ(t.weight, 2.5);
  EXPECT_EQ(t.jaw_model, ik::JawModel::hinge);
  EXPECT_EQ(t.hinge_axis, Eigen::Vector3d(0, 0.9, 0.1));
  const ik::SolveOptions& s = c.ik.solve;
  EXPECT_DOUBLE_EQ(s.min_stretch, 0.6);
  EXPECT_DOUBLE_EQ(s.max_stretch, 1.7);
  EXPECT_DOUBLE_EQ(s.tolerance, 2e-5);
  EXPECT_EQ(s.max_iterations, 40);
  EXPECT_DOUBLE_EQ(s.goal_residual, 1e-8);
  EXPECT_DOUBLE_EQ(s.min_relative_improvement, 1e-10);
  EXPECT_DOUBLE_EQ(s.initial_damping, 2e-3);
  EXPECT_NEAR(s.max_step_angle, 20 * 3.14159265358979323846 / 180, 1e-15);
  EXPECT_DOUBLE_EQ(s.jaw_attach_weight, 0.5);
  EXPECT_DOUBLE_EQ(c.ik.orientation_weight_m, 4e-3);
  EXPECT_FALSE(s.preserve_volume);
  const rig::BoneHeatOptions& w = c.model.bone_heat;
  EXPECT_DOUBLE_EQ(w.heat_constant, 2.0);
  EXPECT_DOUBLE_EQ(w.tie_tolerance, 0.05);
  EXPECT_FALSE(w.use_visibility);
  EXPECT_DOUBLE_EQ(w.visibility_epsilon, 1e-6);
  EXPECT_DOUBLE_EQ(w.min_distance, 1e-4);
  EXPECT_EQ(w.vertex_area, rig::VertexArea::barycentric);
  EXPECT_DOUBLE_EQ(w.sparsify.prune_threshold, 0.02);
  EXPECT_EQ(w.sparsify.max_influences, 3);
  EXPECT_DOUBLE_EQ(c.output.correction.inner_radius_m, 3e-3);
  EXPECT_DOUBLE_EQ(c.output.correction.outer_radius_m, 9e-3);

  // Every key comes back from to_toml.
  const Config b = parse_config(to_toml(c, "/data"), "/data/c.toml");
  EXPECT_EQ(b.ema.preprocess.head.reference, p.head.reference);
  EXPECT_EQ(b.ema.preprocess.bad_samples->max_rms, p.bad_samples->max_rms);
  EXPECT_EQ(b.ema.preprocess.bad_samples->check_ndi_status, p.bad_samples->check_ndi_status);
  EXPECT_EQ(b.ema.preprocess.bad_samples->valid_ndi_status, p.bad_samples->valid_ndi_status);
  EXPECT_EQ(b.ema.preprocess.smooth.order, p.smooth.order);
  EXPECT_EQ(b.ema.preprocess.repair->interpolate, p.repair->interpolate);
  EXPECT_EQ(b.ema.preprocess.resample.anti_alias, p.resample.anti_alias);
  EXPECT_DOUBLE_EQ(b.ema.preprocess.resample.anti_alias_fraction, p.resample.anti_alias_fraction);
  EXPECT_EQ(b.ema.preprocess.resample.anti_alias_order, p.resample.anti_alias_order);
  EXPECT_EQ(b.ik.targets.reference_frames, t.reference_frames);
  EXPECT_DOUBLE_EQ(b.ik.targets.weight, t.weight);
  EXPECT_EQ(b.ik.targets.jaw_model, t.jaw_model);
  EXPECT_EQ(b.ik.targets.hinge_axis, t.hinge_axis);
  EXPECT_DOUBLE_EQ(b.ik.solve.min_stretch, s.min_stretch);
  EXPECT_DOUBLE_EQ(b.ik.solve.max_stretch, s.max_stretch);
  EXPECT_NEAR(b.ik.solve.tolerance, s.tolerance, 1e-18);
  EXPECT_EQ(b.ik.solve.max_iterations, s.max_iterations);
  EXPECT_NEAR(b.ik.solve.goal_residual, s.goal_residual, 1e-20);
  EXPECT_DOUBLE_EQ(b.ik.solve.min_relative_improvement, s.min_relative_improvement);
  EXPECT_NEAR(b.ik.solve.initial_damping, s.initial_damping, 1e-18);
  EXPECT_NEAR(b.ik.solve.max_step_angle, s.max_step_angle, 1e-15);
  EXPECT_DOUBLE_EQ(b.ik.solve.jaw_attach_weight, s.jaw_attach_weight);
  EXPECT_EQ(b.ik.solve.preserve_volume, s.preserve_volume);
  EXPECT_DOUBLE_EQ(b.model.bone_heat.heat_constant, w.heat_constant);
  EXPECT_DOUBLE_EQ(b.model.bone_heat.tie_tolerance, w.tie_tolerance);
  EXPECT_EQ(b.model.bone_heat.use_visibility, w.use_visibility);
  EXPECT_DOUBLE_EQ(b.model.bone_heat.visibility_epsilon, w.visibility_epsilon);
  EXPECT_DOUBLE_EQ(b.model.bone_heat.min_distance, w.min_distance);
  EXPECT_EQ(b.model.bone_heat.vertex_area, w.vertex_area);
  EXPECT_DOUBLE_EQ(b.model.bone_heat.sparsify.prune_threshold, w.sparsify.prune_threshold);
  EXPECT_EQ(b.model.bone_heat.sparsify.max_influences, w.sparsify.max_influences);
  EXPECT_NEAR(b.ik.orientation_weight_m, 4e-3, 1e-15);
  EXPECT_NEAR(b.output.correction.inner_radius_m, 3e-3, 1e-15);
  EXPECT_NEAR(b.output.correction.outer_radius_m, 9e-3, 1e-15);
}

TEST(ConfigTest, bad_choices_and_directions_name_the_line) {
  EXPECT_NE(error_of("[jaw]\nmodel = \"ball\"\n").find("not one of translation, hinge"), std::string::npos);
  EXPECT_EQ(error_of("[jaw]\nmodel = \"ball\"\n").substr(0, 15), "/data/c.toml:2:");
  EXPECT_NE(error_of("[jaw]\nhinge_axis = [0, 0, 0]\n").find("non-zero direction"), std::string::npos);
  EXPECT_NE(error_of("[jaw]\nhinge_axis = [0, 1]\n").find("array of 3 numbers"), std::string::npos);
  EXPECT_NE(error_of("[weights]\nvertex_area = \"cells\"\n").find("mixed, barycentric"), std::string::npos);
  EXPECT_NE(error_of("[ema]\nhead_reference = \"first\"\n").find("frame, mean"), std::string::npos);
  EXPECT_NE(error_of("[ik]\nmin_stretch = 1.5\nmax_stretch = 1.2\n").find("out of range"), std::string::npos);
  EXPECT_NE(error_of("[output]\ncorrection_inner_mm = 5\ncorrection_outer_mm = 4\n").find("larger"),
            std::string::npos);
  EXPECT_NE(error_of("[ema]\nformat = \"wav\"\n").find("auto"), std::string::npos);
}
