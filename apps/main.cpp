// artimate: the command line. Parses, runs the one action the subcommand registered, and
// turns exceptions into one error line and an exit code (see apps/cli.h).
#include "apps/cli.h"
#include "apps/commands.h"
#include "apps/version.h"

#include <CLI/CLI.hpp>

#include "core/error.h"
#include "core/limits.h"

#include <algorithm>
#include <exception>
#include <iostream>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using artimate::cli::Context;
using Registration = void (*)(CLI::App&, Context&);

// One line per subcommand family; each lives in its own apps/<name>_commands.cpp.
constexpr Registration kRegistrations[] = {
    artimate::cli::register_ema_commands,
    artimate::cli::register_example_commands,
    artimate::cli::register_compile_commands,
    artimate::cli::register_audit_commands,
    artimate::cli::register_physics_commands,
    artimate::cli::register_mesh_commands,
    artimate::cli::register_render_commands,
    artimate::cli::register_web_commands,
};

/// Levenshtein distance, for "did you mean".
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) {
    row[j] = j;
  }
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

/// The first word that is not an option must name a command: say so when it does not
/// (CLI11 alone answers "A subcommand is required").
bool check_command_name(const CLI::App& app, int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word.empty() || word[0] == '-') {
      continue;
    }
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      names.push_back(sub->get_name());
    }
    if (std::find(names.begin(), names.end(), word) != names.end()) {
      return true;
    }
    std::string list, nearest;
    std::size_t best = 3; // suggest only close names
    for (const std::string& n : names) {
      list += (list.empty() ? "" : ", ") + n;
      const std::size_t d = edit_distance(word, n);
      if (d < best) {
        best = d;
        nearest = n;
      }
    }
    artimate::cli::print_error("unknown command '" + word + "'" +
                               (nearest.empty() ? "" : " (did you mean '" + nearest + "'?)") +
                               "; commands: " + list);
    std::cerr << "Run 'artimate --help' for usage.\n";
    return false;
  }
  return true;
}

int run(int argc, char** argv) {
  using namespace artimate::cli;
  CLI::App app{"Artimate: articulatory animation from EMA recordings.", "artimate"};
  app.set_version_flag("--version", std::string("artimate ") + ARTIMATE_VERSION,
                       "Print the version and exit");
  app.set_help_all_flag("--help-all", "Print help for every subcommand and exit");
  Context context;
  app.add_flag("-q,--quiet", context.globals.quiet,
               "No notes or progress on stderr (errors are still printed)");
  // The limit readers check declared sizes against (core/limits.h); also ARTIMATE_MEMORY_LIMIT.
  app.add_option_function<std::string>(
         "--memory-limit",
         [](const std::string& size) {
           artimate::set_memory_limit_bytes(artimate::parse_memory_size(size));
         },
         "Largest allocation a file's declared sizes may ask for (e.g. 16G, 512M; default: "
         "8G or half the memory)")
      ->type_name("SIZE");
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
    if (!check_command_name(app, argc, argv)) {
      return kExitUsage;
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
  } catch (const artimate::DisplayError& e) {
    print_error(std::string(e.what()) +
                (e.need() == artimate::DisplayError::Need::window
                     ? "; use `artimate render BUNDLE ...` or `artimate view BUNDLE --screenshot PNG "
                       "--frame N` for images, under `xvfb-run -a` on a machine without a screen"
                     : "; run under `xvfb-run -a` (e.g. `xvfb-run -a artimate render ...`)"));
    return kExitFailure;
  } catch (const artimate::OutputExistsError& e) {
    // The library does not know the flag that replaces outputs; every command calls it --force.
    print_error(e.path().string() + ": already exists (use --force to replace it)");
    return kExitFailure;
  } catch (const std::bad_alloc&) {
    // A reader that sized its allocation would have refused; say what to do, not "std::bad_alloc".
    print_error("out of memory: an input needs more than this machine can give (declared sizes "
                "are checked against " + artimate::format_bytes(double(artimate::memory_limit_bytes())) +
                ", see --memory-limit)");
    return kExitFailure;
  } catch (const std::length_error& e) {
    print_error(std::string("an input declares a size too large to allocate (") + e.what() + ")");
    return kExitFailure;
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
