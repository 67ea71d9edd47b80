// `artimate render BUNDLE` and `artimate view BUNDLE`: thin wrappers over pipeline/render.h —
// parse, call, print.
#include "apps/cli.h"
#include "apps/commands.h"

#include "compare/shape.h"
#include "core/error.h"
#include "pipeline/render.h"
#include "viz/render.h"
#include "viz/viewer.h"

#include <CLI/CLI.hpp>

#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace artimate::cli {

namespace {

std::string check_measure(const std::string& name) {
  return parse_error_of([](const std::string& n) { compare::shape_measure_unit(n); }, name);
}

std::string check_views(const std::string& list) {
  return parse_error_of(
      [](const std::string& l) {
        for (const auto& v : split_list(l, "--view")) {
          viz::parse_view(v);
        }
      },
      list);
}

// "WxH" in pixels.
std::pair<int, int> parse_size(const std::string& text) {
  const auto x = text.find_first_of("xX");
  std::size_t used_w = 0, used_h = 0;
  int w = 0, h = 0;
  try {
    if (x != std::string::npos) {
      w = std::stoi(text.substr(0, x), &used_w);
      h = std::stoi(text.substr(x + 1), &used_h);
    }
  } catch (const std::exception&) {
    used_w = 0;
  }
  if (x == std::string::npos || used_w != x || used_h != text.size() - x - 1 || used_w == 0) {
    throw UsageError("--size: '" + text + "' is not WIDTHxHEIGHT in pixels (e.g. 800x600)");
  }
  if (w < 64 || w > 8192 || h < 64 || h > 8192) {
    throw UsageError("--size: " + text + " out of range (each side 64 to 8192 px)");
  }
  return {w, h};
}

struct SceneFlags {
  std::string measure;
  bool coils = false;
  bool targets = false;
  double range = 0.0; // 0 = from the data
  std::string tier;
  std::string hide;
};

void add_scene_flags(CLI::App* cmd, SceneFlags& o) {
  cmd->add_option("--measure", o.measure,
                  "Colour the tongue by a shape measure: asymmetry_mm, groove_depth_mm, "
                  "displacement_mm, mean_curvature")
      ->check(CLI::Validator(check_measure, "NAME", "measure"));
  cmd->add_flag("--coils", o.coils, "Show the measured coils as orange spheres");
  cmd->add_flag("--targets", o.targets, "Show the IK targets as green spheres");
  cmd->add_option("--range", o.range,
                  "Colour range: ±RANGE (or 0..RANGE for displacement_mm), in the measure's "
                  "unit; default from the data")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--tier", o.tier, "Segmentation tier for the caption's label (default: first)");
  cmd->add_option("--hide", o.hide, "Parts not to draw, comma-separated (e.g. mandible,lower_teeth)");
}

pipeline::SceneOptions scene_options(const SceneFlags& o) {
  pipeline::SceneOptions s;
  s.measure = o.measure;
  s.show_coils = o.coils;
  s.show_targets = o.targets;
  if (o.range > 0.0) {
    s.range = o.range;
  }
  s.tier = o.tier;
  if (!o.hide.empty()) {
    s.hidden_parts = split_list(o.hide, "--hide");
  }
  return s;
}

// ---- render ------------------------------------------------------------------------------

struct RenderCommand {
  std::string bundle;
  std::string frames;
  std::string views = "oblique";
  std::string size = "800x600";
  double zoom = 1.0;
  double azimuth = 0.0;
  double elevation = 0.0;
  bool contact_sheet = false;
  int columns = 0;
  bool wireframe = false;
  bool no_bar = false;
  bool no_csv = false;
  std::string out;
  bool force = false;
  SceneFlags scene;
};

int run_render(const RenderCommand& o, const Context& context) {
  pipeline::RenderJobOptions job;
  job.views.clear();
  for (const auto& v : split_list(o.views, "--view")) {
    job.views.push_back(viz::parse_view(v));
  }
  const auto [w, h] = parse_size(o.size);
  job.render.width = w;
  job.render.height = h;
  job.render.zoom = o.zoom;
  job.render.azimuth_deg = o.azimuth;
  job.render.elevation_deg = o.elevation;
  job.render.is_wireframe = o.wireframe;
  job.render.show_scalar_bar = !o.no_bar;
  job.scene = scene_options(o.scene);
  job.contact_sheet = o.contact_sheet;
  job.contact_columns = o.columns;
  job.write_csv = !o.no_csv;
  job.replace = o.force;
  // Syntax errors are usage errors before anything is loaded; the job checks the range.
  job.frames = parse_frame_selection(o.frames, "--frames");
  ProgressBar bar(context.globals);
  const pipeline::RenderJobResult r = pipeline::render_bundle(o.bundle, o.out, job, bar.callback());
  bar.finish();
  if (!context.globals.quiet) {
    std::cout << r.summary;
  }
  return kExitSuccess;
}

// ---- view --------------------------------------------------------------------------------

struct ViewCommand {
  std::string bundle;
  std::string screenshot;
  std::optional<std::int64_t> frame;
  std::string view = "oblique";
  std::string size = "1024x768";
  double speed = 1.0;
  bool play = false;
  bool no_loop = false;
  bool no_audio = false;
  double quit_after = 0.0;
  std::string screenshot_dir = ".";
  bool force = false;
  SceneFlags scene;
};

int run_view(const ViewCommand& o, const Context& context) {
  pipeline::ViewJobOptions job;
  job.scene = scene_options(o.scene);
  const auto [w, h] = parse_size(o.size);
  job.viewer.width = w;
  job.viewer.height = h;
  job.viewer.view = viz::parse_view(o.view);
  job.viewer.speed = o.speed;
  job.viewer.start_playing = o.play;
  job.viewer.loop = !o.no_loop;
  job.viewer.play_audio = !o.no_audio;
  job.viewer.quit_after_s = o.quit_after;
  job.viewer.screenshot_dir = o.screenshot_dir;
  job.viewer.start_frame = o.frame.value_or(0);
  job.replace = o.force;
  const GlobalOptions globals = context.globals;
  job.viewer.on_message = [globals](const std::string& m) { print_note(globals, m); };
  if (!o.screenshot.empty()) {
    job.screenshot = o.screenshot;
    job.screenshot_frame = o.frame.value_or(0);
    check_output_path(job.screenshot, o.force);
  }
  const viz::ViewerReport r = pipeline::view_bundle(o.bundle, job);
  if (!o.screenshot.empty()) {
    print_note(context.globals, "wrote " + o.screenshot + " (frame " +
                                    std::to_string(r.last_frame) + ")");
  } else {
    for (const auto& p : r.screenshots) {
      std::cout << p.string() << "\n";
    }
  }
  return kExitSuccess;
}

} // namespace

