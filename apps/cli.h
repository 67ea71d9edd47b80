#pragma once
/// \file
/// \brief Shared helpers of the `artimate` command line: exit codes, the command context
/// filled while parsing, error and note printing, output-file checks and a progress bar.
///
/// A subcommand lives in one file (apps/<name>_commands.cpp) with one registration
/// function declared in apps/commands.h. Registration adds CLI11 options bound to an
/// options struct and a callback that hands the work to `Context::set_action`; main()
/// runs the action after parsing and maps exceptions to exit codes.

#include "core/progress.h"
#include "pipeline/frames.h"

#include <nlohmann/json_fwd.hpp>

#include <chrono>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace artimate::cli {

/// Process exit codes of every subcommand.
enum ExitCode : int {
  kExitSuccess = 0, ///< done
  kExitFailure = 1, ///< the work failed (bad input file, I/O error, solver failure)
  kExitUsage = 2,   ///< the command line is wrong (unknown option, bad combination)
};

/// \brief A command line that parses but does not make sense (options that conflict, a
/// value out of range). main() prints it like a parse error and exits with kExitUsage.
class UsageError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// \brief A failure found by the CLI itself (an output that exists without --force).
/// Exits with kExitFailure.
class CommandError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// Options every subcommand shares (bound on the top-level app; given before or after the
/// subcommand name).
struct GlobalOptions {
  bool quiet = false; ///< no notes or progress on stderr (errors are still printed)
};

/// \brief What parsing decided: the global options and the one action to run.
class Context {
public:
  GlobalOptions globals;
  /// Sets the action to run after parsing; it returns the exit code.
  void set_action(std::function<int()> action) { action_ = std::move(action); }
  bool has_action() const { return static_cast<bool>(action_); }
  int run() const { return action_(); }

private:
  std::function<int()> action_;
};

/// Prints `artimate: error: <message>` and a newline to stderr (always, even with --quiet).
void print_error(std::string_view message);

/// Prints a line to stderr unless --quiet.
void print_note(const GlobalOptions& globals, std::string_view message);

/// Prints each warning as `warning: <text>` to stderr unless --quiet.
void print_warnings(const GlobalOptions& globals, const std::vector<std::string>& warnings);

/// The end of a job's command: `report` as indented JSON on stdout when `json`, else the
/// one-screen `summary` unless --quiet.
void print_report(const GlobalOptions& globals, const nlohmann::json& report,
                  const std::string& summary, bool json);

/// True if stderr is a terminal.
bool stderr_is_terminal();

/// \brief Refuses to overwrite an existing file unless `force`, and checks that the folder
/// to write into exists.
/// \throws CommandError naming the file and `--force`, or the missing folder
void check_output_path(const std::filesystem::path& out, bool force);

/// \brief A one-line progress bar on stderr, drawn only when stderr is a terminal and not
/// --quiet; otherwise every call is a no-op. The line is cleared when the bar is finished
/// or destroyed, so notes and errors printed afterwards start on a clean line.
class ProgressBar {
public:
  explicit ProgressBar(const GlobalOptions& globals);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  /// Shows `stage` at `fraction` (clamped to [0, 1]); redraws at most every 50 ms.
  void update(std::string_view stage, double fraction);
  /// Clears the line.
  void finish();
  /// A callback for library functions taking a ProgressCallback (empty when disabled).
  ProgressCallback callback();
  bool is_enabled() const { return enabled_; }

private:
  bool enabled_ = false;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point last_{};
};

/// \brief Splits a comma-separated list, trimming blanks; empty items are a UsageError
/// naming `option`.
std::vector<std::string> split_list(std::string_view text, std::string_view option);

/// \brief What a CLI11 check function returns for a value that `parse` reads (or rejects by
/// throwing): "" when it returns, else the exception's message, so that a bad name is a usage
/// error (exit 2) naming the problem.
std::string parse_error_of(const std::function<void(const std::string&)>& parse,
                           const std::string& text);

/// \brief The one parser of frame lists: comma-separated items `N`, `A-B` (inclusive) and
/// `A-B:S` (every S-th frame from A, B itself included), or `all`. Resolved against the frame
/// count by the job (pipeline::FrameSelection::resolve).
/// \throws UsageError naming `option` for an empty list or item, a non-number, a negative
///         frame, a range that runs backwards or a step < 1
pipeline::FrameSelection parse_frame_selection(std::string_view text, std::string_view option);

/// Formats a double with `decimals` decimals ("nan" for NaN).
std::string fixed(double value, int decimals);

} // namespace artimate::cli
