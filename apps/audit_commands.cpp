// `artimate audit BUNDLE_OR_CONFIG --out DIR`: the tetrahedral volume audit (pipeline/audit.h).
#include "apps/cli.h"
#include "apps/commands.h"
#include "pipeline/audit.h"

#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>

namespace artimate::cli {

namespace {

struct AuditCommand {
  std::string input;
  std::string out;
  std::string frames;
  std::string modes = "all";
  std::string vtk_frames = "auto";
  std::string vtk_modes;
  double max_tet_volume_mm3 = 0.0;
  double radius_edge_ratio = 2.0;
  int threads = 0;
  bool no_plots = false;
  bool force = false;
  bool json = false;
};

int run_audit(const AuditCommand& o, const Context& context) {
  if (!(o.max_tet_volume_mm3 >= 0.0)) {
    throw UsageError("--max-tet-volume must be >= 0 (mm^3; 0 = no limit)");
  }
  if (!(o.radius_edge_ratio > 1.0)) {
    throw UsageError("--radius-edge must be > 1");
  }
  if (o.threads < 0) {
    throw UsageError("--threads must be >= 0 (0 = one per core)");
  }
  pipeline::AuditJobOptions options;
  options.out_dir = o.out;
  options.replace = o.force;
  if (!o.frames.empty()) {
    options.frames = parse_frame_selection(o.frames, "--frames");
  }
  options.modes = compare::parse_modes(o.modes);
  using Mode = pipeline::VtkFrameChoice::Mode;
  if (o.vtk_frames == "auto") {
    options.vtk.mode = Mode::automatic;
  } else if (o.vtk_frames == "none") {
    options.vtk.mode = Mode::none;
  } else if (o.vtk_frames == "all") {
    options.vtk.mode = Mode::all;
  } else {
    options.vtk.mode = Mode::listed;
    options.vtk.frames = parse_frame_selection(o.vtk_frames, "--vtk-frames");
  }
  if (!o.vtk_modes.empty()) {
    options.vtk_modes = compare::parse_modes(o.vtk_modes);
  }
  options.plots = !o.no_plots;
  options.num_threads = o.threads;
  options.tetrahedralize.max_volume = o.max_tet_volume_mm3 * 1e-9;
  options.tetrahedralize.max_radius_edge_ratio = o.radius_edge_ratio;
  ProgressBar bar(context.globals);
  const pipeline::AuditJobResult r = pipeline::audit(o.input, options, bar.callback());
  bar.finish();
  print_warnings(context.globals, r.warnings);
  print_report(context.globals, r.report, r.summary, o.json);
  return kExitSuccess;
}

} // namespace

void register_audit_commands(CLI::App& app, Context& context) {
  auto o = std::make_shared<AuditCommand>();
  CLI::App* cmd = app.add_subcommand(
      "audit", "Tetrahedral volume audit: how much the skinned tongue's volume changes per frame, "
               "per tet and per bone region, for LBS and DQS with and without volume-preserving "
               "bone scale (and the volume correction)");
  cmd->add_option("BUNDLE_OR_CONFIG", o->input,
                  "A bundle folder (from 'artimate compile') or a configuration (TOML), compiled in memory")
      ->required();
  cmd->add_option("--out", o->out, "Output folder (report.json, frames.csv, vtk/, plots)")->required();
  cmd->add_option("--frames", o->frames,
                  "Frames to audit: N, A-B, A-B:STEP, comma-separated (default all)");
  cmd->add_option("--mode", o->modes,
                  "Deformation modes, comma-separated: lbs-vp, lbs-novp, dqs-vp, dqs-novp, "
                  "<mode>-corrected, lbs, dqs, corrected, all (default all)");
  cmd->add_option("--vtk-frames", o->vtk_frames,
                  "Audited frames written as .vtu: auto (at most 50), none, all, or a frame list");
  cmd->add_option("--vtk-modes", o->vtk_modes, "Modes written as VTK (default the first --mode)");
  cmd->add_option("--max-tet-volume", o->max_tet_volume_mm3,
                  "Largest tet volume, mm^3 (TetGen -a; default 0 = no limit)");
  cmd->add_option("--radius-edge", o->radius_edge_ratio,
                  "Largest tet radius-edge ratio (TetGen -q; default 2)");
  cmd->add_option("--threads", o->threads, "Worker threads (default 0 = one per core)");
  cmd->add_flag("--no-plots", o->no_plots, "Do not render volume_ratio.png and j_histogram.png");
  cmd->add_flag("--force", o->force, "Replace an existing output folder");
  cmd->add_flag("--json", o->json, "Print report.json instead of the summary");
  cmd->callback([o, &context] {
    context.set_action([o, &context] { return run_audit(*o, context); });
  });
}

} // namespace artimate::cli
