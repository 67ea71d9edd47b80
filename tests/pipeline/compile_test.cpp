// Tests of pipeline/compile: produce() (the in-memory Bundle), compile() (= produce + write),
// the analysis skinning method, the VTK series, target smoothing, the manifest and report.
#include "compare/volume.h"
#include "core/error.h"
#include "core/file_io.h"
#include "ema/filter.h"
#include "ema/read.h"
#include "ema/write.h"
#include "mesh/io.h"
#include "pipeline/bundle.h"
#include "pipeline/compile.h"
#include "pipeline/example.h"
#include "pipeline/reports.h"
#include "rig/skinning.h"
#include "viz/vtk_series.h"

#include "helpers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

using namespace artimate;
using namespace artimate::pipeline;
namespace fs = std::filesystem;

namespace {

/// A short example session (one folder per test; the example is deterministic).
Config small_example(const test::ScratchDir& tmp, double dropouts_per_s = 0.5) {
  ExampleOptions o;
  o.sentence = "Hello world.";
  o.tongue_vertices = 1500;
  o.dropouts_per_s = dropouts_per_s;
  write_example(tmp / "ex", o);
  Config c = read_config(tmp / "ex" / "artimate.toml");
  c.output.dir = tmp / "out";
  return c;
}

double max_distance(const PointTrajectories& a, const PointTrajectories& b, int points,
                    std::int64_t first_frame = 0, std::int64_t end_frame = -1) {
  double m = 0.0;
  const std::int64_t end = end_frame < 0 ? a.num_frames() : std::min(end_frame, a.num_frames());
  for (std::int64_t f = first_frame; f < end; ++f) {
    for (int c = 0; c < points; ++c) {
      if (a.is_valid(f, c) && b.is_valid(f, c)) {
        m = std::max(m, (a.position(f, c) - b.position(f, c)).norm());
      }
    }
  }
  return m;
}

std::string frame_name(const std::string& part, std::int64_t f) {
  char b[64];
  std::snprintf(b, sizeof b, "%s_%06lld.vtp", part.c_str(), static_cast<long long>(f));
  return b;
}

std::size_t count_role(const Bundle& b, CoilRole role) {
  return static_cast<std::size_t>(std::count_if(b.coils_info.begin(), b.coils_info.end(),
                                                [&](const CoilInfo& c) { return c.role == role; }));
}

double rest_volume(const Bundle& b) { return mesh::VolumeMeter(b.tongue())(b.tongue().vertices); }

} // namespace

