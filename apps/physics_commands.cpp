// `artimate physics`: the FEM reference of a bundle's tongue (pipeline/physics.h).

#include "apps/cli.h"
#include "apps/commands.h"
#include "physics/material.h"
#include "pipeline/physics.h"

#include <CLI/CLI.hpp>

#include <memory>
#include <string>

namespace artimate::cli {

namespace {

struct PhysicsCommand {
  std::string input;
  std::string out;
  std::string frames;
  std::int64_t every = 0;
  std::string reference = "both";
  std::string vtk_frames = "auto";
  std::string material = "mooney_rivlin";
  double c10_pa = physics::Material{}.c10_pa;
  double c20_pa = physics::Material{}.c20_pa;
  double bulk_modulus_kpa = physics::Material{}.bulk_modulus_pa * 1e-3;
  double patch_radius_mm = 2.5;
  double attachment_distance_mm = 2.0;
  std::string attachment_part;
  double projection_weight = 0.1;
  double contact_tolerance_mm = 0.05;
  double shell_thickness_mm = 2.0;
  int max_newton = physics::SolveOptions{}.max_newton_iterations;
  bool no_plots = false;
  bool force = false;
  bool json = false;
};

int run_physics(const PhysicsCommand& o, const Context& context) {
  if (!o.frames.empty() && o.every > 0) {
    throw UsageError("--frames and --every exclude each other");
  }
  if (o.every < 0) {
    throw UsageError("--every must be >= 1");
  }
  for (const auto& [value, name] : {std::pair{o.patch_radius_mm, "--patch-radius"},
                                    std::pair{o.shell_thickness_mm, "--shell-thickness"},
                                    std::pair{o.c10_pa, "--c10"}, std::pair{o.bulk_modulus_kpa, "--bulk-modulus"}}) {
    if (!(value > 0.0)) {
      throw UsageError(std::string(name) + " must be > 0");
    }
  }
  for (const auto& [value, name] : {std::pair{o.attachment_distance_mm, "--attachment-distance"},
                                    std::pair{o.projection_weight, "--projection-weight"},
                                    std::pair{o.contact_tolerance_mm, "--contact-tolerance"},
                                    std::pair{o.c20_pa, "--c20"}}) {
    if (!(value >= 0.0)) {
      throw UsageError(std::string(name) + " must be >= 0");
    }
  }
  if (o.max_newton < 1) {
    throw UsageError("--max-newton must be >= 1");
  }
  pipeline::PhysicsJobOptions options;
  options.out_dir = o.out;
  options.replace = o.force;
  if (!o.frames.empty()) {
    options.frames = parse_frame_selection(o.frames, "--frames");
  }
  options.every = o.every;
  options.references = pipeline::parse_references(o.reference);
  options.vtk = parse_vtk_frame_choice(o.vtk_frames, "--vtk-frames");
  options.plots = !o.no_plots;
  pipeline::PhysicsSetupOptions& s = options.setup;
  s.material.model = physics::parse_material_model(o.material);
  s.material.c10_pa = o.c10_pa;
  s.material.c20_pa = o.c20_pa;
  s.material.bulk_modulus_pa = o.bulk_modulus_kpa * 1e3;
  s.coil_patch_radius_m = o.patch_radius_mm * 1e-3;
  s.attachment_distance_m = o.attachment_distance_mm * 1e-3;
  s.attachment_part = o.attachment_part;
  s.projection_weight = o.projection_weight;
  s.contact_tolerance_m = o.contact_tolerance_mm * 1e-3;
  s.contact.open_shell_thickness_m = o.shell_thickness_mm * 1e-3;
  s.solve.max_newton_iterations = o.max_newton;
  ProgressBar bar(context.globals);
  const pipeline::PhysicsJobResult r = pipeline::run_physics(o.input, options, bar.callback());
  bar.finish();
  print_warnings(context.globals, r.warnings);
  print_report(context.globals, r.report, r.summary, o.json);
  return kExitSuccess;
}

} // namespace

void register_physics_commands(CLI::App& app, Context& context) {
  auto o = std::make_shared<PhysicsCommand>();
  CLI::App* cmd = app.add_subcommand(
      "physics", "FEM reference of the tongue: nearly incompressible hyperelastic tissue with the coils "
                 "glued at their targets, the floor on the jaw and contact with the rigid parts, and how far "
                 "the skinned animation is from it (docs/physics.md)");
  cmd->add_option("BUNDLE_OR_CONFIG", o->input,
                  "A bundle folder (from 'artimate compile') or a configuration (TOML), compiled in memory")
      ->required();
  cmd->add_option("--out", o->out, "Output folder (report.json, frames.csv, vtk/, plots)")->required();
  cmd->add_option("--frames", o->frames, "Frames to solve: N, A-B, A-B:STEP, comma-separated (default all)");
  cmd->add_option("--every", o->every, "Solve every N-th frame from 0 instead of --frames");
  cmd->add_option("--reference", o->reference, "passive, projection or both (default both)");
  cmd->add_option("--vtk-frames", o->vtk_frames,
                  "Solved frames written as .vtu: auto (at most 50), none, all, or a frame list");
  cmd->add_option("--material", o->material, "mooney_rivlin (default) or neo_hookean");
  cmd->add_option("--c10", o->c10_pa, "C10, Pa (default 1037, Buchaillard et al. 2009)");
  cmd->add_option("--c20", o->c20_pa, "C20, Pa (default 486; ignored by neo-hookean)");
  cmd->add_option("--bulk-modulus", o->bulk_modulus_kpa, "Bulk modulus kappa, kPa");
  cmd->add_option("--patch-radius", o->patch_radius_mm,
                  "Rest surface within this of a coil's anchor is glued to the coil, mm (default 2.5)");
  cmd->add_option("--attachment-distance", o->attachment_distance_mm,
                  "Tongue nodes within this of the jaw parts follow the jaw, mm (default 2)");
  cmd->add_option("--attachment-part", o->attachment_part,
                  "The rigid part the tongue floor is attached to (default: every part bound to the jaw)");
  cmd->add_option("--projection-weight", o->projection_weight,
                  "Pull of the projection reference towards the skinned pose, per node, in units of "
                  "shear modulus x mean edge length (default 0.1)");
  cmd->add_option("--contact-tolerance", o->contact_tolerance_mm,
                  "Deepest allowed FEM penetration into a rigid part, mm (default 0.05)");
  cmd->add_option("--shell-thickness", o->shell_thickness_mm,
                  "Thickness of open rigid shells, mm (default 2)");
  cmd->add_option("--max-newton", o->max_newton, "Newton iterations per load step");
  cmd->add_flag("--no-plots", o->no_plots, "Do not render distance_to_skinning.png and penetration.png");
  cmd->add_flag("--force", o->force, "Replace an existing output folder");
  cmd->add_flag("--json", o->json, "Print report.json instead of the summary");
  cmd->callback([o, &context] {
    context.set_action([o, &context] { return run_physics(*o, context); });
  });
}

} // namespace artimate::cli
