// artimate: the command line. Parses, runs the one action the subcommand registered, and
// turns exceptions into one error line and an exit code (see apps/cli.h).
#include "apps/cli.h"
#include "apps/commands.h"
#include "apps/version.h"

#include <CLI/CLI.hpp>

#include <exception>
#include <iostream>

namespace {

using artimate::cli::Context;
using Registration = void (*)(CLI::App&, Context&);

// One line per subcommand family; each lives in its own apps/<name>_commands.cpp.
constexpr Registration kRegistrations[] = {
    artimate::cli::register_ema_commands,
    artimate::cli::register_example_commands,
    artimate::cli::register_compile_commands,
    artimate::cli::register_audit_commands,
    artimate::cli::register_mesh_commands,
    artimate::cli::register_render_commands,
};

int run(int argc, char** argv) {
  using namespace artimate::cli;
  CLI::App app{"Artimate: articulatory animation from EMA recordings.", "artimate"};
  app.set_version_flag("--version", std::string("artimate ") + ARTIMATE_VERSION,
                       "Print the version and exit");
  app.set_help_all_flag("--help-all", "Print help for every subcommand and exit");
  Context context;
  app.add_flag("-q,--quiet", context.globals.quiet,
               "No notes or progress on stderr (errors are still printed)");
  app.fallthrough(); // --quiet may follow the subcommand name
  app.require_subcommand(1);
  for (Registration registration : kRegistrations) {
    registration(app, context);
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) {
      return app.exit(e); // --help, --help-all, --version: printed on stdout, exit 0
    }
    print_error(e.what());
    std::cerr << "Run 'artimate --help' (or '<command> --help') for usage.\n";
    return kExitUsage;
  }
  if (!context.has_action()) {
    print_error("no command given");
    std::cerr << app.help();
    return kExitUsage;
  }
  try {
    return context.run();
  } catch (const UsageError& e) {
    print_error(e.what());
    std::cerr << "Run 'artimate --help' (or '<command> --help') for usage.\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    // FormatError, IoError, InputError, ... already say "<file>[:<line>]: <message>".
    print_error(e.what());
    return kExitFailure;
  }
}

} // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    artimate::cli::print_error(e.what());
    return artimate::cli::kExitFailure;
  } catch (...) {
    artimate::cli::print_error("unknown exception");
    return artimate::cli::kExitFailure;
  }
}