TEST(CompileTest, produce_writes_nothing_and_compile_writes_what_it_produced) {
  test::ScratchDir tmp;
  const Config config = small_example(tmp);
  const Bundle b = produce(config);
  EXPECT_FALSE(fs::exists(tmp / "out"));

  const auto F = static_cast<std::size_t>(b.num_frames());
  ASSERT_GT(F, 100u);
  EXPECT_EQ(b.name, "default");
  ASSERT_EQ(b.model.parts.size(), config.model.parts.size());
  ASSERT_EQ(b.model.weights.size(), config.model.parts.size());
  for (std::size_t i = 0; i < config.model.parts.size(); ++i) {
    EXPECT_EQ(b.bindings[i], config.model.parts[i].binding);
    EXPECT_EQ(b.model.weights[i].has_value(), config.model.parts[i].binding != PartBinding::fixed);
  }
  ASSERT_GE(b.tongue_part, 0);
  EXPECT_EQ(b.bindings[static_cast<std::size_t>(b.tongue_part)], PartBinding::skinned);
  // Points: the tongue nodes (IK targets), the fixed node with a coil (TRoot), the jaw.
  const std::size_t T = count_role(b, CoilRole::tongue);
  ASSERT_EQ(count_role(b, CoilRole::fixed), 1u);
  ASSERT_EQ(count_role(b, CoilRole::jaw), 1u);
  EXPECT_EQ(count_role(b, CoilRole::reference), 3u);
  const std::vector<std::string>& names = b.virtual_coils.names();
  ASSERT_EQ(names.size(), T + 2);
  EXPECT_EQ(names[T], "TRoot");
  EXPECT_EQ(names.back(), "Jaw");
  EXPECT_EQ(b.virtual_coil_binding.rest.rows(), static_cast<Eigen::Index>(T + 1));
  for (const PointTrajectories* t : {&b.coils, &b.targets, &b.virtual_coils}) {
    ASSERT_EQ(static_cast<std::size_t>(t->num_frames()), F);
    EXPECT_EQ(t->names(), names);
    EXPECT_EQ(t->rate_hz(), b.frame_rate_hz());
    EXPECT_EQ(t->start_time_s(), b.model.animation.start_time_s);
  }
  ASSERT_TRUE(b.production);
  const ProductionRecord& r = *b.production;
  ASSERT_EQ(r.ik_residual_m.size(), F);
  EXPECT_EQ(r.ik_residual_m[0].size(), T);
  ASSERT_EQ(r.tongue_volumes_m3.size(), F);
  EXPECT_NEAR(r.tongue_volumes_m3[0] / rest_volume(b), 1.0, 0.05);
  EXPECT_TRUE(b.segmentation.has_value());
  // The tongue's shape frame: the plane fitted to the rest tongue (y = 0 for the
  // left–right symmetric default model) and the armature's long axis (forward, +x).
  EXPECT_NEAR(std::abs(b.tongue_frame.plane.normal.y()), 1.0, 1e-6);
  EXPECT_GT(b.tongue_frame.long_axis.x(), 0.9);

  // compile() = produce() + write: the bundle holds the same numbers.
  const CompileResult c = compile(config);
  EXPECT_EQ(c.bundle_dir, tmp / "out" / "default");
  EXPECT_EQ(report_json(c.bundle, false), report_json(b, false));
  EXPECT_EQ(nlohmann::json::parse(read_file(c.bundle_dir / "validation" / "report.json")),
            report_json(b, false));
  const ema::Recording vc = ema::read_recording(c.bundle_dir / "validation" / "virtual_coils.pos");
  ASSERT_EQ(vc.num_frames(), static_cast<std::int64_t>(F));
  ASSERT_EQ(vc.num_channels(), static_cast<int>(names.size()));
  double worst = 0.0;
  for (std::int64_t f = 0; f < vc.num_frames(); ++f) {
    for (int k = 0; k < vc.num_channels(); ++k) {
      worst = std::max(worst, (vc.position(f, k) - b.virtual_coils.position(f, k)).norm());
    }
  }
  EXPECT_LT(worst, 1e-6); // float32 millimetres in the file
  const auto manifest = nlohmann::json::parse(read_file(c.bundle_dir / "manifest.json"));
  EXPECT_EQ(manifest["format_version"], 2);
  EXPECT_EQ(manifest["num_frames"], F);
  EXPECT_EQ(manifest["skinning"]["exports"], "lbs");
  EXPECT_EQ(manifest["skinning"]["virtual_coils"], "lbs");
  EXPECT_TRUE(manifest["skinning"]["vtk"].is_null());
  EXPECT_EQ(manifest["tongue"]["part"], "tongue");
  EXPECT_EQ(manifest["parts"][b.tongue_part]["tongue"], true);
  EXPECT_FALSE(fs::exists(c.bundle_dir / "vtk"));
  EXPECT_NE(compile_summary(c).find("compiled default: "), std::string::npos);
}

TEST(CompileTest, a_loaded_bundle_equals_the_produced_one) {
  test::ScratchDir tmp;
  const CompileResult c = compile(small_example(tmp));
  const Bundle& p = c.bundle;
  const Bundle l = load_bundle(c.bundle_dir);
  EXPECT_FALSE(l.production.has_value());
  EXPECT_EQ(l.name, p.name);
  EXPECT_EQ(l.bindings, p.bindings);
  EXPECT_EQ(l.tongue_part, p.tongue_part);
  EXPECT_EQ(l.skinning, p.skinning);
  // The shape frame round-trips exactly (JSON doubles with 17 digits).
  EXPECT_EQ(l.tongue_frame.plane.point, p.tongue_frame.plane.point);
  EXPECT_EQ(l.tongue_frame.plane.normal, p.tongue_frame.plane.normal);
  EXPECT_EQ(l.tongue_frame.long_axis, p.tongue_frame.long_axis);
  ASSERT_EQ(l.coils_info.size(), p.coils_info.size());
  for (std::size_t i = 0; i < p.coils_info.size(); ++i) {
    EXPECT_EQ(l.coils_info[i].channel, p.coils_info[i].channel);
    EXPECT_EQ(l.coils_info[i].node, p.coils_info[i].node);
    EXPECT_EQ(l.coils_info[i].role, p.coils_info[i].role);
  }
  // The virtual coils' binding (the volume correction's anchors) is rebuilt the same way.
  EXPECT_EQ(l.virtual_coil_binding.rest, p.virtual_coil_binding.rest);
  ASSERT_EQ(l.virtual_coil_binding.anchors.size(), p.virtual_coil_binding.anchors.size());
  EXPECT_EQ(l.virtual_coils.names(), p.virtual_coils.names());
  EXPECT_LT(max_distance(l.virtual_coils, p.virtual_coils, p.virtual_coils.num_points()), 1e-6);
  EXPECT_EQ(l.num_frames(), p.num_frames());
  EXPECT_EQ(l.audio, c.bundle_dir / "audio.wav");
}

