#pragma once
/// \file
/// \brief Artimate's error hierarchy. Library code throws these; only the CLI prints them.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

namespace artimate {

/// \brief A caller passed a value that violates a documented precondition.
class InputError : public std::invalid_argument {
public:
  using std::invalid_argument::invalid_argument;
};

/// \brief A file's content does not follow its format.
///
/// what() reads `<file>:<line>: <message>` or `<file>: byte <offset>: <message>`,
/// so the CLI can print it after `artimate: error: ` as it is.
class FormatError : public std::runtime_error {
public:
  /// \param file the file being read
  /// \param message what is wrong and what was expected
  FormatError(const std::filesystem::path& file, const std::string& message);
  /// \param line 1-based line number of the offending text
  static FormatError at_line(const std::filesystem::path& file, std::int64_t line,
                             const std::string& message);
  /// \param offset 0-based byte offset of the offending data
  static FormatError at_byte(const std::filesystem::path& file, std::int64_t offset,
                             const std::string& message);

  const std::filesystem::path& file() const { return file_; }
  std::optional<std::int64_t> line() const { return line_; }
  std::optional<std::int64_t> byte_offset() const { return offset_; }
  /// The message without the file and place prefix.
  const std::string& detail() const { return detail_; }

private:
  FormatError(const std::filesystem::path& file, std::optional<std::int64_t> line,
              std::optional<std::int64_t> offset, const std::string& message);
  std::filesystem::path file_;
  std::optional<std::int64_t> line_;
  std::optional<std::int64_t> offset_;
  std::string detail_;
};

/// \brief Reading or writing a file failed at the operating-system level.
class IoError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
  /// Builds `<file>: <message>: <strerror(errno)>` style messages.
  static IoError from_errno(const std::filesystem::path& file, const std::string& message,
                            int errnum);
};

/// \brief An output that exists and may not be replaced. The library does not know how
/// its caller lets a user replace outputs; the CLI adds that (its `--force`).
class OutputExistsError : public IoError {
public:
  explicit OutputExistsError(const std::filesystem::path& path)
      : IoError(path.string() + ": already exists"), path_(path) {}
  const std::filesystem::path& path() const { return path_; }

private:
  std::filesystem::path path_;
};

/// \brief No X display to render on. The CLI says how to get one (`xvfb-run -a`) and, for
/// the interactive viewer, which commands write images instead.
class DisplayError : public IoError {
public:
  enum class Need { offscreen, window };
  explicit DisplayError(const std::string& message, Need need = Need::offscreen)
      : IoError(message), need_(need) {}
  Need need() const { return need_; }

private:
  Need need_;
};

/// \brief A numerical solver failed (factorisation, non-convergence where it is not a result).
class SolverError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// \brief A mesh or graph does not have the required topology (not closed, cycle, ...).
class TopologyError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

} // namespace artimate
