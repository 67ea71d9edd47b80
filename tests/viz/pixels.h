#pragma once
// Shared by the viz tests: the X display check that skips a rendering test, a guard that
// unsets DISPLAY, and pixel statistics over a PNG decoded by tests/viz/png_decode.h.

#include "viz/png_decode.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <optional>
#include <string>

namespace artimate::test {

inline bool has_display() {
  const char* d = std::getenv("DISPLAY");
  return d != nullptr && *d != '\0';
}

/// Skips the current test without an X server (CTest runs the viz tests under xvfb-run -a).
#define REQUIRE_DISPLAY()                                                                   \
  if (!::artimate::test::has_display()) {                                                   \
    GTEST_SKIP() << "no X display (CTest runs this under xvfb-run -a)";                     \
  }

/// Unsets DISPLAY for its lifetime and restores it afterwards (also when a test fails).
class NoDisplay {
public:
  NoDisplay() {
    if (const char* d = std::getenv("DISPLAY")) {
      saved_ = d;
    }
    unsetenv("DISPLAY");
  }
  ~NoDisplay() {
    if (saved_) {
      setenv("DISPLAY", saved_->c_str(), 1);
    }
  }
  NoDisplay(const NoDisplay&) = delete;
  NoDisplay& operator=(const NoDisplay&) = delete;

private:
  std::optional<std::string> saved_;
};

/// True when every component of `p` is within `tol` of `colour`.
inline bool is_near_colour(const std::array<unsigned char, 3>& p, std::array<int, 3> colour,
                           int tol) {
  return std::abs(p[0] - colour[0]) <= tol && std::abs(p[1] - colour[1]) <= tol &&
         std::abs(p[2] - colour[2]) <= tol;
}

/// Pixels within `tol` (per component) of a colour.
inline std::size_t count_near(const PngImage& img, std::array<int, 3> colour, int tol) {
  std::size_t n = 0;
  for (const auto& p : img.rgb) {
    n += is_near_colour(p, colour, tol) ? 1 : 0;
  }
  return n;
}

} // namespace artimate::test