TEST(CompileTest, virtual_coils_and_volume_use_the_chosen_skinning_and_exports_stay_lbs) {
  test::ScratchDir tmp;
  Config config = small_example(tmp);
  const Bundle lbs = produce(config);
  config.output.skinning = rig::SkinningMethod::dqs;
  const Bundle dqs = produce(config);
  EXPECT_EQ(lbs.skinning, rig::SkinningMethod::lbs);
  EXPECT_EQ(dqs.skinning, rig::SkinningMethod::dqs);

  // IK does not depend on the analysis method: the exported animation is the same.
  const auto F = static_cast<std::size_t>(lbs.num_frames());
  ASSERT_EQ(static_cast<std::size_t>(dqs.num_frames()), F);
  for (std::size_t f = 0; f < F; f += 17) {
    for (std::size_t k = 0; k < lbs.model.animation.frames[f].bones.size(); ++k) {
      EXPECT_EQ(lbs.model.animation.frames[f].bones[k].head, dqs.model.animation.frames[f].bones[k].head);
    }
  }
  // Independent recomputation of the virtual coils and the volume with each method.
  const mesh::SurfaceMesh& tongue = dqs.tongue();
  const mesh::VolumeMeter volume(tongue);
  const std::size_t T = count_role(dqs, CoilRole::tongue);
  double lbs_vs_dqs = 0.0;
  for (std::size_t f = 0; f < F; f += 9) {
    const rig::Pose& pose = dqs.model.animation.frames[f];
    for (const Bundle* b : {&lbs, &dqs}) {
      rig::SkinningOptions so;
      so.method = b->skinning;
      const Eigen::MatrixX3d vc = rig::skin_vertices(b->virtual_coil_binding.rest, b->virtual_coil_binding.weights,
                                                     b->model.armature, pose, so);
      for (std::size_t k = 0; k < T; ++k) {
        EXPECT_LT((vc.row(static_cast<Eigen::Index>(k)).transpose() -
                   b->virtual_coils.position(static_cast<std::int64_t>(f), static_cast<int>(k)))
                      .norm(),
                  1e-12);
      }
      const Eigen::MatrixX3d posed = rig::skin_vertices(
          tongue.vertices, *b->model.weights[static_cast<std::size_t>(b->tongue_part)], b->model.armature, pose, so);
      EXPECT_NEAR(volume(posed), b->production->tongue_volumes_m3[f], 1e-15);
    }
    lbs_vs_dqs = std::max(lbs_vs_dqs, std::abs(lbs.production->tongue_volumes_m3[f] -
                                               dqs.production->tongue_volumes_m3[f]));
  }
  EXPECT_GT(lbs_vs_dqs, 0.0); // the methods differ where weights blend
  const nlohmann::json report = report_json(dqs, false);
  EXPECT_EQ(report["skinning"]["exports"], "lbs");
  EXPECT_EQ(report["skinning"]["model.glb"], "lbs");
  EXPECT_EQ(report["skinning"]["virtual_coils"], "dqs");
  EXPECT_EQ(report["skinning"]["tongue_volume"], "dqs");
  EXPECT_EQ(manifest_json(dqs, {}, false)["options"]["skinning"], "dqs");
  EXPECT_EQ(report["tongue_volume"]["method"], "surface (divergence theorem), dqs");
}

TEST(CompileTest, skinning_methods_are_parsed_by_name) {
  EXPECT_EQ(rig::parse_skinning_method("dqs"), rig::SkinningMethod::dqs);
  EXPECT_EQ(rig::parse_skinning_method("lbs"), rig::SkinningMethod::lbs);
  try {
    rig::parse_skinning_method("quaternion");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'quaternion'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("lbs"), std::string::npos) << e.what();
  }
  EXPECT_THROW(rig::parse_skinning_method("LBS"), InputError);
}

