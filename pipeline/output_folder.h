#pragma once
/// \file
/// \brief The check every job that writes an output folder makes before any work.

#include "core/error.h"

#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>

namespace artimate::pipeline {

/// \throws InputError "<job>: no output folder given" for an empty path; OutputExistsError if
///         `out_dir` exists and !replace
inline void require_output_folder(std::string_view job, const std::filesystem::path& out_dir, bool replace) {
  if (out_dir.empty()) {
    throw InputError(std::string(job) + ": no output folder given");
  }
  std::error_code ec;
  if (std::filesystem::exists(out_dir, ec) && !replace) {
    throw OutputExistsError(out_dir);
  }
}

} // namespace artimate::pipeline
