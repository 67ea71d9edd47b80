#include "pipeline/example.h"

#include "core/error.h"
#include "core/file_io.h"
#include "data/default_model.h"
#include "ema/segmentation.h"
#include "synth/simulate.h"
#include "ema/write.h"
#include "synth/audio.h"
#include "synth/espeak.h"

namespace artimate::pipeline {

namespace fs = std::filesystem;

namespace {

// Bindings of the default parts: the tongue is skinned, the jaw parts follow the jaw and
// the maxilla with the upper teeth stays with the head.
PartBinding binding_of(const std::string& part) {
  if (part == "tongue") {
    return PartBinding::skinned;
  }
  if (part == "mandible" || part == "lower_teeth") {
    return PartBinding::jaw;
  }
  return PartBinding::fixed;
}

} // namespace

Config example_config(const fs::path& dir) {
  Config c;
  c.name = "default";
  c.source = dir / "artimate.toml";
  for (const char* part : {"tongue", "mandible", "lower_teeth", "maxilla", "upper_teeth"}) {
    c.model.parts.push_back({part, dir / (std::string(part) + ".obj"), binding_of(part)});
  }
  c.model.unit = LengthUnit::metre;
  c.model.seeds = dir / "seeds.csv";
  c.model.armature = dir / "armature.dot";
  c.ema.file = dir / "session.pos";
  c.ema.format = ema::Format::ag501_pos;
  c.ema.preprocess.reference_coils = {"RefNasion", "RefLeftMastoid", "RefRightMastoid"};
  c.ema.jaw_coil = "Jaw";
  c.ik.targets.reference_frame = 0;
  c.ema.preprocess.repair->interpolate = true;
  c.ema.preprocess.repair->max_gap_s = 0.2; // the simulated dropouts last up to 150 ms
  c.ema.preprocess.smooth_hz = 20.0;
  c.media.audio = dir / "session.wav";
  c.media.segmentation = dir / "session.lab";
  return c;
}

ExampleResult write_example(const fs::path& dir, const ExampleOptions& options,
                            const ProgressCallback& progress) {
  if (!(options.noise_mm >= 0.0 && options.noise_mm <= 10.0)) {
    throw InputError("example: noise " + std::to_string(options.noise_mm) +
                     " mm is out of range [0, 10]");
  }
  if (!(options.dropouts_per_s >= 0.0 && options.dropouts_per_s <= 20.0)) {
    throw InputError("example: dropouts per second " + std::to_string(options.dropouts_per_s) +
                     " out of range [0, 20]");
  }
  if (options.sentence.empty()) {
    throw InputError("example: the sentence is empty");
  }

  report(progress, "model", 0.0);
  model::ModelOptions model_options;
  model_options.tongue_vertices = options.tongue_vertices;
  const model::DefaultModel model = model::make_default_model(model_options);

  report(progress, "speech", 0.3);
  synth::SpeakOptions speak_options;
  speak_options.voice = options.voice;
  const synth::SpokenText spoken = synth::speak(options.sentence, speak_options);

  report(progress, "simulation", 0.5);
  std::vector<std::string> names;
  std::vector<Eigen::Vector3d> rest;
  for (const model::Seed& s : model.seeds) {
    names.push_back(s.name);
    rest.push_back(s.position);
  }
  const synth::CoilLayout layout = synth::make_coil_layout(names, rest);
  synth::SimulateOptions sim;
  sim.sample_rate_hz = options.sample_rate_hz;
  sim.noise_sigma_m = options.noise_mm * 1e-3;
  sim.seed = options.seed;
  sim.head_motion.enabled = options.head_motion;
  sim.dropouts.rate_per_s = options.dropouts_per_s;
  ema::Recording recording = synth::simulate(spoken.phones, layout, sim);
  recording.metadata()["header.Simulated"] = "true";
  recording.metadata()["header.Simulator"] = synth::kSimulatorName;
  recording.metadata()["header.Sentence"] = options.sentence;

  ema::Segmentation segmentation;
  ema::Tier tier;
  tier.name = "phones";
  for (const ema::Segment& p : spoken.phones) {
    tier.items.push_back({p.start_s, p.end_s, p.label});
  }
  segmentation.tiers.push_back(std::move(tier));
  segmentation.start_s = 0.0;
  segmentation.end_s = spoken.duration_s();

  ExampleResult result;
  result.num_frames = recording.num_frames();
  result.duration_s = recording.duration_s();
  result.num_phones = static_cast<int>(spoken.phones.size());
  result.num_channels = recording.num_channels();

  report(progress, "writing", 0.7);
  write_directory_atomic(
      dir,
      [&](const fs::path& tmp) {
        model::write_default_model(model, tmp);
        ema::write_recording(recording, tmp / "session.pos");
        ema::SegmentationWriteOptions lab;
        lab.format = ema::SegmentationFormat::xwaves_lab;
        ema::write_segmentation(segmentation, tmp / "session.lab", lab);
        synth::write_wav(tmp / "session.wav", spoken.samples, spoken.sample_rate_hz);
        // The configuration names files relative to its own folder, so it is written with
        // the final folder as base and stays valid after the rename.
        const Config config = example_config(dir);
        write_file_atomic(tmp / "artimate.toml", to_toml(config, dir));
      },
      options.replace);
  result.config = example_config(dir);
  result.config_file = dir / "artimate.toml";
  report(progress, "done", 1.0);
  return result;
}

} // namespace artimate::pipeline