TEST(CompileTest, vtk_series_holds_every_chosen_frame_of_every_part) {
  test::ScratchDir tmp;
  Config config = small_example(tmp);
  config.output.vtk = true;
  config.output.vtk_every = 40;
  config.output.skinning = rig::SkinningMethod::dqs;
  const CompileResult r = compile(config);
  const Bundle& b = r.bundle;
  const fs::path vtk = r.bundle_dir / "vtk";

  std::vector<viz::PvdEntry> expected;
  std::size_t vtp_files = 0;
  for (std::int64_t f = 0; f < b.num_frames(); f += 40) {
    for (std::size_t i = 0; i < b.model.parts.size(); ++i) {
      const std::string file = frame_name(b.model.parts[i].name, f);
      EXPECT_TRUE(fs::is_regular_file(vtk / file)) << file;
      expected.push_back({b.time_s(f), static_cast<int>(i), b.model.parts[i].name, file});
      ++vtp_files;
    }
  }
  EXPECT_FALSE(fs::exists(vtk / frame_name("tongue", 1)));
  std::size_t on_disk = 0;
  for (const auto& e : fs::directory_iterator(vtk)) {
    on_disk += e.path().extension() == ".vtp" ? 1 : 0;
  }
  EXPECT_EQ(on_disk, vtp_files);
  EXPECT_EQ(read_file(vtk / "model.pvd"), viz::pvd_text(expected));

  // The tongue of frame 80, read back by VTK through mesh::read_mesh (millimetres), is the
  // DQS-skinned rest tongue; the fixed parts stay at rest.
  mesh::ReadMeshOptions ro;
  ro.unit = LengthUnit::millimetre;
  const auto t = static_cast<std::size_t>(b.tongue_part);
  rig::SkinningOptions so;
  so.method = rig::SkinningMethod::dqs;
  const Eigen::MatrixX3d posed = rig::skin_vertices(b.model.parts[t].vertices, *b.model.weights[t],
                                                    b.model.armature, b.model.animation.frames[80], so);
  const mesh::SurfaceMesh back = mesh::read_mesh(vtk / frame_name("tongue", 80), ro).mesh;
  ASSERT_EQ(back.num_vertices(), posed.rows());
  EXPECT_LT((back.vertices - posed).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_EQ(back.faces, b.model.parts[t].faces);
  for (std::size_t i = 0; i < b.model.parts.size(); ++i) {
    if (b.bindings[i] == PartBinding::fixed) {
      const mesh::SurfaceMesh m = mesh::read_mesh(vtk / frame_name(b.model.parts[i].name, 80), ro).mesh;
      EXPECT_LT((m.vertices - b.model.parts[i].vertices).cwiseAbs().maxCoeff(), 1e-7);
    }
  }
  // Point-data arrays by name (the XML header before the appended data).
  const std::string tongue_file = read_file(vtk / frame_name("tongue", 80));
  for (const char* name : {"displacement_mm", "asymmetry_mm", "groove_depth_mm", "mean_curvature",
                           "displacement_vector_mm"}) {
    EXPECT_NE(tongue_file.find("Name=\"" + std::string(name) + "\""), std::string::npos) << name;
  }
  const std::string maxilla_file = read_file(vtk / frame_name("maxilla", 80));
  EXPECT_NE(maxilla_file.find("Name=\"displacement_mm\""), std::string::npos);
  EXPECT_EQ(maxilla_file.find("Name=\"asymmetry_mm\""), std::string::npos);

  const auto manifest = nlohmann::json::parse(read_file(r.bundle_dir / "manifest.json"));
  EXPECT_EQ(manifest["skinning"]["vtk"], "dqs");
  EXPECT_EQ(manifest["options"]["vtk_every"], 40);
  std::size_t listed = 0;
  for (const auto& f : manifest["files"]) {
    listed += f.get<std::string>().rfind("vtk/", 0) == 0 ? 1 : 0;
  }
  EXPECT_EQ(listed, vtp_files + 1); // and model.pvd
}

TEST(CompileTest, vtk_frames_limit_the_series_and_are_checked) {
  test::ScratchDir tmp;
  Config config = small_example(tmp);
  config.output.vtk = true;
  config.output.vtk_frames = {5, 0, 5};
  const CompileResult r = compile(config);
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(r.bundle_dir / "vtk")) {
    n += e.path().extension() == ".vtp" ? 1 : 0;
  }
  EXPECT_EQ(n, 2 * config.model.parts.size());
  EXPECT_TRUE(fs::exists(r.bundle_dir / "vtk" / frame_name("tongue", 0)));
  EXPECT_TRUE(fs::exists(r.bundle_dir / "vtk" / frame_name("upper_teeth", 5)));

  // A frame past the end: an error naming the key, before anything is written.
  const std::int64_t F = r.bundle.num_frames();
  config.output.vtk_frames = {0, F};
  config.output.dir = tmp / "out2";
  try {
    compile(config);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("output.vtk_frames lists frame " + std::to_string(F)), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(tmp / "out2"));
  config.output.vtk_frames.clear();
  config.output.vtk_every = 0;
  EXPECT_THROW(produce(config), InputError);
  EXPECT_THROW(vtk_output(config, 10), InputError);
}

