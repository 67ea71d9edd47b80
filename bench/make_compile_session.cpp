// Writes the input of the whole-pipeline benchmark (bench/run_compile_bench.sh): the embedded
// default at a chosen tongue resolution (pipeline::write_example) with its session replaced by
// a SIMULATED session of a chosen length and rate (synth::corpus_phones + synth::simulate, with the
// example's noise, head motion and dropouts; it is not speech data) and its segmentation; the
// configuration keeps everything else of the example and drops the short example's audio.
//   make_compile_session DIR [--tongue-vertices N] [--duration S] [--rate HZ]
#include "ema/segmentation.h"
#include "synth/simulate.h"
#include "ema/write.h"
#include "core/file_io.h"
#include "data/default_model.h"
#include "pipeline/config.h"
#include "pipeline/example.h"

#include <cstring>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  using namespace artimate;
  namespace fs = std::filesystem;
  if (argc < 2) {
    std::cerr << "usage: make_compile_session DIR [--tongue-vertices N] [--duration S] [--rate HZ]\n";
    return 2;
  }
  const fs::path dir = argv[1];
  pipeline::ExampleOptions eo;
  eo.tongue_vertices = 20000;
  eo.sample_rate_hz = 200.0;
  eo.replace = true;
  double duration_s = 60.0;
  for (int i = 2; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--tongue-vertices") == 0) {
      eo.tongue_vertices = std::stoi(argv[i + 1]);
    } else if (std::strcmp(argv[i], "--duration") == 0) {
      duration_s = std::stod(argv[i + 1]);
    } else if (std::strcmp(argv[i], "--rate") == 0) {
      eo.sample_rate_hz = std::stod(argv[i + 1]);
    } else {
      std::cerr << "make_compile_session: unknown option " << argv[i] << "\n";
      return 2;
    }
  }
  try {
    pipeline::write_example(dir, eo);

    std::vector<std::string> names;
    std::vector<Eigen::Vector3d> rest;
    for (const model::Seed& s : model::default_seeds()) {
      names.push_back(s.name);
      rest.push_back(s.position);
    }
    const synth::CoilLayout layout = synth::make_coil_layout(names, rest);
    synth::CorpusOptions co;
    co.duration_s = duration_s;
    co.seed = eo.seed;
    const std::vector<ema::Segment> phones = synth::corpus_phones(co);
    synth::SimulateOptions sim; // as pipeline/example.cpp
    sim.sample_rate_hz = eo.sample_rate_hz;
    sim.noise_sigma_m = eo.noise_mm * 1e-3;
    sim.seed = eo.seed;
    sim.head_motion.enabled = eo.head_motion;
    sim.dropouts.rate_per_s = eo.dropouts_per_s;
    ema::Recording recording = synth::simulate(phones, layout, sim);
    recording.metadata()["header.Simulated"] = "true";
    recording.metadata()["header.Simulator"] = synth::kSimulatorName;
    recording.metadata()["header.Content"] = "built-in corpus sentences (benchmark session)";
    ema::write_recording(recording, dir / "session.pos");

    ema::Segmentation seg;
    ema::Tier tier;
    tier.name = "phones";
    for (const ema::Segment& p : phones) {
      tier.items.push_back({p.start_s, p.end_s, p.label});
    }
    seg.tiers.push_back(std::move(tier));
    ema::SegmentationWriteOptions lab;
    lab.format = ema::SegmentationFormat::xwaves_lab;
    ema::write_segmentation(seg, dir / "session.lab", lab);

    pipeline::Config config = pipeline::read_config(dir / "artimate.toml");
    config.media.audio.clear();
    write_file_atomic(dir / "artimate.toml", pipeline::to_toml(config, dir));
    std::cout << dir.string() << "/artimate.toml: " << recording.num_frames() << " frames at "
              << recording.sample_rate_hz() << " Hz (" << recording.duration_s() << " s, simulated), "
              << eo.tongue_vertices << "-vertex tongue requested\n";
  } catch (const std::exception& e) {
    std::cerr << "make_compile_session: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
