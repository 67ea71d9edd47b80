#include "compare/trajectories.h"

#include "core/error.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <unordered_map>

namespace artimate::compare {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kMillimetresPerMetre = 1000.0;

std::string in_quotes(std::string_view s) { return "\"" + std::string(s) + "\""; }

std::string list_names(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    out += (i ? ", " : "") + in_quotes(names[i]);
  }
  return names.empty() ? "(none)" : out;
}

std::string number(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

void require_unique(const std::vector<std::string>& names, const char* what, const char* where) {
  std::unordered_map<std::string, std::size_t> seen;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto [it, inserted] = seen.emplace(names[i], i);
    if (!inserted) {
      throw InputError(std::string(where) + ": " + what + " name " + in_quotes(names[i]) +
                       " appears twice (columns " + std::to_string(it->second) + " and " +
                       std::to_string(i) + "); expected unique names");
    }
  }
}

/// Linearly interpolated q-quantile of sorted values (NumPy's default, Hyndman & Fan type 7).
double quantile_sorted(const std::vector<double>& sorted, double q) {
  const double h = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  const double frac = h - static_cast<double>(lo);
  // The fraction-zero case returns the order statistic itself, exactly.
  return frac == 0.0 ? sorted[lo] : sorted[lo] + frac * (sorted[hi] - sorted[lo]);
}

/// Statistics of distances in metres (taken by value: sorted in place), reported in mm.
ErrorStats make_stats(std::vector<double> distances_m, std::size_t num_skipped) {
  ErrorStats s;
  s.num_samples = distances_m.size();
  s.num_skipped = num_skipped;
  if (distances_m.empty()) {
    s.rmse_mm = s.mean_mm = s.median_mm = s.p95_mm = s.max_mm = kNaN;
    return s;
  }
  std::sort(distances_m.begin(), distances_m.end());
  double sum = 0.0;
  double sum_sq = 0.0;
  for (const double d : distances_m) {
    sum += d;
    sum_sq += d * d;
  }
  const auto n = static_cast<double>(distances_m.size());
  s.rmse_mm = std::sqrt(sum_sq / n) * kMillimetresPerMetre;
  s.mean_mm = sum / n * kMillimetresPerMetre;
  s.median_mm = quantile_sorted(distances_m, 0.5) * kMillimetresPerMetre;
  s.p95_mm = quantile_sorted(distances_m, 0.95) * kMillimetresPerMetre;
  s.max_mm = distances_m.back() * kMillimetresPerMetre;
  return s;
}

/// Distances d[f][c] (metres, row-major frames × columns), NaN where skipped.
class DistanceTable {
public:
  DistanceTable(std::size_t frames, std::size_t columns)
      : columns_(columns), values_(frames * columns, kNaN) {}
  double& at(std::size_t f, std::size_t c) { return values_[f * columns_ + c]; }
  double at(std::size_t f, std::size_t c) const { return values_[f * columns_ + c]; }

  /// Column c over frames [first, first + count).
  ErrorStats column_stats(std::size_t c, std::size_t first, std::size_t count) const {
    std::vector<double> d;
    d.reserve(count);
    std::size_t skipped = 0;
    for (std::size_t f = first; f < first + count; ++f) {
      const double v = at(f, c);
      if (std::isnan(v)) {
        ++skipped;
      } else {
        d.push_back(v);
      }
    }
    return make_stats(std::move(d), skipped);
  }
  /// Every column over frames [first, first + count).
  ErrorStats pooled_stats(std::size_t first, std::size_t count) const {
    std::vector<double> d;
    d.reserve(count * columns_);
    std::size_t skipped = 0;
    for (std::size_t i = first * columns_; i < (first + count) * columns_; ++i) {
      if (std::isnan(values_[i])) {
        ++skipped;
      } else {
        d.push_back(values_[i]);
      }
    }
    return make_stats(std::move(d), skipped);
  }

private:
  std::size_t columns_;
  std::vector<double> values_;
};

void require_trajectory_inputs(const PointTrajectories& reference, const PointTrajectories& model,
                               const TrajectoryOptions& options) {
  const char* where = "compare_trajectories";
  if (reference.names() != model.names()) {
    throw InputError(std::string(where) + ": the reference's points " + list_names(reference.names()) +
                     " differ from the model's " + list_names(model.names()) +
                     "; expected the same points in the same order");
  }
  if (reference.num_frames() != model.num_frames()) {
    throw InputError(std::string(where) + ": reference has " + std::to_string(reference.num_frames()) +
                     " frames but model has " + std::to_string(model.num_frames()) +
                     "; expected the same frame count");
  }
  if (reference.rate_hz() != model.rate_hz() || reference.start_time_s() != model.start_time_s()) {
    throw InputError(std::string(where) + ": reference at " + number(reference.rate_hz()) +
                     " Hz from " + number(reference.start_time_s()) + " s, model at " +
                     number(model.rate_hz()) + " Hz from " + number(model.start_time_s()) +
                     " s; expected the same frame times");
  }
  if (!std::isfinite(options.boundary_tolerance_s) || options.boundary_tolerance_s < 0.0) {
    throw InputError(std::string(where) + ": boundary_tolerance_s " +
                     number(options.boundary_tolerance_s) + "; expected a finite value >= 0");
  }
}