TEST(CompileTest, target_smoothing_removes_injected_high_frequency_noise) {
  test::ScratchDir tmp;
  Config config = small_example(tmp, 0.0); // no dropouts: one run per coil
  config.ema.preprocess.smooth_hz = 0.0;   // no coil smoothing either: only the targets'
  // Inject 0.5 mm at 100 Hz (rate 250 Hz) into every tongue coil; the clean copy goes
  // through the same reader and writer so both have the same float32 rounding.
  ema::Recording clean = ema::read_recording(config.ema.file);
  ema::Recording noisy = clean;
  const double rate = clean.sample_rate_hz();
  ASSERT_DOUBLE_EQ(rate, 250.0);
  const double f_noise = 100.0, amplitude = 0.5e-3;
  for (int c = 0; c < clean.num_channels(); ++c) {
    const std::string& name = clean.channel_names()[static_cast<std::size_t>(c)];
    if (name.rfind("T", 0) != 0) {
      continue; // tongue coils only (TTipC, TMidC, ...); not the jaw or the references
    }
    for (std::int64_t f = 0; f < clean.num_frames(); ++f) {
      // sin(0) = 0 at the reference frame, so the coils' reference positions are unchanged.
      const double s = amplitude * std::sin(2 * M_PI * f_noise * double(f) / rate);
      noisy.position(f, c) += Eigen::Vector3d(s, -s, 0.5 * s);
    }
  }
  ema::write_recording(clean, tmp / "clean.pos");
  ema::write_recording(noisy, tmp / "noisy.pos");

  auto run = [&](const char* file, double cutoff_hz) {
    Config c = config;
    c.ema.file = tmp / file;
    c.ik.targets.smooth_hz = cutoff_hz;
    return produce(c);
  };
  const Bundle clean_raw = run("clean.pos", 0.0);
  const Bundle noisy_raw = run("noisy.pos", 0.0);
  const Bundle clean_smooth = run("clean.pos", 20.0);
  const Bundle noisy_smooth = run("noisy.pos", 20.0);
  const int n = static_cast<int>(count_role(clean_raw, CoilRole::tongue));
  const std::int64_t F = clean_raw.targets.num_frames();
  // 0.2 s at each end: the padding's transient decays there (the slowest pole of an order-5
  // Butterworth at 20 Hz loses a factor e every 26 ms).
  const std::int64_t edge = 50;

  // Without smoothing the noise reaches the targets at full amplitude (|s|·1.5 at the
  // samples where sin(0.8πk) = ±0.951)...
  const double raw = max_distance(noisy_raw.targets, clean_raw.targets, n);
  EXPECT_GT(raw, 0.9 * 0.951 * 1.5 * amplitude);
  // ...with a 20 Hz cutoff it is gone: filtfilt's gain at 100 Hz is |H|² ≈ 1e-22, so away
  // from the ends the smoothed noisy targets equal the smoothed clean ones to within what is
  // left of the edge transients (measured: under 0.2 % of the noise).
  const double smoothed = max_distance(noisy_smooth.targets, clean_smooth.targets, n, edge, F - edge);
  const std::complex<double> h = ema::butterworth_lowpass(5, 20.0, rate).response(f_noise);
  EXPECT_LT(std::norm(h), 1e-10);
  EXPECT_LT(smoothed, 1e-2 * raw);
  // The speech movement itself (below 20 Hz) survives.
  EXPECT_LT(max_distance(clean_smooth.targets, clean_raw.targets, n, edge, F - edge), 0.5e-3);
  // The jaw had no noise and its point follows the (smoothed) jaw motion.
  const int all = clean_raw.targets.num_points();
  EXPECT_LT(max_distance(noisy_smooth.targets, clean_smooth.targets, all, edge, F - edge), 1e-2 * raw);
  // The measured coils are reported unsmoothed.
  EXPECT_GT(max_distance(noisy_smooth.coils, clean_smooth.coils, n), 0.9 * 0.951 * 1.5 * amplitude);
  EXPECT_EQ(report_json(noisy_smooth, false)["ik"]["target_smoothing"]["cutoff_hz"], 20.0);
  EXPECT_EQ(manifest_json(noisy_smooth, {}, false)["options"]["target_smooth_hz"], 20.0);
  EXPECT_TRUE(report_json(noisy_raw, false)["ik"].count("target_smoothing") == 0);
}

TEST(CompileTest, target_smoothing_cutoff_must_be_below_nyquist) {
  test::ScratchDir tmp;
  Config config = small_example(tmp);
  config.ik.targets.smooth_hz = 125.0; // the output rate is 250 Hz
  try {
    produce(config);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ik.target_smooth_hz = 125"), std::string::npos) << e.what();
  }
  config.ik.targets.smooth_hz = -1.0;
  EXPECT_THROW(produce(config), InputError);
}

