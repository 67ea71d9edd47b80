#pragma once
/// \file
/// \brief `FrameSelection`: frames as a user chooses them — single frames, inclusive ranges
/// with a step, or all — held unresolved until the animation's frame count is known. The
/// command line parses the text (apps/cli.h, `parse_frame_selection`); the jobs resolve it.

#include <cstdint>
#include <string>
#include <vector>

namespace artimate::pipeline {

struct FrameSelection {
  /// An inclusive range first..last taken every `step` frames; a single frame has
  /// first == last. `last` must be reached by the step or not, but it must exist.
  struct Range {
    std::int64_t first = 0;
    std::int64_t last = 0;
    std::int64_t step = 1;
  };
  bool all = true;           ///< every frame (the ranges are ignored)
  std::vector<Range> ranges; ///< in the order given
  /// What the selection is called in messages, e.g. the option it came from ("--frames").
  std::string what = "frames";

  static FrameSelection every_frame() { return {}; }
  static FrameSelection of(std::vector<std::int64_t> frames);

  /// \brief The frames in the order given, repeats dropped.
  /// \throws InputError naming `what`, the frame and the valid range 0..num_frames−1 for a
  ///         frame out of range, a range that runs backwards or a step < 1; or when the
  ///         animation has no frames
  std::vector<std::int64_t> resolve(std::int64_t num_frames) const;
};

} // namespace artimate::pipeline