TrajectoryComparison compare_impl(const PointTrajectories& reference, const PointTrajectories& model,
                                  const ema::Tier* tier, const TrajectoryOptions& options) {
  require_trajectory_inputs(reference, model, options);
  const std::vector<std::string>& coils = reference.names();
  if (tier) {
    if (!tier->is_interval) {
      throw InputError("compare_trajectories: tier " + in_quotes(tier->name) +
                       " is a point tier; expected an interval tier for per-segment rows");
    }
    ema::validate(*tier);
  }

  const auto num_frames = static_cast<std::size_t>(reference.num_frames());
  const std::size_t num_coils = coils.size();
  DistanceTable table(num_frames, num_coils);
  for (std::size_t f = 0; f < num_frames; ++f) {
    for (std::size_t c = 0; c < num_coils; ++c) {
      const Eigen::Vector3d a = reference.position(static_cast<std::int64_t>(f), static_cast<int>(c));
      const Eigen::Vector3d b = model.position(static_cast<std::int64_t>(f), static_cast<int>(c));
      if (a.allFinite() && b.allFinite()) {
        table.at(f, c) = (b - a).norm();
      }
    }
  }
  const FrameTiming timing{reference.rate_hz(), reference.start_time_s()};

  TrajectoryComparison result;
  result.coils = coils;
  result.num_frames = num_frames;
  result.frame_rate_hz = timing.frame_rate_hz;
  result.start_time_s = timing.start_time_s;
  result.per_coil.reserve(num_coils);
  for (std::size_t c = 0; c < num_coils; ++c) {
    result.per_coil.push_back(table.column_stats(c, 0, num_frames));
  }
  result.overall = table.pooled_stats(0, num_frames);

  if (tier) {
    result.tier = tier->name;
    const std::vector<ema::Segment>& items = tier->items;
    const double tol = options.boundary_tolerance_s;
    // Frame times increase with f and the items are sorted and disjoint, so one pass with a
    // moving item index assigns every frame; frames in one item are contiguous.
    std::vector<std::size_t> first(items.size(), 0);
    std::vector<std::size_t> count(items.size(), 0);
    std::size_t k = 0;
    for (std::size_t f = 0; f < num_frames && k < items.size(); ++f) {
      const double t = timing.start_time_s + static_cast<double>(f) / timing.frame_rate_hz;
      while (k < items.size() && t >= items[k].end_s - tol) {
        ++k;
      }
      if (k < items.size() && t >= items[k].start_s - tol) {
        if (count[k] == 0) {
          first[k] = f;
        }
        ++count[k];
      }
    }
    result.segments.reserve(items.size());
    for (std::size_t i = 0; i < items.size(); ++i) {
      SegmentComparison row;
      row.label = items[i].label;
      row.start_s = items[i].start_s;
      row.end_s = items[i].end_s;
      row.first_frame = first[i];
      row.num_frames = count[i];
      row.per_coil.reserve(num_coils);
      for (std::size_t c = 0; c < num_coils; ++c) {
        row.per_coil.push_back(table.column_stats(c, first[i], count[i]));
      }
      row.pooled = table.pooled_stats(first[i], count[i]);
      result.segments.push_back(std::move(row));
    }
  }
  return result;
}

} // namespace

std::optional<std::size_t> TrajectoryComparison::coil_index(std::string_view name) const {
  for (std::size_t i = 0; i < coils.size(); ++i) {
    if (coils[i] == name) {
      return i;
    }
  }
  return std::nullopt;
}

const ErrorStats& TrajectoryComparison::coil(std::string_view name) const {
  const auto i = coil_index(name);
  if (!i || *i >= per_coil.size()) {
    throw InputError("TrajectoryComparison: no coil " + in_quotes(name) + "; coils are " +
                     list_names(coils));
  }
  return per_coil[*i];
}

TrajectoryComparison compare_trajectories(const PointTrajectories& reference,
                                          const PointTrajectories& model,
                                          const TrajectoryOptions& options) {
  return compare_impl(reference, model, nullptr, options);
}

