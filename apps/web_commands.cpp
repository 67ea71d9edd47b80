// `artimate web BUNDLE -o DIR [--serve [--port P]]`: a thin wrapper over web/site.h and
// web/serve.h — parse, load the bundle, write the site, optionally serve it.
#include "apps/cli.h"
#include "apps/commands.h"

#include "pipeline/bundle.h"
#include "web/serve.h"
#include "web/site.h"

#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>
#include <string>

namespace artimate::cli {

namespace {

struct WebCommand {
  std::string bundle;
  std::string out;
  bool force = false;
  std::string measures = "displacement_mm,asymmetry_mm,groove_depth_mm";
  bool no_measures = false;
  bool serve = false;
  int port = 8000;
  bool port_given = false;
};

int run_web(const WebCommand& o, const Context& context) {
  if (o.port_given && !o.serve) {
    throw UsageError("--port is for --serve");
  }
  web::SiteOptions options;
  options.replace = o.force;
  options.measures = o.no_measures ? std::vector<std::string>{} : split_list(o.measures, "--measures");
  ProgressBar bar(context.globals);
  const pipeline::Bundle bundle = pipeline::load_bundle(o.bundle);
  print_warnings(context.globals, bundle.warnings);
  const web::SiteResult r = web::write_site(bundle, o.out, options, bar.callback());
  bar.finish();
  print_warnings(context.globals, r.warnings);
  const std::string index = (std::filesystem::absolute(o.out) / "index.html").string();
  if (!context.globals.quiet) {
    std::cout << "wrote " << o.out << "/ (" << r.files.size() << " files, data.js "
              << fixed(double(r.data_bytes) / 1e6, 1) << " MB): open file://" << index << "\n";
  }
  if (o.serve) {
    web::ServeOptions s;
    s.port = o.port;
    const GlobalOptions globals = context.globals;
    s.on_listening = [globals](int port) {
      // Always said, even with --quiet: it is the command's answer.
      std::cout << "serving at http://127.0.0.1:" << port << "/ (Ctrl-C stops)" << std::endl;
    };
    web::serve(o.out, s);
  }
  return kExitSuccess;
}

} // namespace

void register_web_commands(CLI::App& app, Context& context) {
  auto o = std::make_shared<WebCommand>();
  CLI::App* cmd = app.add_subcommand(
      "web", "Write a self-contained static site that plays a bundle in a browser (3-D view, "
             "timeline with audio and labels, midsagittal panel); works from file://");
  cmd->add_option("BUNDLE", o->bundle, "Bundle folder written by 'artimate compile'")->required();
  cmd->add_option("-o,--out", o->out, "Site folder to write (must not exist unless --force)")
      ->required();
  cmd->add_flag("-f,--force", o->force, "Replace an existing site folder");
  cmd->add_option("--measures", o->measures,
                  "Tongue measures to colour by, comma-separated (displacement_mm, asymmetry_mm, "
                  "groove_depth_mm, mean_curvature)")
      ->capture_default_str();
  cmd->add_flag("--no-measures", o->no_measures, "No measures (a smaller, faster site)");
  cmd->add_flag("--serve", o->serve, "Then serve the site on http://127.0.0.1:PORT/ until stopped");
  cmd->add_option("--port", o->port, "Port for --serve (0: any free port)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  cmd->callback([o, cmd, &context] {
    o->port_given = cmd->count("--port") > 0;
    context.set_action([o, &context] { return run_web(*o, context); });
  });
}

} // namespace artimate::cli
