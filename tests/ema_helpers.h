#pragma once
// Shared helpers of the EMA reader tests: float32 bit patterns as the writers store them, and
// checks that a reader fails with a FormatError at a given line, leaving its input as it was.

#include "core/error.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <string>

namespace artimate::test {

inline std::uint32_t bits_of(float v) {
  std::uint32_t b;
  std::memcpy(&b, &v, 4);
  return b;
}

/// float32 millimetres of a position in metres, as the writers store them.
inline std::uint32_t mm_bits(double metres) {
  return bits_of(static_cast<float>(metres * 1000.0));
}

/// The FormatError `f` throws; a test failure (and a placeholder error) if it throws
/// something else or nothing.
template <class F>
FormatError format_error_of(F&& f) {
  try {
    f();
  } catch (const FormatError& e) {
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected FormatError, got: " << e.what();
    return FormatError("", "wrong exception");
  }
  ADD_FAILURE() << "expected FormatError, nothing thrown";
  return FormatError("", "no exception");
}

/// Checks that `read(bytes, file)` throws a FormatError at `line` whose detail contains
/// `text` and whose message names `file`, and that `bytes` is unchanged.
template <class Reader>
void expect_format_error_at_line(Reader&& read, const std::string& bytes,
                                 const std::filesystem::path& file, std::int64_t line,
                                 const std::string& text) {
  const std::string copy = bytes;
  EXPECT_THROW(read(bytes, file), FormatError);
  const FormatError e = format_error_of([&] { read(bytes, file); });
  EXPECT_EQ(e.line(), line) << e.what();
  EXPECT_NE(e.detail().find(text), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  EXPECT_EQ(bytes, copy);
}

} // namespace artimate::test
