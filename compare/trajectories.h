#pragma once
/// \file
/// \brief Trajectory fidelity: how closely the virtual coils (model surface points carried by
/// the skinning) follow the IK targets and the measured coils, per coil, over the whole
/// recording and per segment; and the statistics of the IK solver's per-target residuals.
///
/// Inputs are PointTrajectories (core/trajectories.h) in metres and [frame][target] arrays of
/// residuals; results are in millimetres (field names end in `_mm`). A pair where either
/// side is not finite (a dropped coil, a missing target) is skipped and counted, never
/// repaired. Statistics over no sample are NaN (written as null in JSON).

#include "core/trajectories.h"
#include "ema/segmentation.h"
#include "ik/solver.h"

#include <Eigen/Core>

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace artimate::compare {

/// \brief Distribution of one set of distances, millimetres.
///
/// median and p95 are linearly interpolated order statistics (NumPy's default): with the n
/// sorted values x₀ ≤ … ≤ x_{n−1}, the q-quantile is x at rank q·(n − 1), interpolated
/// between the neighbouring ranks, so the median of an even count is the mean of the two
/// middle values.
struct ErrorStats {
  std::size_t num_samples = 0; ///< distances measured (both sides finite)
  std::size_t num_skipped = 0; ///< pairs left out because a side was not finite
  double rmse_mm = 0.0;        ///< sqrt(Σ d² / n); NaN when num_samples == 0
  double mean_mm = 0.0;        ///< Σ d / n; NaN when num_samples == 0
  double median_mm = 0.0;      ///< 0.5-quantile; NaN when num_samples == 0
  double p95_mm = 0.0;         ///< 0.95-quantile; NaN when num_samples == 0
  double max_mm = 0.0;         ///< largest distance; NaN when num_samples == 0
};

/// \brief One segment's row: the frames whose time falls in [start_s, end_s).
struct SegmentComparison {
  std::string label;            ///< the segment's label, UTF-8, may be empty
  double start_s = 0.0;         ///< seconds, recording clock
  double end_s = 0.0;           ///< seconds, recording clock
  std::size_t first_frame = 0;  ///< first frame in the segment (0 when num_frames == 0)
  std::size_t num_frames = 0;   ///< frames in the segment
  std::vector<ErrorStats> per_coil; ///< aligned with TrajectoryComparison::coils
  ErrorStats pooled;            ///< all coils of the segment pooled
};

/// \brief Result of compare_trajectories().
struct TrajectoryComparison {
  std::vector<std::string> coils;   ///< coil names, in the caller's order
  std::vector<ErrorStats> per_coil; ///< aligned with coils, over all frames
  ErrorStats overall;               ///< every (frame, coil) pair pooled
  std::size_t num_frames = 0;
  double frame_rate_hz = 0.0;
  double start_time_s = 0.0;        ///< time of frame 0, seconds
  std::string tier;                 ///< name of the tier the segments come from ("" if none)
  std::vector<SegmentComparison> segments; ///< one per tier item, in tier order

  /// Index of the coil with this exact name, or nullopt.
  std::optional<std::size_t> coil_index(std::string_view name) const;
  /// Whole-recording statistics of one coil. \throws InputError listing the coil names.
  const ErrorStats& coil(std::string_view name) const;
};

/// \brief Frame timing: frame f is at time start_time_s + f / frame_rate_hz.
struct FrameTiming {
  double frame_rate_hz = 0.0; ///< frames per second, finite and > 0
  double start_time_s = 0.0;  ///< time of frame 0, seconds, finite
};

struct TrajectoryOptions {
  /// Seconds. A frame time within this of a segment boundary counts as on it, so that
  /// start + f / rate rounding (0.29999999999999993 for 0.3) does not move a boundary frame
  /// into the earlier segment. ≥ 0 and well below one frame period.
  double boundary_tolerance_s = 1e-9;
};

/// \brief Per-point distances |model − reference| between two sets of trajectories.
///
/// Used twice by the pipeline: virtual coils against the IK targets, and virtual coils
/// against the measured coils. With a tier, every item gets a row (labels and order as in
/// the tier, empty labels and zero-length intervals included); frame f belongs to the item
/// with start_s ≤ t_f < end_s (half-open, up to boundary_tolerance_s: a frame on a shared
/// boundary belongs to the later segment, a frame at the end of the last interval to none —
/// unlike ema::Tier::index_at(), which closes the last interval).
/// \param reference e.g. the measured coils or IK targets, metres, model frame; its point
///        names name the result's coils
/// \param model the virtual coils: the same points in the same order, the same frames
/// \param tier optional interval tier (seconds, recording clock) for the per-segment rows
/// \throws InputError, before any work, when the two differ in points, frame count, rate or
///         start time, the tolerance is negative or not finite, the tier is a point tier or
///         fails ema::validate().
TrajectoryComparison compare_trajectories(const PointTrajectories& reference,
                                          const PointTrajectories& model,
                                          const TrajectoryOptions& options = {});
TrajectoryComparison compare_trajectories(const PointTrajectories& reference,
                                          const PointTrajectories& model, const ema::Tier& tier,
                                          const TrajectoryOptions& options = {});

// ---- IK residuals ----------------------------------------------------------------------

/// \brief Residual distribution of one IK target node.
struct ResidualStats {
  ErrorStats error;             ///< residual distances, mm; NaN residuals are skipped
  std::size_t num_reached = 0;  ///< frames (of error.num_samples) where the target was reached
  double reached_fraction = 0.0; ///< num_reached / error.num_samples; NaN when no sample
};

/// \brief Result of ik_residual_stats().
struct IkResidualStats {
  std::vector<std::string> nodes;      ///< target node names
  std::vector<ResidualStats> per_node; ///< aligned with nodes
  ResidualStats overall;               ///< all (frame, node) pairs pooled
  std::size_t num_frames = 0;
};

struct IkResidualOptions {
  /// Include the implied jaw·seed targets of attach=jaw nodes (TargetResult::is_jaw_implied);
  /// only used by the ik::SolveResult overload.
  bool include_jaw_implied = true;
};

/// \brief Statistics of per-frame per-target IK residuals.
/// \param nodes target node names, unique
/// \param residuals residuals[f][t]: |target − posed node|, metres, ≥ 0; NaN = no target
///        in that frame (skipped and counted)
/// \param reached reached[f][t]: whether the solver reached target t in frame f; same shape
/// \throws InputError, before any work, when the names repeat, reached has another frame
///         count, a frame's size differs from nodes.size(), or a residual is negative or
///         infinite (naming frame and node).
IkResidualStats ik_residual_stats(const std::vector<std::string>& nodes,
                                  const std::vector<std::vector<double>>& residuals,
                                  const std::vector<std::vector<bool>>& reached);

/// \brief The same from the solver's per-frame results. Nodes are the union of every frame's
/// target nodes in order of first appearance; a node without a target in some frame counts
/// as skipped there.
/// \throws InputError when a frame lists one node twice, or as the overload above.
IkResidualStats ik_residual_stats(const std::vector<ik::SolveResult>& frames,
                                  const IkResidualOptions& options = {});

} // namespace artimate::compare
