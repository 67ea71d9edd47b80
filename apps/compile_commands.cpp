// `artimate compile [CONFIG.toml]`: the production path (pipeline/compile.h).
#include "apps/cli.h"
#include "apps/commands.h"
#include "core/error.h"
#include "pipeline/compile.h"
#include "pipeline/reports.h"

#include <CLI/CLI.hpp>

#include <iostream>
#include <limits>
#include <memory>

namespace artimate::cli {

namespace {

// Sentinels for "flag not given" (every real value, even a bad one, goes to the library).
constexpr int kNotGiven = std::numeric_limits<int>::min();
constexpr double kNotGivenHz = std::numeric_limits<double>::lowest();

struct CompileCommand {
  std::string config;
  std::string ema;
  std::vector<std::string> models;
  std::string armature;
  std::string seeds;
  std::string out;
  std::string name;
  bool force = false;
  bool json = false;
  bool vtk = false;
  int vtk_every = kNotGiven;
  std::string vtk_frames;     // comma-separated output frames; "" = not given
  std::string skinning;       // "" = not given
  double smooth_targets = kNotGivenHz;
  bool fit_layout = false;
  bool volume_correction = false;
};

/// Output flags that apply to the embedded default as well as to a CONFIG.
void apply_output_flags(const CompileCommand& o, pipeline::Config& c) {
  if (o.vtk || o.vtk_every != kNotGiven || !o.vtk_frames.empty()) {
    c.output.vtk = true;
  }
  if (o.vtk_every != kNotGiven) {
    c.output.vtk_every = o.vtk_every;
  }
  if (!o.vtk_frames.empty()) {
    c.output.vtk_frames.clear();
    for (const auto& item : split_list(o.vtk_frames, "--vtk-frames")) {
      std::size_t used = 0;
      long long f = -1;
      try {
        f = std::stoll(item, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != item.size() || f < 0) {
        throw UsageError("--vtk-frames: '" + item + "' is not a frame number (0, 1, 2, ...)");
      }
      c.output.vtk_frames.push_back(f);
    }
  }
  if (!o.skinning.empty()) {
    try {
      c.output.skinning = rig::parse_skinning_method(o.skinning);
    } catch (const InputError& e) {
      throw InputError(std::string("--skinning: ") + e.what());
    }
  }
  if (o.smooth_targets != kNotGivenHz) {
    c.ik.targets.smooth_hz = o.smooth_targets;
  }
  if (o.fit_layout) {
    c.ik.targets.fit_layout = true;
  }
  if (o.volume_correction) {
    c.output.volume_correction = true;
  }
}

int run_compile(const CompileCommand& o, const Context& context) {
  namespace fs = std::filesystem;
  pipeline::CompileOptions options;
  options.replace = o.force;
  if (o.vtk || o.vtk_every != kNotGiven || !o.vtk_frames.empty() || !o.skinning.empty() ||
      o.smooth_targets != kNotGivenHz || o.fit_layout || o.volume_correction) {
    pipeline::Config probe;
    apply_output_flags(o, probe); // usage errors before any work
    options.adjust_default = [&o](pipeline::Config& c) { apply_output_flags(o, c); };
  }
  ProgressBar bar(context.globals);
  pipeline::CompileResult r;
  const bool overrides = !o.ema.empty() || !o.models.empty() || !o.armature.empty() ||
                         !o.seeds.empty() || !o.name.empty();
  if (o.config.empty()) {
    if (overrides) {
      throw UsageError("--ema, --model, --armature, --seeds and --name need a CONFIG.toml "
                       "(write one with 'artimate example DIR')");
    }
    r = pipeline::compile_default(o.out.empty() ? fs::path("out") : fs::path(o.out), options,
                                  bar.callback());
  } else {
    pipeline::Config c = pipeline::read_config(o.config);
    if (!o.ema.empty()) {
      c.ema.file = o.ema;
    }
    if (!o.armature.empty()) {
      c.model.armature = o.armature;
    }
    if (!o.seeds.empty()) {
      c.model.seeds = o.seeds;
    }
    if (!o.name.empty()) {
      c.name = o.name;
    }
    for (const auto& m : o.models) {
      const std::string stem = fs::path(m).stem().string();
      bool found = false;
      for (auto& p : c.model.parts) {
        if (p.name == stem) {
          p.file = m;
          found = true;
        }
      }
      if (!found) {
        std::string names;
        for (const auto& p : c.model.parts) {
          names += (names.empty() ? "" : ", ") + p.name;
        }
        throw UsageError("--model " + m + ": its name '" + stem +
                         "' matches no part of the configuration (" + names + ")");
      }
    }
    if (!o.out.empty()) {
      c.output.dir = o.out;
    }
    apply_output_flags(o, c);
    r = pipeline::compile(c, options, bar.callback());
  }
  bar.finish();
  print_warnings(context.globals, r.bundle.warnings);
  print_report(context.globals, pipeline::report_json(r.bundle, r.bundle.production->config.output.vtk),
               pipeline::compile_summary(r), o.json);
  return kExitSuccess;
}

} // namespace

void register_compile_commands(CLI::App& app, Context& context) {
  auto o = std::make_shared<CompileCommand>();
  CLI::App* cmd = app.add_subcommand(
      "compile", "Compile an EMA recording and a static model into an animated, rigged bundle "
                 "(COLLADA + glTF); with no CONFIG, the embedded default into out/default/");
  cmd->add_option("CONFIG", o->config, "Configuration (TOML), e.g. from 'artimate example'");
  cmd->add_option("--ema", o->ema, "EMA recording (overrides [ema].file)");
  cmd->add_option("--model", o->models,
                  "Mesh replacing the configuration's part of the same name (tongue.obj → "
                  "tongue); repeatable");
  cmd->add_option("--armature", o->armature, "Armature .dot (overrides [model].armature)");
  cmd->add_option("--seeds", o->seeds, "Seeds CSV (overrides [model].seeds)");
  cmd->add_option("--name", o->name, "Bundle name (overrides name)");
  cmd->add_option("--out", o->out, "Output folder; the bundle goes to OUT/<name>/ (default out)");
  cmd->add_flag("--force", o->force, "Replace an existing bundle");
  cmd->add_flag("--json", o->json, "Print the report as JSON instead of the summary");
  cmd->add_flag("--vtk", o->vtk,
                "Also write vtk/: a .vtp per output frame of every part (mm) and model.pvd "
                "(overrides [output].vtk)");
  cmd->add_option("--vtk-every", o->vtk_every,
                  "vtk/: every N-th output frame only (implies --vtk; [output].vtk_every)");
  cmd->add_option("--vtk-frames", o->vtk_frames,
                  "vtk/: these output frames only, e.g. 0,100,250 (implies --vtk; "
                  "[output].vtk_frames)");
  cmd->add_option("--skinning", o->skinning,
                  "lbs or dqs for the virtual coils, tongue volume and VTK; exports are always "
                  "lbs ([output].skinning)");
  cmd->add_option("--smooth-targets", o->smooth_targets,
                  "Zero-phase low-pass of the IK targets, cutoff in Hz; 0 = off "
                  "([ik].target_smooth_hz)");
  cmd->add_flag("--fit-layout", o->fit_layout,
                "Fit the coils' reference layout to the seeds rigidly first ([ema].fit_layout)");
  cmd->add_flag("--volume-correction", o->volume_correction,
                "Restore the tongue's rest volume per frame (virtual coils, volume, VTK and "
                "model.glb as a morph target; model.dae stays uncorrected) "
                "([output].volume_correction)");
  cmd->callback([o, &context] {
    context.set_action([o, &context] { return run_compile(*o, context); });
  });
}

} // namespace artimate::cli
