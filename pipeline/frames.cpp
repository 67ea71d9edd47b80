#include "pipeline/frames.h"

#include "core/error.h"

#include <set>
#include <string>

namespace artimate::pipeline {

FrameSelection FrameSelection::of(std::vector<std::int64_t> frames) {
  FrameSelection s;
  s.all = false;
  for (const std::int64_t f : frames) {
    s.ranges.push_back({f, f, 1});
  }
  return s;
}

std::vector<std::int64_t> FrameSelection::resolve(std::int64_t num_frames) const {
  const std::string& w = what;
  if (num_frames <= 0) {
    throw InputError(w + ": the animation has no frames");
  }
  std::vector<std::int64_t> out;
  if (all) {
    out.resize(static_cast<std::size_t>(num_frames));
    for (std::int64_t f = 0; f < num_frames; ++f) {
      out[static_cast<std::size_t>(f)] = f;
    }
    return out;
  }
  auto check = [&](std::int64_t f) {
    if (f < 0 || f >= num_frames) {
      throw InputError(w + ": frame " + std::to_string(f) + " is out of range (the animation has " +
                       std::to_string(num_frames) + " frames, 0.." + std::to_string(num_frames - 1) + ")");
    }
  };
  std::set<std::int64_t> seen;
  for (const Range& r : ranges) {
    check(r.first);
    check(r.last);
    if (r.last < r.first) {
      throw InputError(w + ": the range " + std::to_string(r.first) + "-" + std::to_string(r.last) +
                       " runs backwards");
    }
    if (r.step < 1) {
      throw InputError(w + ": step " + std::to_string(r.step) + " must be at least 1");
    }
    for (std::int64_t f = r.first; f <= r.last; f += r.step) {
      if (seen.insert(f).second) {
        out.push_back(f);
      }
    }
  }
  return out;
}

} // namespace artimate::pipeline
