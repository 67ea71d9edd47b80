#pragma once
/// \file
/// \brief `PointTrajectories`: named points over frames at a fixed rate — the one in-memory
/// shape of a trajectory from ema/ through ik/ and compare/ to pipeline/ (coils, IK targets,
/// virtual coils). A position with a NaN coordinate means "no sample at that frame".
///
/// Layout: frame-major and contiguous, so one frame's points are one P×3 block
/// (`frame(f)`), which is what IK, skinning and the statistics read per frame. Optional unit
/// axes (a coil's orientation) share the layout. Units are the caller's; Artimate keeps
/// metres in the model frame (x forward, y left, z up). `ema::Recording` stays the
/// file-level representation; ema/trajectories.h converts between the two.

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace artimate {

class PointTrajectories {
public:
  using FrameBlock = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>;
  using ConstFrameBlock =
      Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>;

  PointTrajectories() = default;
  /// \brief `num_frames` frames of the named points, every position NaN (missing).
  /// \param rate_hz frames per second, finite and > 0
  /// \param start_time_s time of frame 0 (seconds, the recording's clock)
  /// \param with_axes also hold a unit axis per sample (NaN = none)
  /// \throws InputError for repeated or empty names, a negative frame count, a rate that is
  ///         not finite and > 0, or a start time that is not finite
  PointTrajectories(std::vector<std::string> names, std::int64_t num_frames, double rate_hz,
                    double start_time_s = 0.0, bool with_axes = false);

  std::int64_t num_frames() const { return num_frames_; }
  int num_points() const { return static_cast<int>(names_.size()); }
  const std::vector<std::string>& names() const { return names_; }
  double rate_hz() const { return rate_hz_; }
  double start_time_s() const { return start_time_s_; }
  /// Time of frame f: start_time_s + f / rate_hz, seconds.
  double time_s(std::int64_t f) const { return start_time_s_ + double(f) / rate_hz_; }

  /// Position of point p at frame f (unchecked indices).
  Eigen::Map<Eigen::Vector3d> position(std::int64_t f, int p) { return Eigen::Map<Eigen::Vector3d>(at(f, p)); }
  Eigen::Map<const Eigen::Vector3d> position(std::int64_t f, int p) const {
    return Eigen::Map<const Eigen::Vector3d>(at(f, p));
  }
  /// Whether point p has a sample at frame f (all coordinates finite).
  bool is_valid(std::int64_t f, int p) const { return position(f, p).allFinite(); }
  /// Marks point p missing at frame f (NaN position and axis).
  void clear(std::int64_t f, int p);

  bool has_axes() const { return !axes_.empty(); }
  /// Unit axis of point p at frame f. \pre has_axes()
  Eigen::Map<Eigen::Vector3d> axis(std::int64_t f, int p) { return Eigen::Map<Eigen::Vector3d>(axis_at(f, p)); }
  Eigen::Map<const Eigen::Vector3d> axis(std::int64_t f, int p) const {
    return Eigen::Map<const Eigen::Vector3d>(axis_at(f, p));
  }

  /// The P×3 positions of frame f.
  FrameBlock frame(std::int64_t f) { return FrameBlock(at(f, 0), num_points(), 3); }
  ConstFrameBlock frame(std::int64_t f) const { return ConstFrameBlock(at(f, 0), num_points(), 3); }

  /// Index of the point with this exact name, or −1.
  int find(std::string_view name) const;
  /// Index of the point with this exact name. \throws InputError listing the names
  int index(std::string_view name) const;

  /// \brief The points at `indices` (in that order), all frames.
  /// \throws InputError for an index out of range or repeated
  PointTrajectories select(const std::vector<int>& indices) const;
  /// \brief Points with other names, same data. \throws InputError as the constructor
  void rename(std::vector<std::string> names);
  /// \brief Adds an axis per sample (NaN) if there is none.
  void add_axes();

  /// Number of (frame, point) samples without a position.
  std::int64_t num_missing() const;

private:
  double* at(std::int64_t f, int p) {
    return xyz_.data() + (static_cast<std::size_t>(f) * names_.size() + static_cast<std::size_t>(p)) * 3;
  }
  const double* at(std::int64_t f, int p) const {
    return xyz_.data() + (static_cast<std::size_t>(f) * names_.size() + static_cast<std::size_t>(p)) * 3;
  }
  double* axis_at(std::int64_t f, int p) {
    return axes_.data() + (static_cast<std::size_t>(f) * names_.size() + static_cast<std::size_t>(p)) * 3;
  }
  const double* axis_at(std::int64_t f, int p) const {
    return axes_.data() + (static_cast<std::size_t>(f) * names_.size() + static_cast<std::size_t>(p)) * 3;
  }

  std::vector<std::string> names_;
  std::int64_t num_frames_ = 0;
  double rate_hz_ = 1.0;
  double start_time_s_ = 0.0;
  std::vector<double> xyz_;  // ((f · P) + p) · 3 + k
  std::vector<double> axes_; // same layout, or empty
};

} // namespace artimate
