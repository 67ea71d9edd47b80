#include "compare/trajectories.h"

#include "core/error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace artimate::compare {
namespace {

/// The points of `frames` (one row per frame, one column per name) as PointTrajectories.
PointTrajectories points(const std::vector<std::string>& names,
                         const std::vector<std::vector<Eigen::Vector3d>>& frames, const FrameTiming& t) {
  PointTrajectories out(names, static_cast<std::int64_t>(frames.size()), t.frame_rate_hz, t.start_time_s);
  for (std::size_t f = 0; f < frames.size(); ++f) {
    if (frames[f].size() != names.size()) {
      throw InputError("frame " + std::to_string(f) + " has " + std::to_string(frames[f].size()) +
                       " points for " + std::to_string(names.size()) + " names");
    }
    for (std::size_t c = 0; c < names.size(); ++c) {
      out.position(static_cast<std::int64_t>(f), static_cast<int>(c)) = frames[f][c];
    }
  }
  return out;
}

/// compare_trajectories on frames written as nested vectors.
TrajectoryComparison compare(const std::vector<std::string>& names,
                             const std::vector<std::vector<Eigen::Vector3d>>& reference,
                             const std::vector<std::vector<Eigen::Vector3d>>& model, const FrameTiming& t,
                             const TrajectoryOptions& options = {}) {
  return compare_trajectories(points(names, reference, t), points(names, model, t), options);
}
TrajectoryComparison compare(const std::vector<std::string>& names,
                             const std::vector<std::vector<Eigen::Vector3d>>& reference,
                             const std::vector<std::vector<Eigen::Vector3d>>& model, const FrameTiming& t,
                             const ema::Tier& tier, const TrajectoryOptions& options = {}) {
  return compare_trajectories(points(names, reference, t), points(names, model, t), tier, options);
}

using Frames = std::vector<std::vector<Eigen::Vector3d>>;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kTol = 1e-12; // mm; the inputs are metres, scaled by 1000

const Eigen::Vector3d kNaNPoint(kNaN, kNaN, kNaN);

/// One coil per entry of `errors_mm[c]`: reference at a fixed point, model displaced by the
/// given error (alternating axes so the norm, not one component, is tested).
void make_pair(const std::vector<std::vector<double>>& errors_mm, Frames& reference,
               Frames& model) {
  const std::size_t frames = errors_mm.empty() ? 0 : errors_mm[0].size();
  reference.assign(frames, std::vector<Eigen::Vector3d>(errors_mm.size()));
  model = reference;
  for (std::size_t c = 0; c < errors_mm.size(); ++c) {
    for (std::size_t f = 0; f < frames; ++f) {
      const Eigen::Vector3d base(-0.04 + 0.01 * static_cast<double>(c), 0.002, 0.01);
      Eigen::Vector3d direction = Eigen::Vector3d::Zero();
      direction[static_cast<int>((f + c) % 3)] = (f % 2 == 0) ? 1.0 : -1.0;
      reference[f][c] = base;
      model[f][c] = base + direction * errors_mm[c][f] * 1e-3;
    }
  }
}

TEST(TrajectoryTest, hand_computed_rmse_median_max) {
  Frames reference, model;
  make_pair({{1.0, 2.0, 3.0, 4.0}}, reference, model);
  const TrajectoryComparison r =
      compare({"TTipC"}, reference, model, FrameTiming{100.0, 0.0});
  ASSERT_EQ(r.per_coil.size(), 1u);
  const ErrorStats& s = r.per_coil[0];
  EXPECT_EQ(s.num_samples, 4u);
  EXPECT_EQ(s.num_skipped, 0u);
  EXPECT_NEAR(s.rmse_mm, std::sqrt(7.5), kTol); // (1 + 4 + 9 + 16) / 4 = 7.5
  EXPECT_NEAR(s.mean_mm, 2.5, kTol);
  EXPECT_NEAR(s.median_mm, 2.5, kTol);  // mean of the two middle values
  EXPECT_NEAR(s.p95_mm, 3.85, kTol);    // rank 0.95·3 = 2.85: 3 + 0.85·(4 − 3)
  EXPECT_NEAR(s.max_mm, 4.0, kTol);
  EXPECT_EQ(r.num_frames, 4u);
  EXPECT_EQ(r.frame_rate_hz, 100.0);
  EXPECT_TRUE(r.segments.empty());
  EXPECT_TRUE(r.tier.empty());
}

TEST(TrajectoryTest, odd_count_median_is_middle_value) {
  Frames reference, model;
  make_pair({{5.0, 1.0, 3.0}}, reference, model);
  const TrajectoryComparison r =
      compare({"c"}, reference, model, FrameTiming{200.0, 0.0});
  EXPECT_NEAR(r.per_coil[0].median_mm, 3.0, kTol);
  EXPECT_NEAR(r.per_coil[0].max_mm, 5.0, kTol);
  EXPECT_NEAR(r.per_coil[0].rmse_mm, std::sqrt(35.0 / 3.0), kTol);
}

TEST(TrajectoryTest, overall_pools_all_coils) {
  Frames reference, model;
  make_pair({{1.0, 2.0}, {3.0, 4.0}}, reference, model);
  const TrajectoryComparison r =
      compare({"A", "B"}, reference, model, FrameTiming{100.0, 0.0});
  EXPECT_NEAR(r.per_coil[0].rmse_mm, std::sqrt(2.5), kTol);
  EXPECT_NEAR(r.per_coil[1].rmse_mm, std::sqrt(12.5), kTol);
  EXPECT_EQ(r.overall.num_samples, 4u);
  EXPECT_NEAR(r.overall.rmse_mm, std::sqrt(7.5), kTol);
  EXPECT_NEAR(r.overall.median_mm, 2.5, kTol);
  EXPECT_NEAR(r.overall.max_mm, 4.0, kTol);
  EXPECT_NEAR(r.coil("B").max_mm, 4.0, kTol);
  EXPECT_EQ(r.coil_index("B"), std::optional<std::size_t>(1));
  EXPECT_FALSE(r.coil_index("C").has_value());
  EXPECT_THROW(r.coil("C"), InputError);
}

TEST(TrajectoryTest, skips_and_counts_non_finite_pairs) {
  Frames reference, model;
  make_pair({{1.0, 2.0, 3.0, 4.0}, {1.0, 1.0, 1.0, 1.0}}, reference, model);
  reference[1][0] = kNaNPoint;                               // reference side missing
  model[3][0].y() = kNaN;                                    // one model component missing
  model[0][1].z() = std::numeric_limits<double>::infinity(); // not finite either
  reference[2][1] = kNaNPoint;
  model[2][1] = kNaNPoint; // both sides: still one skipped pair
  const TrajectoryComparison r =
      compare({"A", "B"}, reference, model, FrameTiming{100.0, 0.0});
  const ErrorStats& a = r.per_coil[0];
  EXPECT_EQ(a.num_samples, 2u);
  EXPECT_EQ(a.num_skipped, 2u);
  EXPECT_NEAR(a.rmse_mm, std::sqrt((1.0 + 9.0) / 2.0), kTol);
  EXPECT_NEAR(a.median_mm, 2.0, kTol);
  EXPECT_NEAR(a.max_mm, 3.0, kTol);
  const ErrorStats& b = r.per_coil[1];
  EXPECT_EQ(b.num_samples, 2u);
  EXPECT_EQ(b.num_skipped, 2u);
  EXPECT_NEAR(b.rmse_mm, 1.0, kTol);
  EXPECT_EQ(r.overall.num_samples, 4u);
  EXPECT_EQ(r.overall.num_skipped, 4u);
  EXPECT_NEAR(r.overall.rmse_mm, std::sqrt((1.0 + 9.0 + 1.0 + 1.0) / 4.0), kTol);
}

TEST(TrajectoryTest, coil_without_samples_has_nan_statistics) {
  Frames reference, model;
  make_pair({{1.0, 2.0}}, reference, model);
  reference[0][0] = kNaNPoint;
  reference[1][0] = kNaNPoint;
  const TrajectoryComparison r =
      compare({"A"}, reference, model, FrameTiming{100.0, 0.0});
  EXPECT_EQ(r.per_coil[0].num_samples, 0u);
  EXPECT_EQ(r.per_coil[0].num_skipped, 2u);
  EXPECT_TRUE(std::isnan(r.per_coil[0].rmse_mm));
  EXPECT_TRUE(std::isnan(r.per_coil[0].median_mm));
  EXPECT_TRUE(std::isnan(r.per_coil[0].max_mm));
}

TEST(TrajectoryTest, empty_recording_gives_empty_statistics) {
  const TrajectoryComparison r =
      compare({"A"}, Frames{}, Frames{}, FrameTiming{100.0, 0.0});
  EXPECT_EQ(r.num_frames, 0u);
  EXPECT_EQ(r.per_coil[0].num_samples, 0u);
  EXPECT_EQ(r.per_coil[0].num_skipped, 0u);
  EXPECT_TRUE(std::isnan(r.overall.rmse_mm));
}

ema::Tier tier_of(std::vector<ema::Segment> items) {
  ema::Tier t;
  t.name = "phones";
  t.items = std::move(items);
  return t;
}

TEST(TrajectoryTest, segments_are_half_open_intervals) {
  // 10 frames at 10 Hz from t = 0: frame f at f/10 s, error (f + 1) mm.
  Frames reference, model;
  make_pair({{1, 2, 3, 4, 5, 6, 7, 8, 9, 10}}, reference, model);
  const ema::Tier tier = tier_of({{0.0, 0.3, "a"},   // frames 0, 1, 2 (0.3 is the next one's)
                                  {0.3, 0.3, "z"},   // zero-length: no frame
                                  {0.3, 0.7, "b"},   // frames 3..6; 0.7 falls in the gap
                                  {0.8, 0.9, ""}});  // frame 8; 0.9 is the last end: no segment
  const TrajectoryComparison r =
      compare({"A"}, reference, model, FrameTiming{10.0, 0.0}, tier);
  EXPECT_EQ(r.tier, "phones");
  ASSERT_EQ(r.segments.size(), 4u);

  const SegmentComparison& a = r.segments[0];
  EXPECT_EQ(a.label, "a");
  EXPECT_EQ(a.start_s, 0.0);
  EXPECT_EQ(a.end_s, 0.3);
  EXPECT_EQ(a.first_frame, 0u);
  EXPECT_EQ(a.num_frames, 3u);
  ASSERT_EQ(a.per_coil.size(), 1u);
  EXPECT_NEAR(a.per_coil[0].rmse_mm, std::sqrt((1.0 + 4.0 + 9.0) / 3.0), kTol);
  EXPECT_NEAR(a.pooled.rmse_mm, std::sqrt((1.0 + 4.0 + 9.0) / 3.0), kTol);

  EXPECT_EQ(r.segments[1].label, "z");
  EXPECT_EQ(r.segments[1].num_frames, 0u);
  EXPECT_TRUE(std::isnan(r.segments[1].per_coil[0].rmse_mm));

  const SegmentComparison& b = r.segments[2];
  EXPECT_EQ(b.first_frame, 3u);
  EXPECT_EQ(b.num_frames, 4u);
  EXPECT_NEAR(b.per_coil[0].rmse_mm, std::sqrt((16.0 + 25.0 + 36.0 + 49.0) / 4.0), kTol);
  EXPECT_NEAR(b.per_coil[0].max_mm, 7.0, kTol);

  const SegmentComparison& c = r.segments[3];
  EXPECT_EQ(c.label, "");
  EXPECT_EQ(c.first_frame, 8u);
  EXPECT_EQ(c.num_frames, 1u);
  EXPECT_NEAR(c.per_coil[0].rmse_mm, 9.0, kTol);

  // Whole-recording rows are not affected by the segmentation.
  EXPECT_EQ(r.per_coil[0].num_samples, 10u);
}

TEST(TrajectoryTest, boundary_tolerance_absorbs_frame_time_rounding) {
  // Start 0.1 s at 10 Hz: frame 7 is at 0.1 + 0.7 = 0.7999999999999999 in doubles.
  ASSERT_LT(0.1 + 7.0 / 10.0, 0.8);
  Frames reference, model;
  make_pair({{1, 2, 3, 4, 5, 6, 7, 8, 9, 10}}, reference, model);
  const ema::Tier tier = tier_of({{0.1, 0.8, "a"}, {0.8, 2.0, "b"}});
  const TrajectoryComparison r =
      compare({"A"}, reference, model, FrameTiming{10.0, 0.1}, tier);
  EXPECT_EQ(r.segments[0].num_frames, 7u); // frames 0..6
  EXPECT_EQ(r.segments[1].first_frame, 7u);
  EXPECT_EQ(r.segments[1].num_frames, 3u);

  TrajectoryOptions exact;
  exact.boundary_tolerance_s = 0.0;
  const TrajectoryComparison e =
      compare({"A"}, reference, model, FrameTiming{10.0, 0.1}, tier, exact);
  EXPECT_EQ(e.segments[0].num_frames, 8u); // the rounded time falls before 0.8
  EXPECT_EQ(e.segments[1].first_frame, 8u);
}

TEST(TrajectoryTest, segments_before_and_after_the_recording_get_no_frames) {
  Frames reference, model;
  make_pair({{1, 2, 3}}, reference, model); // frames at 1.00, 1.01, 1.02 s
  const ema::Tier tier = tier_of({{0.0, 0.5, "pre"}, {1.005, 1.015, "mid"}, {5.0, 6.0, "post"}});
  const TrajectoryComparison r =
      compare({"A"}, reference, model, FrameTiming{100.0, 1.0}, tier);
  EXPECT_EQ(r.segments[0].num_frames, 0u);
  EXPECT_EQ(r.segments[1].first_frame, 1u);
  EXPECT_EQ(r.segments[1].num_frames, 1u);
  EXPECT_NEAR(r.segments[1].per_coil[0].rmse_mm, 2.0, kTol);
  EXPECT_EQ(r.segments[2].num_frames, 0u);
}

TEST(TrajectoryTest, rejects_bad_input_and_leaves_it_unchanged) {
  Frames reference, model;
  make_pair({{1.0, 2.0, 3.0}, {1.0, 1.0, 1.0}}, reference, model);
  const std::vector<std::string> coils = {"A", "B"};
  const Frames reference0 = reference;
  const Frames model0 = model;
  const FrameTiming ok{100.0, 0.0};
  const auto nan = kNaN;
  const auto inf = std::numeric_limits<double>::infinity();

  Frames short_model = model;
  short_model.pop_back();
  const Frames short_model0 = short_model;
  EXPECT_THROW(compare(coils, reference, short_model, ok), InputError);
  EXPECT_EQ(short_model, short_model0);

  Frames ragged = model;
  ragged[1].pop_back();
  const Frames ragged0 = ragged;
  EXPECT_THROW(compare(coils, reference, ragged, ok), InputError);
  EXPECT_THROW(compare(coils, ragged, model, ok), InputError);
  EXPECT_EQ(ragged, ragged0);

  EXPECT_THROW(compare({"A"}, reference, model, ok), InputError);
  EXPECT_THROW(compare({"A", "A"}, reference, model, ok), InputError);
  EXPECT_THROW(compare(coils, reference, model, FrameTiming{0.0, 0.0}), InputError);
  EXPECT_THROW(compare(coils, reference, model, FrameTiming{-100.0, 0.0}),
               InputError);
  EXPECT_THROW(compare(coils, reference, model, FrameTiming{nan, 0.0}), InputError);
  EXPECT_THROW(compare(coils, reference, model, FrameTiming{inf, 0.0}), InputError);
  EXPECT_THROW(compare(coils, reference, model, FrameTiming{100.0, nan}),
               InputError);
  TrajectoryOptions bad_tolerance;
  bad_tolerance.boundary_tolerance_s = -1e-9;
  EXPECT_THROW(compare(coils, reference, model, ok, bad_tolerance), InputError);

  ema::Tier points = tier_of({{0.01, 0.01, "p"}});
  points.is_interval = false;
  const ema::Tier points0 = points;
  EXPECT_THROW(compare(coils, reference, model, ok, points), InputError);
  EXPECT_EQ(points, points0);
  const ema::Tier unsorted = tier_of({{0.5, 0.6, "b"}, {0.0, 0.1, "a"}});
  const ema::Tier unsorted0 = unsorted;
  EXPECT_THROW(compare(coils, reference, model, ok, unsorted), InputError);
  EXPECT_EQ(unsorted, unsorted0);

  EXPECT_EQ(reference, reference0);
  EXPECT_EQ(model, model0);
  EXPECT_EQ(coils, (std::vector<std::string>{"A", "B"}));
}

TEST(TrajectoryTest, error_messages_name_the_problem) {
  Frames reference, model;
  make_pair({{1.0, 2.0}}, reference, model);
  try {
    compare({"A"}, reference, model, FrameTiming{0.0, 0.0});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame rate 0"), std::string::npos) << e.what();
  }
  model[1].push_back(Eigen::Vector3d::Zero());
  try {
    compare({"A"}, reference, model, FrameTiming{100.0, 0.0});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("model frame 1 has 2 coils; expected 1"),
              std::string::npos)
        << e.what();
  }
}