void register_render_commands(CLI::App& app, Context& context) {
  {
    auto o = std::make_shared<RenderCommand>();
    CLI::App* cmd = app.add_subcommand(
        "render", "Render frames of a bundle to PNG offscreen (needs an X display: run under "
                  "xvfb-run -a on a server)");
    cmd->add_option("BUNDLE", o->bundle, "Bundle folder written by 'artimate compile'")
        ->required();
    cmd->add_option("--frames", o->frames,
                    "Frames: 0,10,20-30,40-100:20 (ranges inclusive, :step) or all")
        ->required();
    cmd->add_option("--view", o->views,
                    "Views, comma-separated: sagittal, coronal, transverse, oblique")
        ->check(CLI::Validator(check_views, "VIEWS", "views"))
        ->capture_default_str();
    cmd->add_option("--size", o->size, "Image size WIDTHxHEIGHT, pixels")->capture_default_str();
    cmd->add_option("--zoom", o->zoom, "Camera zoom (1 frames the whole model)")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    cmd->add_option("--azimuth", o->azimuth, "Extra camera rotation about the vertical, degrees");
    cmd->add_option("--elevation", o->elevation, "Extra camera rotation up/down, degrees");
    cmd->add_flag("--contact-sheet", o->contact_sheet,
                  "Also tile all frames of each view into contact_sheet_<view>.png");
    cmd->add_option("--columns", o->columns, "Contact sheet columns (default ⌈√frames⌉)")
        ->check(CLI::Range(1, 1000));
    cmd->add_flag("--wireframe", o->wireframe, "Draw the surfaces as wireframes");
    cmd->add_flag("--no-scalar-bar", o->no_bar, "No scalar bar for --measure");
    cmd->add_flag("--no-csv", o->no_csv, "Do not write shape.csv");
    add_scene_flags(cmd, o->scene);
    cmd->add_option("-o,--out", o->out, "Output folder (created if missing)")->required();
    cmd->add_flag("-f,--force", o->force, "Replace existing output files");
    cmd->callback([o, &context] { context.set_action([o, &context] { return run_render(*o, context); }); });
  }
  {
    auto o = std::make_shared<ViewCommand>();
    CLI::App* cmd = app.add_subcommand(
        "view", "Interactive viewer of a bundle (keys: space play, arrows step/speed, h help); "
                "--screenshot PNG --frame N renders one frame without interaction");
    cmd->add_option("BUNDLE", o->bundle, "Bundle folder written by 'artimate compile'")
        ->required();
    cmd->add_option("--screenshot", o->screenshot, "Write frame --frame to this PNG and exit");
    cmd->add_option("--frame", o->frame, "Frame to show first (or to --screenshot); default 0")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--view", o->view, "Initial view: sagittal, coronal, transverse, oblique")
        ->check(CLI::Validator(check_views, "VIEW", "view"))
        ->capture_default_str();
    cmd->add_option("--size", o->size, "Window size WIDTHxHEIGHT, pixels")->capture_default_str();
    cmd->add_option("--speed", o->speed, "Playback speed factor (audio plays at 1 only)")
        ->check(CLI::Range(1.0 / 64.0, 64.0))
        ->capture_default_str();
    cmd->add_flag("--play", o->play, "Start playing");
    cmd->add_flag("--no-loop", o->no_loop, "Stop at the end instead of looping");
    cmd->add_flag("--no-audio", o->no_audio, "Do not play the bundle's audio");
    cmd->add_option("--quit-after", o->quit_after, "Close the window after this many seconds")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--screenshot-dir", o->screenshot_dir,
                    "Folder for the screenshot key (s)")
        ->capture_default_str();
    add_scene_flags(cmd, o->scene);
    cmd->add_flag("-f,--force", o->force, "Replace an existing --screenshot file");
    cmd->callback([o, &context] { context.set_action([o, &context] { return run_view(*o, context); }); });
  }
}

} // namespace artimate::cli