TEST(CompileTest, refuses_an_existing_bundle_before_any_work) {
  test::ScratchDir tmp;
  Config config = small_example(tmp);
  fs::create_directories(tmp / "out" / "default");
  write_file_atomic(tmp / "out" / "default" / "mine.txt", std::string("keep"));
  config.ema.file = tmp / "no-such.pos"; // would fail later; the folder check comes first
  try {
    compile(config);
    FAIL() << "no error";
  } catch (const OutputExistsError& e) {
    EXPECT_EQ(e.path(), tmp / "out" / "default");
    EXPECT_NE(std::string(e.what()).find("already exists"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read_file(tmp / "out" / "default" / "mine.txt"), "keep");
}

TEST(CompileTest, manifest_records_the_animation_start_time) {
  // An EST track keeps time stamps: start the recording at 1.25 s.
  test::ScratchDir tmp;
  Config config = small_example(tmp);
  ema::Recording rec = ema::read_recording(config.ema.file);
  rec.set_time_origin_s(1.25);
  ema::write_recording(rec, tmp / "late.ema");
  config.ema.file = tmp / "late.ema";
  config.ema.format.reset();
  config.media.segmentation.clear(); // its labels are on the original clock
  const CompileResult r = compile(config);
  const auto manifest = nlohmann::json::parse(read_file(r.bundle_dir / "manifest.json"));
  EXPECT_NEAR(manifest["start_time_s"].get<double>(), 1.25, 1e-6);
  EXPECT_NEAR(manifest["animation"]["start_time_s"].get<double>(), 1.25, 1e-6);
  EXPECT_EQ(manifest["animation"]["num_frames"], manifest["num_frames"]);
  EXPECT_NEAR(report_json(r.bundle, false)["start_time_s"].get<double>(), 1.25, 1e-6);
  const ema::Recording targets = ema::read_recording(r.bundle_dir / "validation" / "targets.pos");
  EXPECT_GT(targets.num_frames(), 0);
  EXPECT_NEAR(r.bundle.targets.start_time_s(), 1.25, 1e-6);
}

TEST(CompileTest, write_vtk_series_checks_its_inputs_and_names_files_safely) {
  test::ScratchDir tmp;
  Bundle b = produce(small_example(tmp));
  fs::create_directories(tmp / "vtk");
  VtkOutput o;
  o.frames = {b.num_frames()};
  EXPECT_THROW(write_vtk_series(b, o, tmp / "vtk"), InputError);
  EXPECT_TRUE(fs::is_empty(tmp / "vtk")); // nothing written on failure
  // A part name that is not a plain file name cannot leave vtk/.
  o.frames = {0};
  b.model.parts[3].name = "../upper jaw";
  const std::vector<std::string> files = write_vtk_series(b, o, tmp / "vtk");
  ASSERT_EQ(files.size(), b.model.parts.size() + 1);
  EXPECT_EQ(files[3], "___upper_jaw_000000.vtp");
  EXPECT_EQ(files.back(), "model.pvd");
  EXPECT_TRUE(fs::is_regular_file(tmp / "vtk" / "___upper_jaw_000000.vtp"));
  EXPECT_NE(read_file(tmp / "vtk" / "model.pvd").find("name=\"../upper jaw\""), std::string::npos);
}

// ---- the jaw's coil -------------------------------------------------------------------

TEST(CompileTest, the_jaw_seed_is_mapped_to_its_coil_like_every_other_node) {
  // MOCHA names the lower-incisor coil "li": map the seed Jaw to it under [ema.node_coils].
  test::ScratchDir tmp;
  Config config = small_example(tmp);
  const Config original = config;
  ema::Recording rec = ema::read_recording(config.ema.file);
  rec.set_channel_name(rec.channel_index("Jaw"), "li");
  ema::write_recording(rec, tmp / "li.pos");
  config.ema.file = tmp / "li.pos";
  config.ema.jaw_coil = "li";
  EXPECT_THROW(produce(config), InputError); // no seed "li", no mapping
  try {
    produce(config);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("Jaw = \"li\""), std::string::npos) << e.what();
  }
  config.ema.node_coils["Jaw"] = "li";
  const Bundle b = produce(config);
  EXPECT_EQ(b.virtual_coils.names().back(), "Jaw");
  const auto jaw = std::find_if(b.coils_info.begin(), b.coils_info.end(),
                                [](const CoilInfo& c) { return c.role == CoilRole::jaw; });
  ASSERT_NE(jaw, b.coils_info.end());
  EXPECT_EQ(jaw->channel, "li");
  EXPECT_EQ(jaw->node, "Jaw");
  // The same numbers as with the coil named after its seed.
  const Bundle named = produce(original);
  EXPECT_LT(max_distance(b.virtual_coils, named.virtual_coils, b.virtual_coils.num_points()), 1e-12);
}

// ---- fixed nodes ------------------------------------------------------------------------

TEST(CompileTest, a_fixed_node_with_a_coil_is_no_ik_target_and_is_reported_as_fixed) {
  test::ScratchDir tmp;
  const Config config = small_example(tmp);
  const Bundle b = produce(config);
  const std::size_t T = count_role(b, CoilRole::tongue);
  const std::vector<std::string>& names = b.virtual_coils.names();
  // TRoot (fixed=true in the default armature) has a coil but is not among the IK points.
  for (std::size_t k = 0; k < T; ++k) {
    EXPECT_NE(names[k], "TRoot");
  }
  EXPECT_EQ(names[T], "TRoot");
  for (const auto& row : b.production->ik_residual_m) {
    ASSERT_EQ(row.size(), T); // residuals only for the driven nodes
  }
  const nlohmann::json report = report_json(b, false);
  EXPECT_EQ(report["ik"]["unreached_targets"], 0);
  // Fidelity tables list the driven coils and the jaw only; "fixed" has TRoot's virtual coil
  // against its measured coil, recomputed here from the trajectories.
  for (const char* table : {"virtual_vs_targets", "virtual_vs_coils"}) {
    for (const auto& c : report[table]["coils"]) {
      EXPECT_NE(c["name"], "TRoot") << table;
    }
  }
  const nlohmann::json& fixed = report["fixed"];
  ASSERT_TRUE(fixed.is_object());
  EXPECT_EQ(fixed["nodes"], nlohmann::json::array({"TRoot"}));
  double sum = 0.0;
  std::size_t n = 0;
  const int k = static_cast<int>(T);
  for (std::int64_t f = 0; f < b.coils.num_frames(); ++f) {
    if (b.coils.is_valid(f, k)) {
      sum += (b.coils.position(f, k) - b.virtual_coils.position(f, k)).squaredNorm();
      ++n;
    }
  }
  ASSERT_GT(n, 0u);
  const nlohmann::json& c = fixed["virtual_vs_coils"]["coils"][0];
  EXPECT_EQ(c["name"], "TRoot");
  EXPECT_NEAR(c["rmse_mm"].get<double>(), std::sqrt(sum / double(n)) * 1e3, 1e-9);
  const std::string summary = compile_summary(compile(config));
  EXPECT_NE(summary.find("fixed (not driven): TRoot"), std::string::npos) << summary;
  EXPECT_NE(summary.find(" 0 unreached target samples"), std::string::npos) << summary;
}

// ---- volume correction ------------------------------------------------------------------

namespace {

/// RMSE (mm) of the driven virtual coils (tongue points and the jaw) against the targets.
double driven_rmse_mm(const Bundle& b) {
  const std::size_t T = count_role(b, CoilRole::tongue), fixed = count_role(b, CoilRole::fixed);
  double sum = 0.0;
  std::size_t n = 0;
  for (std::int64_t f = 0; f < b.targets.num_frames(); ++f) {
    for (int c = 0; c < b.targets.num_points(); ++c) {
      const bool is_fixed = c >= static_cast<int>(T) && c < static_cast<int>(T + fixed);
      if (!is_fixed && b.targets.is_valid(f, c) && b.virtual_coils.is_valid(f, c)) {
        sum += (b.targets.position(f, c) - b.virtual_coils.position(f, c)).squaredNorm();
        ++n;
      }
    }
  }
  return std::sqrt(sum / double(n)) * 1e3;
}

/// Σ_k w_k(f) · D_k over the tongue's morph targets.
Eigen::MatrixX3d morph_sum(const Bundle& b, std::size_t f) {
  Eigen::MatrixX3d m = Eigen::MatrixX3d::Zero(b.tongue().num_vertices(), 3);
  for (const auto& mt : b.model.morph_targets) {
    m += mt.weights[f] * mt.displacements;
  }
  return m;
}

} // namespace

TEST(CompileTest, volume_correction_holds_the_volume_within_1_percent_at_0_1_mm_rmse_cost) {
  // The embedded default, as `artimate compile` generates it.
  test::ScratchDir tmp;
  write_example(tmp / "ex", {});
  Config config = read_config(tmp / "ex" / "artimate.toml");
  config.output.dir = tmp / "out";
  EXPECT_FALSE(config.output.volume_correction); // off by default
  const Bundle plain = produce(config);
  config.output.volume_correction = true;
  const Bundle b = produce(config);
  ASSERT_EQ(b.model.morph_targets.size(), 2u);
  const auto F = static_cast<std::size_t>(b.num_frames());
  const double v0 = rest_volume(b);

  // Uncorrected LBS loses more than 1 % somewhere (the test bites); corrected, no frame does.
  double plain_worst = 0.0, worst = 0.0;
  for (std::size_t f = 0; f < F; ++f) {
    plain_worst = std::max(plain_worst, std::abs(plain.production->tongue_volumes_m3[f] / v0 - 1));
    worst = std::max(worst, std::abs(b.production->tongue_volumes_m3[f] / v0 - 1));
  }
  EXPECT_GT(plain_worst, 0.01);
  EXPECT_LE(worst, 0.01);
  EXPECT_LT(worst, 1e-9);

  // The export: two morph targets ±s·D on the tongue, weights in [0, 1]; LBS of
  // rest + Σ w·D (what glTF players evaluate) holds the rest volume.
  const auto t = static_cast<std::size_t>(b.tongue_part);
  const mesh::VolumeMeter volume(b.model.parts[t]);
  for (const auto& mt : b.model.morph_targets) {
    EXPECT_EQ(mt.part, b.tongue_part);
    ASSERT_EQ(mt.weights.size(), F);
  }
  EXPECT_EQ(b.model.morph_targets[0].displacements, -b.model.morph_targets[1].displacements);
  for (std::size_t f = 0; f < F; f += 13) {
    for (const auto& mt : b.model.morph_targets) {
      EXPECT_GE(mt.weights[f], 0.0);
      EXPECT_LE(mt.weights[f], 1.0);
    }
    const Eigen::MatrixX3d exported = rig::skin_vertices(b.model.parts[t].vertices + morph_sum(b, f),
                                                         *b.model.weights[t], b.model.armature,
                                                         b.model.animation.frames[f]);
    EXPECT_NEAR(volume(exported) / v0, 1.0, 1e-9) << "frame " << f;
  }

  // Virtual-coil RMSE against the targets grows by at most 0.1 mm.
  const double growth = driven_rmse_mm(b) - driven_rmse_mm(plain);
  EXPECT_LE(growth, 0.1);
  const nlohmann::json vc = report_json(b, false)["volume_correction"];
  EXPECT_NEAR(vc["virtual_vs_targets_rmse_mm"]["growth"].get<double>(), growth, 1e-9);
  // The IK and hence the exported animation do not change.
  EXPECT_TRUE(plain.model.animation.frames[F / 2].bones[0].head.isApprox(
      b.model.animation.frames[F / 2].bones[0].head, 0.0));
  EXPECT_EQ(vc["solved"]["frames_not_converged"], 0);
  EXPECT_GT(vc["solved"]["max_abs_alpha_mm"].get<double>(), 0.0);
  EXPECT_NEAR(vc["analysis"]["ratio_before"]["min"].get<double>(),
              plain.production->validation.tongue_volume->min_ratio, 1e-12);
  EXPECT_NEAR(vc["analysis"]["ratio_after"]["min"].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(vc["analysis"]["ratio_after"]["max"].get<double>(), 1.0, 1e-9);
  const nlohmann::json manifest = manifest_json(b, {}, false);
  EXPECT_EQ(manifest["skinning"]["model.dae"], "lbs, uncorrected");
  EXPECT_EQ(manifest["skinning"]["virtual_coils"], "lbs, volume-corrected");
  EXPECT_EQ(manifest["options"]["volume_correction"], true);
  EXPECT_EQ(report_json(plain, false)["volume_correction"]["enabled"], false);
}

TEST(CompileTest, volume_corrected_vtk_and_glb_carry_the_corrected_tongue) {
  test::ScratchDir tmp;
  Config config = small_example(tmp);
  config.output.volume_correction = true;
  config.output.vtk = true;
  config.output.vtk_frames = {0, 120};
  config.output.skinning = rig::SkinningMethod::dqs;
  const CompileResult r = compile(config);
  const Bundle& b = r.bundle;
  const auto t = static_cast<std::size_t>(b.tongue_part);
  // DQS analysis of the exported morph targets: skin(rest) + Σ w (skin(rest + D_k) − skin(rest)).
  rig::SkinningOptions dqs;
  dqs.method = rig::SkinningMethod::dqs;
  const rig::Pose& pose = b.model.animation.frames[120];
  const Eigen::MatrixX3d a = rig::skin_vertices(b.model.parts[t].vertices, *b.model.weights[t], b.model.armature, pose, dqs);
  Eigen::MatrixX3d expected = a;
  for (const auto& mt : b.model.morph_targets) {
    if (mt.weights[120] != 0.0) {
      expected += mt.weights[120] * (rig::skin_vertices(b.model.parts[t].vertices + mt.displacements,
                                                        *b.model.weights[t], b.model.armature, pose, dqs) - a);
    }
  }
  mesh::ReadMeshOptions ro;
  ro.unit = LengthUnit::millimetre;
  const mesh::SurfaceMesh back = mesh::read_mesh(r.bundle_dir / "vtk" / frame_name("tongue", 120), ro).mesh;
  ASSERT_EQ(back.num_vertices(), expected.rows());
  EXPECT_LT((back.vertices - expected).cwiseAbs().maxCoeff(), 1e-7);
  // The α are solved under LBS (the exports' method): under DQS the volume is restored to
  // within the methods' difference, under LBS exactly.
  const mesh::VolumeMeter volume(b.model.parts[t]);
  const double v0 = rest_volume(b);
  EXPECT_NEAR(volume(back.vertices) / v0, 1.0, 5e-3);
  const Eigen::MatrixX3d lbs = rig::skin_vertices(b.model.parts[t].vertices + morph_sum(b, 120), *b.model.weights[t],
                                                  b.model.armature, pose);
  EXPECT_NEAR(volume(lbs) / v0, 1.0, 1e-9);
  const auto manifest = nlohmann::json::parse(read_file(r.bundle_dir / "manifest.json"));
  EXPECT_EQ(manifest["skinning"]["vtk"], "dqs, volume-corrected");
  EXPECT_EQ(report_json(b, true)["volume_correction"]["solved"]["skinning"], "lbs");
}
