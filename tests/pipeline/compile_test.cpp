// Tests of pipeline/compile: produce() (the in-memory production), compile() (= produce +
// bundle), the analysis skinning method, the VTK series, target smoothing and the manifest.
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
  c.out_dir = tmp / "out";
  return c;
}

double max_distance(const Trajectories& a, const Trajectories& b, std::size_t columns,
                    std::size_t first_frame = 0, std::size_t end_frame = ~std::size_t(0)) {
  double m = 0.0;
  for (std::size_t f = first_frame; f < std::min(end_frame, a.size()); ++f) {
    for (std::size_t c = 0; c < columns; ++c) {
      if (a[f][c].allFinite() && b[f][c].allFinite()) {
        m = std::max(m, (a[f][c] - b[f][c]).norm());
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

} // namespace

TEST(CompileTest, produce_writes_nothing_and_compile_writes_what_it_produced) {
  test::ScratchDir tmp;
  const Config config = small_example(tmp);
  const Production p = produce(config);
  EXPECT_FALSE(fs::exists(tmp / "out"));

  const std::size_t F = p.model.animation.frames.size();
  ASSERT_GT(F, 100u);
  EXPECT_EQ(p.name, "default");
  ASSERT_EQ(p.model.parts.size(), config.parts.size());
  ASSERT_EQ(p.model.weights.size(), config.parts.size());
  for (std::size_t i = 0; i < config.parts.size(); ++i) {
    EXPECT_EQ(p.part_bindings[i], config.parts[i].binding);
    EXPECT_EQ(p.model.weights[i].has_value(), config.parts[i].binding != PartBinding::fixed);
  }
  ASSERT_GE(p.tongue_part, 0);
  EXPECT_EQ(p.part_bindings[static_cast<std::size_t>(p.tongue_part)], PartBinding::skinned);
  // Columns: the tongue nodes (IK targets), the fixed node with a coil (TRoot), the jaw.
  ASSERT_EQ(p.num_fixed_coils, 1u);
  ASSERT_EQ(p.coil_names.size(), p.num_tongue_coils + p.num_fixed_coils + 1);
  EXPECT_EQ(p.coil_names[p.num_tongue_coils], "TRoot");
  EXPECT_EQ(p.coil_names.back(), "Jaw");
  EXPECT_EQ(p.coil_channels.back(), "Jaw");
  EXPECT_EQ(p.virtual_coil_rest.rows(),
            static_cast<Eigen::Index>(p.num_tongue_coils + p.num_fixed_coils));
  for (const Trajectories* t : {&p.coils, &p.targets, &p.virtual_coils}) {
    ASSERT_EQ(t->size(), F);
    for (const auto& row : *t) {
      ASSERT_EQ(row.size(), p.coil_names.size());
    }
  }
  ASSERT_EQ(p.ik_residuals_m.size(), F);
  ASSERT_EQ(p.ik_reached.size(), F);
  EXPECT_EQ(p.ik_residuals_m[0].size(), p.num_tongue_coils);
  ASSERT_EQ(p.frame_times_s.size(), F);
  ASSERT_EQ(p.tongue_volumes_m3.size(), F);
  const double rate = p.model.animation.frame_rate_hz;
  for (std::size_t f = 0; f < F; ++f) {
    EXPECT_DOUBLE_EQ(p.frame_times_s[f], p.model.animation.start_time_s + double(f) / rate);
  }
  EXPECT_NEAR(p.tongue_volumes_m3[0] / p.tongue_rest_volume_m3, 1.0, 0.05);
  EXPECT_TRUE(p.segmentation.has_value());
  EXPECT_EQ(p.manifest.count("files"), 0u);

  // compile() = produce() + write: the bundle holds the same numbers.
  const CompileResult r = compile(config);
  EXPECT_EQ(r.bundle, tmp / "out" / "default");
  EXPECT_EQ(r.report, p.report);
  const ema::Recording vc = ema::read_recording(r.bundle / "validation" / "virtual_coils.pos");
  ASSERT_EQ(vc.num_frames(), static_cast<std::int64_t>(F));
  ASSERT_EQ(vc.num_channels(), static_cast<int>(p.coil_names.size()));
  double worst = 0.0;
  for (std::size_t f = 0; f < F; ++f) {
    for (std::size_t c = 0; c < p.coil_names.size(); ++c) {
      worst = std::max(worst, (vc.position(static_cast<std::int64_t>(f), static_cast<int>(c)) -
                               p.virtual_coils[f][c]).norm());
    }
  }
  EXPECT_LT(worst, 1e-6); // float32 millimetres in the file
  const auto manifest = nlohmann::json::parse(read_file(r.bundle / "manifest.json"));
  EXPECT_EQ(manifest["num_frames"], F);
  EXPECT_EQ(manifest["skinning"]["exports"], "lbs");
  EXPECT_EQ(manifest["skinning"]["virtual_coils"], "lbs");
  EXPECT_TRUE(manifest["skinning"]["vtk"].is_null());
  EXPECT_FALSE(fs::exists(r.bundle / "vtk"));
}

TEST(CompileTest, virtual_coils_and_volume_use_the_chosen_skinning_and_exports_stay_lbs) {
  test::ScratchDir tmp;
  Config config = small_example(tmp);
  const Production lbs = produce(config);
  config.skinning = "dqs";
  const Production dqs = produce(config);
  EXPECT_EQ(lbs.skinning, rig::SkinningMethod::lbs);
  EXPECT_EQ(dqs.skinning, rig::SkinningMethod::dqs);

  // IK does not depend on the analysis method: the exported animation is the same.
  const std::size_t F = lbs.model.animation.frames.size();
  ASSERT_EQ(dqs.model.animation.frames.size(), F);
  for (std::size_t f = 0; f < F; f += 17) {
    for (std::size_t b = 0; b < lbs.model.animation.frames[f].bones.size(); ++b) {
      EXPECT_EQ(lbs.model.animation.frames[f].bones[b].head,
                dqs.model.animation.frames[f].bones[b].head);
    }
  }
  // Independent recomputation of the virtual coils and the volume with each method.
  const mesh::SurfaceMesh& tongue = dqs.model.parts[static_cast<std::size_t>(dqs.tongue_part)];
  const compare::VolumeMeter volume(tongue);
  double lbs_vs_dqs = 0.0;
  for (std::size_t f = 0; f < F; f += 9) {
    const rig::Pose& pose = dqs.model.animation.frames[f];
    for (const auto* p : {&lbs, &dqs}) {
      rig::SkinningOptions so;
      so.method = p->skinning;
      const Eigen::MatrixX3d vc =
          rig::skin_vertices(p->virtual_coil_rest, p->virtual_coil_weights, p->model.armature,
                             pose, so);
      for (std::size_t k = 0; k < p->num_tongue_coils; ++k) {
        EXPECT_LT((vc.row(static_cast<Eigen::Index>(k)).transpose() - p->virtual_coils[f][k]).norm(),
                  1e-12);
      }
      const Eigen::MatrixX3d posed = rig::skin_vertices(
          tongue.vertices, *p->model.weights[static_cast<std::size_t>(p->tongue_part)],
          p->model.armature, pose, so);
      EXPECT_NEAR(volume(posed), p->tongue_volumes_m3[f], 1e-15);
    }
    lbs_vs_dqs = std::max(lbs_vs_dqs, std::abs(lbs.tongue_volumes_m3[f] - dqs.tongue_volumes_m3[f]));
  }
  EXPECT_GT(lbs_vs_dqs, 0.0); // the methods differ where weights blend
  EXPECT_EQ(dqs.report["skinning"]["exports"], "lbs");
  EXPECT_EQ(dqs.report["skinning"]["model.glb"], "lbs");
  EXPECT_EQ(dqs.report["skinning"]["virtual_coils"], "dqs");
  EXPECT_EQ(dqs.report["skinning"]["tongue_volume"], "dqs");
  EXPECT_EQ(dqs.manifest["options"]["skinning"], "dqs");
  EXPECT_EQ(dqs.report["tongue_volume"]["method"], "surface (divergence theorem), dqs");
}

TEST(CompileTest, rejects_an_unknown_skinning_method_before_any_work) {
  test::ScratchDir tmp;
  Config config = small_example(tmp);
  config.skinning = "quaternion";
  const Config before = config;
  try {
    compile(config);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("artimate.toml"), std::string::npos) << m;
    EXPECT_NE(m.find("'quaternion'"), std::string::npos) << m;
    EXPECT_NE(m.find("lbs"), std::string::npos) << m;
  }
  EXPECT_THROW(produce(config), InputError);
  EXPECT_FALSE(fs::exists(tmp / "out"));
  EXPECT_EQ(config.skinning, before.skinning);
  EXPECT_THROW(parse_skinning_method("LBS", "x"), InputError);
  EXPECT_EQ(parse_skinning_method("dqs", "x"), rig::SkinningMethod::dqs);
}

TEST(CompileTest, vtk_series_holds_every_chosen_frame_of_every_part) {
  test::ScratchDir tmp;
  Config config = small_example(tmp);
  config.vtk = true;
  config.vtk_every = 40;
  config.skinning = "dqs";
  const Production p = produce(config);
  const CompileResult r = compile(config);
  const auto F = static_cast<std::int64_t>(p.model.animation.frames.size());
  const fs::path vtk = r.bundle / "vtk";

  std::vector<viz::PvdEntry> expected;
  std::size_t vtp_files = 0;
  for (std::int64_t f = 0; f < F; f += 40) {
    for (std::size_t i = 0; i < p.model.parts.size(); ++i) {
      const std::string file = frame_name(p.model.parts[i].name, f);
      EXPECT_TRUE(fs::is_regular_file(vtk / file)) << file;
      expected.push_back({p.frame_times_s[static_cast<std::size_t>(f)], static_cast<int>(i),
                          p.model.parts[i].name, file});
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
  // DQS-skinned rest tongue; the mandible follows the jaw; the maxilla stays at rest.
  mesh::ReadMeshOptions ro;
  ro.unit = LengthUnit::millimetre;
  const auto t = static_cast<std::size_t>(p.tongue_part);
  rig::SkinningOptions so;
  so.method = rig::SkinningMethod::dqs;
  const Eigen::MatrixX3d posed = rig::skin_vertices(
      p.model.parts[t].vertices, *p.model.weights[t], p.model.armature,
      p.model.animation.frames[80], so);
  const mesh::SurfaceMesh back = mesh::read_mesh(vtk / frame_name("tongue", 80), ro).mesh;
  ASSERT_EQ(back.num_vertices(), posed.rows());
  EXPECT_LT((back.vertices - posed).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_EQ(back.faces, p.model.parts[t].faces);
  for (std::size_t i = 0; i < p.model.parts.size(); ++i) {
    if (p.part_bindings[i] == PartBinding::fixed) {
      const mesh::SurfaceMesh m =
          mesh::read_mesh(vtk / frame_name(p.model.parts[i].name, 80), ro).mesh;
      EXPECT_LT((m.vertices - p.model.parts[i].vertices).cwiseAbs().maxCoeff(), 1e-7);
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

  const auto manifest = nlohmann::json::parse(read_file(r.bundle / "manifest.json"));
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
  config.vtk = true;
  config.vtk_frames = {5, 0, 5};
  const CompileResult r = compile(config);
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(r.bundle / "vtk")) {
    n += e.path().extension() == ".vtp" ? 1 : 0;
  }
  EXPECT_EQ(n, 2 * config.parts.size());
  EXPECT_TRUE(fs::exists(r.bundle / "vtk" / frame_name("tongue", 0)));
  EXPECT_TRUE(fs::exists(r.bundle / "vtk" / frame_name("upper_teeth", 5)));

  // A frame past the end: an error naming the key, before anything is written.
  const std::int64_t F = r.report["frames"].get<std::int64_t>();
  config.vtk_frames = {0, F};
  config.out_dir = tmp / "out2";
  try {
    compile(config);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("output.vtk_frames lists frame " + std::to_string(F)),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(tmp / "out2"));
  config.vtk_frames.clear();
  config.vtk_every = 0;
  EXPECT_THROW(produce(config), InputError);
}

TEST(CompileTest, target_smoothing_removes_injected_high_frequency_noise) {
  test::ScratchDir tmp;
  Config config = small_example(tmp, 0.0); // no dropouts: one run per coil
  config.smooth_hz = 0.0;                  // no coil smoothing either: only the targets'
  // Inject 0.5 mm at 100 Hz (rate 250 Hz) into every tongue coil; the clean copy goes
  // through the same reader and writer so both have the same float32 rounding.
  ema::Recording clean = ema::read_recording(config.ema_file);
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
    c.ema_file = tmp / file;
    c.target_smooth_hz = cutoff_hz;
    return produce(c);
  };
  const Production clean_raw = run("clean.pos", 0.0);
  const Production noisy_raw = run("noisy.pos", 0.0);
  const Production clean_smooth = run("clean.pos", 20.0);
  const Production noisy_smooth = run("noisy.pos", 20.0);
  const std::size_t n = clean_raw.num_tongue_coils;
  const std::size_t F = clean_raw.targets.size();
  // 0.2 s at each end: the padding's transient decays there (the slowest pole of an order-5
  // Butterworth at 20 Hz loses a factor e every 26 ms).
  const std::size_t edge = 50;

  // Without smoothing the noise reaches the targets at full amplitude (|s|·1.5 at the
  // samples where sin(0.8πk) = ±0.951)...
  const double raw = max_distance(noisy_raw.targets, clean_raw.targets, n);
  EXPECT_GT(raw, 0.9 * 0.951 * 1.5 * amplitude);
  // ...with a 20 Hz cutoff it is gone: filtfilt's gain at 100 Hz is |H|² ≈ 1e-22, so away
  // from the ends the smoothed noisy targets equal the smoothed clean ones to within what is
  // left of the edge transients (measured: under 0.2 % of the noise).
  const double smoothed =
      max_distance(noisy_smooth.targets, clean_smooth.targets, n, edge, F - edge);
  const std::complex<double> h = ema::butterworth_lowpass(5, 20.0, rate).response(f_noise);
  EXPECT_LT(std::norm(h), 1e-10);
  EXPECT_LT(smoothed, 1e-2 * raw);
  // The speech movement itself (below 20 Hz) survives: the smoothed clean targets stay
  // close to the raw clean ones.
  EXPECT_LT(max_distance(clean_smooth.targets, clean_raw.targets, n, edge, F - edge), 0.5e-3);
  // The jaw had no noise and its column follows the (smoothed) jaw motion.
  EXPECT_LT(max_distance(noisy_smooth.targets, clean_smooth.targets, n + 1, edge, F - edge),
            1e-2 * raw);
  // The measured coils are reported unsmoothed.
  EXPECT_GT(max_distance(noisy_smooth.coils, clean_smooth.coils, n), 0.9 * 0.951 * 1.5 * amplitude);
  EXPECT_EQ(noisy_smooth.report["ik"]["target_smoothing"]["cutoff_hz"], 20.0);
  EXPECT_EQ(noisy_smooth.manifest["options"]["target_smooth_hz"], 20.0);
  EXPECT_TRUE(noisy_raw.report["ik"].count("target_smoothing") == 0);
}

TEST(CompileTest, target_smoothing_cutoff_must_be_below_nyquist) {
  test::ScratchDir tmp;
  Config config = small_example(tmp);
  config.target_smooth_hz = 125.0; // the output rate is 250 Hz
  try {
    produce(config);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ik.target_smooth_hz = 125"), std::string::npos)
        << e.what();
  }
  config.target_smooth_hz = -1.0;
  EXPECT_THROW(produce(config), InputError);
}

TEST(CompileTest, refuses_an_existing_bundle_before_any_work) {
  test::ScratchDir tmp;
  Config config = small_example(tmp);
  fs::create_directories(tmp / "out" / "default");
  write_file_atomic(tmp / "out" / "default" / "mine.txt", std::string("keep"));
  config.ema_file = tmp / "no-such.pos"; // would fail later; the folder check comes first
  try {
    compile(config);
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("already exists (use --force"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(read_file(tmp / "out" / "default" / "mine.txt"), "keep");
}

TEST(CompileTest, manifest_records_the_animation_start_time) {
  // An EST track keeps time stamps: start the recording at 1.25 s.
  test::ScratchDir tmp;
  Config config = small_example(tmp);
  ema::Recording rec = ema::read_recording(config.ema_file);
  rec.set_time_origin_s(1.25);
  ema::write_recording(rec, tmp / "late.ema");
  config.ema_file = tmp / "late.ema";
  config.ema_format = "auto";
  config.segmentation.clear(); // its labels are on the original clock
  const CompileResult r = compile(config);
  const auto manifest = nlohmann::json::parse(read_file(r.bundle / "manifest.json"));
  EXPECT_NEAR(manifest["start_time_s"].get<double>(), 1.25, 1e-6);
  EXPECT_NEAR(manifest["animation"]["start_time_s"].get<double>(), 1.25, 1e-6);
  EXPECT_EQ(manifest["animation"]["num_frames"], manifest["num_frames"]);
  EXPECT_NEAR(r.report["start_time_s"].get<double>(), 1.25, 1e-6);
  const ema::Recording targets = ema::read_recording(r.bundle / "validation" / "targets.pos");
  EXPECT_GT(targets.num_frames(), 0);
}

TEST(CompileTest, write_vtk_series_checks_its_inputs_and_names_files_safely) {
  test::ScratchDir tmp;
  const Config config = small_example(tmp);
  Production p = produce(config);
  const auto F = static_cast<std::int64_t>(p.model.animation.frames.size());
  VtkSeriesOptions o;
  o.frame_times_s = p.frame_times_s;
  o.tongue_part = p.tongue_part;
  fs::create_directories(tmp / "vtk");
  o.frames = {F};
  EXPECT_THROW(write_vtk_series(p.model, o, tmp / "vtk"), InputError);
  o.frames = {0};
  o.frame_times_s.pop_back();
  EXPECT_THROW(write_vtk_series(p.model, o, tmp / "vtk"), InputError);
  EXPECT_TRUE(fs::is_empty(tmp / "vtk")); // nothing written on failure
  // A part name that is not a plain file name cannot leave vtk/.
  o.frame_times_s = p.frame_times_s;
  p.model.parts[3].name = "../upper jaw";
  const std::vector<std::string> files = write_vtk_series(p.model, o, tmp / "vtk");
  ASSERT_EQ(files.size(), p.model.parts.size() + 1);
  EXPECT_EQ(files[3], "___upper_jaw_000000.vtp");
  EXPECT_EQ(files.back(), "model.pvd");
  EXPECT_TRUE(fs::is_regular_file(tmp / "vtk" / "___upper_jaw_000000.vtp"));
  EXPECT_NE(read_file(tmp / "vtk" / "model.pvd").find("name=\"../upper jaw\""), std::string::npos);
}

// ---- fixed nodes ------------------------------------------------------------------------

TEST(CompileTest, a_fixed_node_with_a_coil_is_no_ik_target_and_is_reported_as_fixed) {
  test::ScratchDir tmp;
  const Config config = small_example(tmp);
  const Production p = produce(config);
  const std::size_t T = p.num_tongue_coils;
  // TRoot (fixed=true in the default armature) has a coil but is not among the IK columns.
  for (std::size_t k = 0; k < T; ++k) {
    EXPECT_NE(p.coil_names[k], "TRoot");
  }
  ASSERT_EQ(p.num_fixed_coils, 1u);
  EXPECT_EQ(p.coil_names[T], "TRoot");
  EXPECT_EQ(p.coil_channels[T], "TRoot");
  for (const auto& row : p.ik_residuals_m) {
    ASSERT_EQ(row.size(), T); // residuals only for the driven nodes
  }
  EXPECT_EQ(p.report["ik"]["unreached_targets"], 0);
  // Fidelity tables list the driven coils and the jaw only; "fixed" has TRoot's virtual coil
  // against its measured coil, recomputed here from the trajectories.
  for (const char* table : {"virtual_vs_targets", "virtual_vs_coils"}) {
    for (const auto& c : p.report[table]["coils"]) {
      EXPECT_NE(c["name"], "TRoot") << table;
    }
  }
  const nlohmann::json& fixed = p.report["fixed"];
  ASSERT_TRUE(fixed.is_object());
  EXPECT_EQ(fixed["nodes"], nlohmann::json::array({"TRoot"}));
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t f = 0; f < p.coils.size(); ++f) {
    if (p.coils[f][T].allFinite()) {
      sum += (p.coils[f][T] - p.virtual_coils[f][T]).squaredNorm();
      ++n;
    }
  }
  ASSERT_GT(n, 0u);
  const nlohmann::json& c = fixed["virtual_vs_coils"]["coils"][0];
  EXPECT_EQ(c["name"], "TRoot");
  EXPECT_NEAR(c["rmse_mm"].get<double>(), std::sqrt(sum / double(n)) * 1e3, 1e-9);
  const CompileResult r = compile(config);
  EXPECT_NE(r.summary.find("fixed (not driven): TRoot"), std::string::npos) << r.summary;
  EXPECT_NE(r.summary.find(" 0 unreached target samples"), std::string::npos) << r.summary;
}

// ---- volume correction ------------------------------------------------------------------

namespace {

/// RMSE (mm) of the driven virtual coils (IK columns and the jaw) against the targets.
double driven_rmse_mm(const Production& p) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t f = 0; f < p.targets.size(); ++f) {
    for (std::size_t c = 0; c < p.coil_names.size(); ++c) {
      const bool fixed = c >= p.num_tongue_coils && c < p.num_tongue_coils + p.num_fixed_coils;
      if (!fixed && p.targets[f][c].allFinite() && p.virtual_coils[f][c].allFinite()) {
        sum += (p.targets[f][c] - p.virtual_coils[f][c]).squaredNorm();
        ++n;
      }
    }
  }
  return std::sqrt(sum / double(n)) * 1e3;
}

} // namespace

TEST(CompileTest, volume_correction_holds_the_volume_within_1_percent_at_0_1_mm_rmse_cost) {
  // The embedded default, as `artimate compile` generates it.
  test::ScratchDir tmp;
  write_example(tmp / "ex", {});
  Config config = read_config(tmp / "ex" / "artimate.toml");
  config.out_dir = tmp / "out";
  EXPECT_FALSE(config.volume_correction); // off by default
  const Production plain = produce(config);
  config.volume_correction = true;
  const Production p = produce(config);
  ASSERT_TRUE(p.volume_corrected);
  const std::size_t F = p.model.animation.frames.size();
  ASSERT_EQ(p.tongue_volumes_m3.size(), F);

  // Uncorrected LBS loses more than 1 % somewhere (the test bites); corrected, no frame does.
  double plain_worst = 0.0, worst = 0.0;
  for (std::size_t f = 0; f < F; ++f) {
    plain_worst = std::max(plain_worst, std::abs(plain.tongue_volumes_m3[f] / plain.tongue_rest_volume_m3 - 1));
    worst = std::max(worst, std::abs(p.tongue_volumes_m3[f] / p.tongue_rest_volume_m3 - 1));
  }
  EXPECT_GT(plain_worst, 0.01);
  EXPECT_LE(worst, 0.01);
  EXPECT_LT(worst, 1e-9);
  // Recomputed independently from the skinned frames: skin(rest) + α (skin(rest + D) − skin(rest)).
  const auto t = static_cast<std::size_t>(p.tongue_part);
  const compare::VolumeMeter volume(p.model.parts[t]);
  for (std::size_t f = 0; f < F; f += 97) {
    const Eigen::MatrixX3d a = rig::skin_vertices(p.model.parts[t].vertices, *p.model.weights[t],
                                                  p.model.armature, p.model.animation.frames[f]);
    const Eigen::MatrixX3d b =
        rig::skin_vertices(p.model.parts[t].vertices + p.volume_correction_morph,
                           *p.model.weights[t], p.model.armature, p.model.animation.frames[f]);
    const Eigen::MatrixX3d c = a + p.volume_correction_alpha_m[f] * (b - a);
    EXPECT_NEAR(volume(c) / p.tongue_rest_volume_m3, 1.0, 1e-9) << "frame " << f;
  }

  // Virtual-coil RMSE against the targets grows by at most 0.1 mm.
  const double growth = driven_rmse_mm(p) - driven_rmse_mm(plain);
  EXPECT_LE(growth, 0.1);
  EXPECT_NEAR(p.report["volume_correction"]["virtual_vs_targets_rmse_mm"]["growth"].get<double>(),
              growth, 1e-9);
  // The IK and hence the exported animation do not change.
  ASSERT_EQ(plain.model.animation.frames.size(), F);
  EXPECT_TRUE(plain.model.animation.frames[F / 2].bones[0].head.isApprox(
      p.model.animation.frames[F / 2].bones[0].head, 0.0));

  const nlohmann::json& vc = p.report["volume_correction"];
  EXPECT_EQ(vc["analysis"]["frames_not_converged"], 0);
  EXPECT_GT(vc["analysis"]["max_abs_alpha_mm"].get<double>(), 0.0);
  EXPECT_NEAR(vc["analysis"]["ratio_before"]["min"].get<double>(),
              plain.validation.tongue_volume->min_ratio, 1e-12);
  EXPECT_NEAR(vc["analysis"]["ratio_after"]["min"].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(vc["analysis"]["ratio_after"]["max"].get<double>(), 1.0, 1e-9);
  EXPECT_EQ(p.manifest["skinning"]["model.dae"], "lbs, uncorrected");
  EXPECT_EQ(p.manifest["skinning"]["virtual_coils"], "lbs, volume-corrected");
  EXPECT_EQ(p.manifest["options"]["volume_correction"], true);
  EXPECT_EQ(plain.report["volume_correction"]["enabled"], false);

  // The export: two morph targets ±s·D on the tongue, weights in [0, 1] summing (signed)
  // to α·D; LBS of rest + α·D is the corrected analysis tongue (LBS is affine in the rest
  // position).
  ASSERT_EQ(p.model.morph_targets.size(), 2u);
  for (const auto& mt : p.model.morph_targets) {
    EXPECT_EQ(mt.part, p.tongue_part);
    ASSERT_EQ(mt.weights.size(), F);
  }
  double worst_d = 0.0;
  for (std::size_t f = 0; f < F; f += 13) {
    Eigen::MatrixX3d morph = Eigen::MatrixX3d::Zero(p.volume_correction_morph.rows(), 3);
    for (const auto& mt : p.model.morph_targets) {
      EXPECT_GE(mt.weights[f], 0.0);
      EXPECT_LE(mt.weights[f], 1.0);
      morph += mt.weights[f] * mt.displacements;
    }
    worst_d = std::max(worst_d, (morph - p.volume_correction_alpha_m[f] * p.volume_correction_morph)
                                    .cwiseAbs().maxCoeff());
    const Eigen::MatrixX3d exported = rig::skin_vertices(
        p.model.parts[t].vertices + morph, *p.model.weights[t], p.model.armature,
        p.model.animation.frames[f]);
    EXPECT_NEAR(volume(exported) / p.tongue_rest_volume_m3, 1.0, 1e-9) << "frame " << f;
  }
  EXPECT_LT(worst_d, 1e-15);
}

TEST(CompileTest, volume_corrected_vtk_and_glb_carry_the_corrected_tongue) {
  test::ScratchDir tmp;
  Config config = small_example(tmp);
  config.volume_correction = true;
  config.vtk = true;
  config.vtk_frames = {0, 120};
  config.skinning = "dqs";
  const Production p = produce(config);
  const CompileResult r = compile(config);
  const auto t = static_cast<std::size_t>(p.tongue_part);
  rig::SkinningOptions dqs;
  dqs.method = rig::SkinningMethod::dqs;
  const Eigen::MatrixX3d a = rig::skin_vertices(p.model.parts[t].vertices, *p.model.weights[t],
                                                p.model.armature, p.model.animation.frames[120], dqs);
  const Eigen::MatrixX3d b = rig::skin_vertices(p.model.parts[t].vertices + p.volume_correction_morph,
                                                *p.model.weights[t], p.model.armature,
                                                p.model.animation.frames[120], dqs);
  const Eigen::MatrixX3d expected = a + p.volume_correction_alpha_m[120] * (b - a);
  mesh::ReadMeshOptions ro;
  ro.unit = LengthUnit::millimetre;
  const mesh::SurfaceMesh back = mesh::read_mesh(r.bundle / "vtk" / frame_name("tongue", 120), ro).mesh;
  ASSERT_EQ(back.num_vertices(), expected.rows());
  EXPECT_LT((back.vertices - expected).cwiseAbs().maxCoeff(), 1e-7);
  const compare::VolumeMeter volume(p.model.parts[t]);
  EXPECT_NEAR(volume(back.vertices) / p.tongue_rest_volume_m3, 1.0, 1e-5);
  const auto manifest = nlohmann::json::parse(read_file(r.bundle / "manifest.json"));
  EXPECT_EQ(manifest["skinning"]["vtk"], "dqs, volume-corrected");
  // With DQS analysis, the exported α is solved again under LBS: the exported tongue holds
  // the volume under LBS too.
  const nlohmann::json& glb = r.report["volume_correction"]["model.glb"];
  ASSERT_TRUE(glb.is_object());
  EXPECT_EQ(glb["skinning"], "lbs");
  EXPECT_NEAR(glb["ratio_after"]["min"].get<double>(), 1.0, 1e-9);
  Eigen::MatrixX3d morphed = p.model.parts[t].vertices;
  for (const auto& mt : p.model.morph_targets) {
    morphed += mt.weights[120] * mt.displacements;
  }
  const Eigen::MatrixX3d lbs = rig::skin_vertices(morphed, *p.model.weights[t], p.model.armature,
                                                  p.model.animation.frames[120]);
  EXPECT_NEAR(volume(lbs) / p.tongue_rest_volume_m3, 1.0, 1e-9);
}