// ---- IK residuals ------------------------------------------------------------------------

TEST(TrajectoryTest, ik_residual_statistics_per_node) {
  const std::vector<std::string> nodes = {"TTipC", "TMidC"};
  const std::vector<std::vector<double>> residuals = {
      {0.001, 0.0}, {0.002, kNaN}, {0.003, 0.0005}, {0.004, 0.0}};
  const std::vector<std::vector<bool>> reached = {
      {true, true}, {true, true}, {false, false}, {false, true}};
  const IkResidualStats r = ik_residual_stats(nodes, residuals, reached);
  EXPECT_EQ(r.num_frames, 4u);
  ASSERT_EQ(r.per_node.size(), 2u);
  const ResidualStats& tip = r.per_node[0];
  EXPECT_EQ(tip.error.num_samples, 4u);
  EXPECT_NEAR(tip.error.mean_mm, 2.5, kTol);
  EXPECT_NEAR(tip.error.median_mm, 2.5, kTol);
  EXPECT_NEAR(tip.error.p95_mm, 3.85, kTol);
  EXPECT_NEAR(tip.error.max_mm, 4.0, kTol);
  EXPECT_EQ(tip.num_reached, 2u);
  EXPECT_DOUBLE_EQ(tip.reached_fraction, 0.5);

  const ResidualStats& mid = r.per_node[1];
  EXPECT_EQ(mid.error.num_samples, 3u);
  EXPECT_EQ(mid.error.num_skipped, 1u);
  EXPECT_EQ(mid.num_reached, 2u); // the skipped frame's flag does not count
  EXPECT_DOUBLE_EQ(mid.reached_fraction, 2.0 / 3.0);
  EXPECT_NEAR(mid.error.median_mm, 0.0, kTol);
  EXPECT_NEAR(mid.error.max_mm, 0.5, kTol);

  EXPECT_EQ(r.overall.error.num_samples, 7u);
  EXPECT_EQ(r.overall.error.num_skipped, 1u);
  EXPECT_EQ(r.overall.num_reached, 4u);
  EXPECT_NEAR(r.overall.error.max_mm, 4.0, kTol);
  EXPECT_NEAR(r.overall.error.median_mm, 1.0, kTol); // sorted 0, 0, 0.5, 1, 2, 3, 4
}

