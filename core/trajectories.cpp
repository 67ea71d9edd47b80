#include "core/trajectories.h"

#include "core/error.h"

#include <cmath>
#include <limits>
#include <set>

namespace artimate {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void check_names(const std::vector<std::string>& names) {
  std::set<std::string_view> seen;
  for (const std::string& n : names) {
    if (n.empty()) {
      throw InputError("trajectories: a point has an empty name");
    }
    if (!seen.insert(n).second) {
      throw InputError("trajectories: the point name '" + n + "' is used twice");
    }
  }
}

} // namespace

PointTrajectories::PointTrajectories(std::vector<std::string> names, std::int64_t num_frames,
                                     double rate_hz, double start_time_s, bool with_axes)
    : names_(std::move(names)), num_frames_(num_frames), rate_hz_(rate_hz),
      start_time_s_(start_time_s) {
  check_names(names_);
  if (num_frames < 0) {
    throw InputError("trajectories: " + std::to_string(num_frames) + " frames");
  }
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) {
    throw InputError("trajectories: frame rate " + std::to_string(rate_hz) +
                     " Hz (expected a finite rate > 0)");
  }
  if (!std::isfinite(start_time_s)) {
    throw InputError("trajectories: the start time is not finite");
  }
  xyz_.assign(static_cast<std::size_t>(num_frames) * names_.size() * 3, kNaN);
  if (with_axes) {
    add_axes();
  }
}

void PointTrajectories::clear(std::int64_t f, int p) {
  position(f, p).setConstant(kNaN);
  if (has_axes()) {
    axis(f, p).setConstant(kNaN);
  }
}

int PointTrajectories::find(std::string_view name) const {
  for (std::size_t i = 0; i < names_.size(); ++i) {
    if (names_[i] == name) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

int PointTrajectories::index(std::string_view name) const {
  const int i = find(name);
  if (i < 0) {
    std::string list;
    for (const std::string& n : names_) {
      list += (list.empty() ? "" : ", ") + n;
    }
    throw InputError("trajectories: no point named '" + std::string(name) + "' (points: " + list + ")");
  }
  return i;
}

PointTrajectories PointTrajectories::select(const std::vector<int>& indices) const {
  std::vector<std::string> names;
  for (const int i : indices) {
    if (i < 0 || i >= num_points()) {
      throw InputError("trajectories: point index " + std::to_string(i) + " is out of range 0.." +
                       std::to_string(num_points() - 1));
    }
    names.push_back(names_[static_cast<std::size_t>(i)]);
  }
  PointTrajectories out(std::move(names), num_frames_, rate_hz_, start_time_s_, has_axes());
  for (std::int64_t f = 0; f < num_frames_; ++f) {
    for (std::size_t k = 0; k < indices.size(); ++k) {
      out.position(f, static_cast<int>(k)) = position(f, indices[k]);
      if (has_axes()) {
        out.axis(f, static_cast<int>(k)) = axis(f, indices[k]);
      }
    }
  }
  return out;
}

void PointTrajectories::rename(std::vector<std::string> names) {
  if (names.size() != names_.size()) {
    throw InputError("trajectories: " + std::to_string(names.size()) + " names for " +
                     std::to_string(names_.size()) + " points");
  }
  check_names(names);
  names_ = std::move(names);
}

void PointTrajectories::add_axes() {
  if (axes_.empty()) {
    axes_.assign(xyz_.size(), kNaN);
  }
}

std::int64_t PointTrajectories::num_missing() const {
  std::int64_t n = 0;
  for (std::int64_t f = 0; f < num_frames_; ++f) {
    for (int p = 0; p < num_points(); ++p) {
      n += is_valid(f, p) ? 0 : 1;
    }
  }
  return n;
}

} // namespace artimate