TrajectoryComparison compare_trajectories(const PointTrajectories& reference,
                                          const PointTrajectories& model, const ema::Tier& tier,
                                          const TrajectoryOptions& options) {
  return compare_impl(reference, model, &tier, options);
}

// ---- IK residuals ----------------------------------------------------------------------

namespace {

ResidualStats make_residual_stats(std::vector<double> residuals_m, std::size_t num_skipped,
                                  std::size_t num_reached) {
  ResidualStats s;
  s.num_reached = num_reached;
  s.error = make_stats(std::move(residuals_m), num_skipped);
  s.reached_fraction = s.error.num_samples == 0
                           ? kNaN
                           : static_cast<double>(num_reached) /
                                 static_cast<double>(s.error.num_samples);
  return s;
}

} // namespace

IkResidualStats ik_residual_stats(const std::vector<std::string>& nodes,
                                  const std::vector<std::vector<double>>& residuals,
                                  const std::vector<std::vector<bool>>& reached) {
  const char* where = "ik_residual_stats";
  require_unique(nodes, "node", where);
  if (residuals.size() != reached.size()) {
    throw InputError(std::string(where) + ": residuals have " + std::to_string(residuals.size()) +
                     " frames but reached flags have " + std::to_string(reached.size()) +
                     "; expected the same frame count");
  }
  for (std::size_t f = 0; f < residuals.size(); ++f) {
    if (residuals[f].size() != nodes.size() || reached[f].size() != nodes.size()) {
      throw InputError(std::string(where) + ": frame " + std::to_string(f) + " has " +
                       std::to_string(residuals[f].size()) + " residuals and " +
                       std::to_string(reached[f].size()) + " reached flags; expected " +
                       std::to_string(nodes.size()) + " (one per node name)");
    }
    for (std::size_t t = 0; t < nodes.size(); ++t) {
      const double r = residuals[f][t];
      if (!std::isnan(r) && (r < 0.0 || std::isinf(r))) {
        throw InputError(std::string(where) + ": residual of node " + in_quotes(nodes[t]) +
                         " at frame " + std::to_string(f) + " is " + number(r) +
                         "; expected a finite distance >= 0 in metres, or NaN for no target");
      }
    }
  }

  IkResidualStats result;
  result.nodes = nodes;
  result.num_frames = residuals.size();
  std::vector<double> all;
  all.reserve(residuals.size() * nodes.size());
  std::size_t all_skipped = 0;
  std::size_t all_reached = 0;
  result.per_node.reserve(nodes.size());
  for (std::size_t t = 0; t < nodes.size(); ++t) {
    std::vector<double> d;
    d.reserve(residuals.size());
    std::size_t skipped = 0;
    std::size_t num_reached = 0;
    for (std::size_t f = 0; f < residuals.size(); ++f) {
      const double r = residuals[f][t];
      if (std::isnan(r)) {
        ++skipped;
        continue;
      }
      d.push_back(r);
      num_reached += reached[f][t] ? 1 : 0;
    }
    all.insert(all.end(), d.begin(), d.end());
    all_skipped += skipped;
    all_reached += num_reached;
    result.per_node.push_back(make_residual_stats(std::move(d), skipped, num_reached));
  }
  result.overall = make_residual_stats(std::move(all), all_skipped, all_reached);
  return result;
}

IkResidualStats ik_residual_stats(const std::vector<ik::SolveResult>& frames,
                                  const IkResidualOptions& options) {
  std::vector<std::string> nodes;
  std::unordered_map<std::string, std::size_t> column;
  for (const ik::SolveResult& frame : frames) {
    for (const ik::TargetResult& target : frame.targets) {
      if (!options.include_jaw_implied && target.is_jaw_implied) {
        continue;
      }
      if (column.emplace(target.node, nodes.size()).second) {
        nodes.push_back(target.node);
      }
    }
  }
  std::vector<std::vector<double>> residuals(frames.size(),
                                             std::vector<double>(nodes.size(), kNaN));
  std::vector<std::vector<bool>> reached(frames.size(), std::vector<bool>(nodes.size(), false));
  for (std::size_t f = 0; f < frames.size(); ++f) {
    std::vector<bool> seen(nodes.size(), false);
    for (const ik::TargetResult& target : frames[f].targets) {
      if (!options.include_jaw_implied && target.is_jaw_implied) {
        continue;
      }
      const std::size_t t = column.at(target.node);
      if (seen[t]) {
        throw InputError("ik_residual_stats: frame " + std::to_string(f) + " lists node " +
                         in_quotes(target.node) + " twice; expected at most one target per node");
      }
      seen[t] = true;
      residuals[f][t] = target.residual;
      reached[f][t] = target.reached;
    }
  }
  return ik_residual_stats(nodes, residuals, reached);
}

} // namespace artimate::compare