TEST(TrajectoryTest, ik_residuals_reject_bad_input_unchanged) {
  const std::vector<std::string> nodes = {"A", "B"};
  std::vector<std::vector<double>> residuals = {{0.001, 0.002}, {0.003, 0.004}};
  std::vector<std::vector<bool>> reached = {{true, false}, {false, true}};
  const auto residuals0 = residuals;
  const auto reached0 = reached;
  EXPECT_THROW(ik_residual_stats({"A", "A"}, residuals, reached), InputError);
  EXPECT_THROW(ik_residual_stats({"A"}, residuals, reached), InputError);
  EXPECT_THROW(ik_residual_stats(nodes, residuals, {{true, false}}), InputError);
  EXPECT_THROW(ik_residual_stats(nodes, residuals, {{true, false}, {true}}), InputError);
  EXPECT_EQ(residuals, residuals0);
  EXPECT_EQ(reached, reached0);

  auto negative = residuals;
  negative[1][0] = -0.001;
  const auto negative0 = negative;
  EXPECT_THROW(ik_residual_stats(nodes, negative, reached), InputError);
  EXPECT_EQ(negative, negative0);
  auto infinite = residuals;
  infinite[0][1] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(ik_residual_stats(nodes, infinite, reached), InputError);
  try {
    ik_residual_stats(nodes, negative, reached);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("node \"A\" at frame 1"), std::string::npos)
        << e.what();
  }
}

ik::TargetResult target(const std::string& node, double residual, bool reached,
                        bool jaw_implied = false) {
  ik::TargetResult t;
  t.node = node;
  t.residual = residual;
  t.reached = reached;
  t.is_jaw_implied = jaw_implied;
  return t;
}

TEST(TrajectoryTest, ik_residuals_from_solve_results) {
  std::vector<ik::SolveResult> frames(3);
  frames[0].targets = {target("TTipC", 0.001, true), target("TMidC", 0.002, false),
                       target("TRoot", 0.0, true, true)};
  frames[1].targets = {target("TMidC", 0.004, false)}; // TTipC's coil dropped out
  frames[2].targets = {target("TTipC", 0.003, true), target("TBackC", 0.0, true),
                       target("TMidC", 0.0, true)};
  const IkResidualStats r = ik_residual_stats(frames);
  EXPECT_EQ(r.nodes, (std::vector<std::string>{"TTipC", "TMidC", "TRoot", "TBackC"}));
  EXPECT_EQ(r.num_frames, 3u);
  EXPECT_EQ(r.per_node[0].error.num_samples, 2u);
  EXPECT_EQ(r.per_node[0].error.num_skipped, 1u);
  EXPECT_NEAR(r.per_node[0].error.rmse_mm, std::sqrt(5.0), kTol);
  EXPECT_EQ(r.per_node[1].error.num_samples, 3u);
  EXPECT_NEAR(r.per_node[1].error.max_mm, 4.0, kTol);
  EXPECT_EQ(r.per_node[1].num_reached, 1u);
  EXPECT_EQ(r.per_node[2].error.num_samples, 1u);
  EXPECT_EQ(r.per_node[3].error.num_skipped, 2u);

  IkResidualOptions callers_only;
  callers_only.include_jaw_implied = false;
  const IkResidualStats c = ik_residual_stats(frames, callers_only);
  EXPECT_EQ(c.nodes, (std::vector<std::string>{"TTipC", "TMidC", "TBackC"}));

  auto twice = frames;
  twice[1].targets.push_back(target("TMidC", 0.001, true));
  EXPECT_THROW(ik_residual_stats(twice), InputError);
  EXPECT_EQ(twice[1].targets.size(), 2u);
}

} // namespace
} // namespace artimate::compare

namespace artimate::compare {
namespace {

TEST(TrajectoryTest, reference_and_model_must_hold_the_same_points_and_frames) {
  const FrameTiming t{100.0, 0.0};
  const std::vector<std::vector<Eigen::Vector3d>> frames(3, std::vector<Eigen::Vector3d>(2, Eigen::Vector3d::Zero()));
  const PointTrajectories ab = points({"A", "B"}, frames, t);
  const PointTrajectories ba = points({"B", "A"}, frames, t);
  EXPECT_THROW(compare_trajectories(ab, ba), InputError);
  const PointTrajectories later = points({"A", "B"}, frames, {100.0, 0.5});
  EXPECT_THROW(compare_trajectories(ab, later), InputError);
  const PointTrajectories faster = points({"A", "B"}, frames, {200.0, 0.0});
  EXPECT_THROW(compare_trajectories(ab, faster), InputError);
  EXPECT_EQ(compare_trajectories(ab, ab).overall.max_mm, 0.0);
}

} // namespace
} // namespace artimate::compare
