#include "compare/report.h"

#include "core/error.h"

#include <gtest/gtest.h>

#include <algorithm>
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

using nlohmann::json;
using Frames = std::vector<std::vector<Eigen::Vector3d>>;
constexpr double kTol = 1e-12;

/// Two coils over 4 frames at 100 Hz: A with errors 1, 2, 3, 4 mm along x; B with 1 mm and
/// its reference missing in frame 2.
void two_coils(Frames& reference, Frames& model) {
  reference.assign(4, std::vector<Eigen::Vector3d>(2, Eigen::Vector3d(-0.03, 0.0, 0.01)));
  model = reference;
  for (std::size_t f = 0; f < 4; ++f) {
    model[f][0].x() += 1e-3 * static_cast<double>(f + 1);
    model[f][1].z() += 1e-3;
  }
  reference[2][1] = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
}

TrajectoryComparison sample_comparison(bool with_tier) {
  Frames reference, model;
  two_coils(reference, model);
  ema::Tier tier;
  tier.name = "phones";
  tier.items = {{0.0, 0.02, "t"}, {0.02, 0.05, "a"}};
  return with_tier
             ? compare({"TTipC", "TBackC"}, reference, model, {100.0, 0.5}, tier)
             : compare({"TTipC", "TBackC"}, reference, model, {100.0, 0.5});
}

TEST(ReportTest, error_stats_keys_and_values) {
  ErrorStats s;
  s.num_samples = 4;
  s.num_skipped = 1;
  s.rmse_mm = std::sqrt(7.5);
  s.mean_mm = 2.5;
  s.median_mm = 2.5;
  s.p95_mm = 3.85;
  s.max_mm = 4.0;
  const json j = to_json(s);
  EXPECT_EQ(j.size(), 7u);
  EXPECT_EQ(j.at("samples").get<std::size_t>(), 4u);
  EXPECT_EQ(j.at("skipped").get<std::size_t>(), 1u);
  EXPECT_EQ(j.at("rmse_mm").get<double>(), std::sqrt(7.5));
  EXPECT_EQ(j.at("mean_mm").get<double>(), 2.5);
  EXPECT_EQ(j.at("median_mm").get<double>(), 2.5);
  EXPECT_EQ(j.at("p95_mm").get<double>(), 3.85);
  EXPECT_EQ(j.at("max_mm").get<double>(), 4.0);
  const json adl = s; // nlohmann's ADL conversion gives the same object
  EXPECT_EQ(adl, j);
}

TEST(ReportTest, nan_statistics_are_null) {
  ErrorStats s;
  s.num_skipped = 3;
  s.rmse_mm = s.mean_mm = s.median_mm = s.p95_mm = s.max_mm =
      std::numeric_limits<double>::quiet_NaN();
  const json j = to_json(s);
  EXPECT_TRUE(j.at("rmse_mm").is_null());
  EXPECT_TRUE(j.at("max_mm").is_null());
  EXPECT_EQ(j.at("samples").get<int>(), 0);
  EXPECT_EQ(j.dump().find("NaN"), std::string::npos);
}

TEST(ReportTest, trajectory_comparison_json) {
  const TrajectoryComparison c = sample_comparison(false);
  const json j = to_json(c);
  EXPECT_EQ(j.at("frames").get<int>(), 4);
  EXPECT_EQ(j.at("frame_rate_hz").get<double>(), 100.0);
  EXPECT_EQ(j.at("start_time_s").get<double>(), 0.5);
  EXPECT_FALSE(j.contains("segments"));
  EXPECT_FALSE(j.contains("tier"));
  const json& coils = j.at("coils");
  ASSERT_EQ(coils.size(), 2u);
  EXPECT_EQ(coils[0].at("name"), "TTipC");
  EXPECT_NEAR(coils[0].at("rmse_mm").get<double>(), std::sqrt(7.5), kTol);
  EXPECT_NEAR(coils[0].at("median_mm").get<double>(), 2.5, kTol);
  EXPECT_NEAR(coils[0].at("max_mm").get<double>(), 4.0, kTol);
  EXPECT_EQ(coils[1].at("name"), "TBackC");
  EXPECT_EQ(coils[1].at("samples").get<int>(), 3);
  EXPECT_EQ(coils[1].at("skipped").get<int>(), 1);
  EXPECT_NEAR(coils[1].at("rmse_mm").get<double>(), 1.0, kTol);
  EXPECT_EQ(j.at("overall").at("samples").get<int>(), 7);
  EXPECT_NEAR(j.at("overall").at("rmse_mm").get<double>(), std::sqrt((30.0 + 3.0) / 7.0), kTol);
  const json adl = c;
  EXPECT_EQ(adl, j);
}

TEST(ReportTest, segments_json) {
  // Frames at 0.50, 0.51, 0.52, 0.53 s; the tier's items lie before the recording.
  TrajectoryComparison c = sample_comparison(true);
  json j = to_json(c);
  EXPECT_EQ(j.at("tier"), "phones");
  ASSERT_EQ(j.at("segments").size(), 2u);
  EXPECT_EQ(j.at("segments")[0].at("frames").get<int>(), 0);
  EXPECT_TRUE(j.at("segments")[0].at("pooled").at("rmse_mm").is_null());

  // A tier over the recording: "t" holds frames 0, 1 and "a" frames 2, 3.
  Frames reference, model;
  two_coils(reference, model);
  ema::Tier tier;
  tier.name = "words";
  tier.items = {{0.5, 0.52, "t"}, {0.52, 0.6, "a"}};
  c = compare({"TTipC", "TBackC"}, reference, model, {100.0, 0.5}, tier);
  j = to_json(c);
  const json& t = j.at("segments")[0];
  EXPECT_EQ(t.at("label"), "t");
  EXPECT_EQ(t.at("start_s").get<double>(), 0.5);
  EXPECT_EQ(t.at("end_s").get<double>(), 0.52);
  EXPECT_EQ(t.at("first_frame").get<int>(), 0);
  EXPECT_EQ(t.at("frames").get<int>(), 2);
  ASSERT_EQ(t.at("coils").size(), 2u);
  EXPECT_EQ(t.at("coils")[0].at("name"), "TTipC");
  EXPECT_NEAR(t.at("coils")[0].at("rmse_mm").get<double>(), std::sqrt(2.5), kTol);
  EXPECT_NEAR(t.at("pooled").at("rmse_mm").get<double>(), std::sqrt((1.0 + 4.0 + 2.0) / 4.0),
              kTol);
  const json& a = j.at("segments")[1];
  EXPECT_EQ(a.at("first_frame").get<int>(), 2);
  EXPECT_EQ(a.at("coils")[1].at("samples").get<int>(), 1);
  EXPECT_EQ(a.at("coils")[1].at("skipped").get<int>(), 1);
}

TEST(ReportTest, ik_residuals_json) {
  const IkResidualStats r = ik_residual_stats(
      {"TTipC"}, {{0.001}, {0.002}, {0.003}, {0.004}}, {{true}, {true}, {true}, {false}});
  const json j = to_json(r);
  EXPECT_EQ(j.at("frames").get<int>(), 4);
  const json& node = j.at("nodes").at(0);
  EXPECT_EQ(node.at("name"), "TTipC");
  EXPECT_NEAR(node.at("mean_mm").get<double>(), 2.5, kTol);
  EXPECT_NEAR(node.at("median_mm").get<double>(), 2.5, kTol);
  EXPECT_NEAR(node.at("p95_mm").get<double>(), 3.85, kTol);
  EXPECT_NEAR(node.at("max_mm").get<double>(), 4.0, kTol);
  EXPECT_EQ(node.at("reached").get<int>(), 3);
  EXPECT_EQ(node.at("reached_fraction").get<double>(), 0.75);
  EXPECT_EQ(j.at("overall").at("reached_fraction").get<double>(), 0.75);
}

TEST(ReportTest, volume_json_in_cubic_millimetres) {
  const VolumeSeriesStats v = volume_series_stats(6.0e-5, {6.0e-5, 5.7e-5, 6.3e-5});
  const json j = to_json(v);
  EXPECT_EQ(j.at("frames").get<int>(), 3);
  EXPECT_NEAR(j.at("rest_volume_mm3").get<double>(), 60000.0, 1e-9);
  EXPECT_NEAR(j.at("min_ratio").get<double>(), 0.95, kTol);
  EXPECT_NEAR(j.at("max_ratio").get<double>(), 1.05, kTol);
  EXPECT_NEAR(j.at("mean_ratio").get<double>(), 1.0, kTol);
  EXPECT_EQ(j.at("min_frame").get<int>(), 1);
  EXPECT_EQ(j.at("max_frame").get<int>(), 2);
}

TEST(ReportTest, validation_report_has_only_present_parts) {
  ValidationReport report;
  EXPECT_EQ(to_json(report), json::object());
  report.virtual_vs_coils = sample_comparison(false);
  report.tongue_volume = volume_series_stats(1.0, {1.0, 0.98});
  const json j = report;
  EXPECT_TRUE(j.contains("virtual_vs_coils"));
  EXPECT_TRUE(j.contains("tongue_volume"));
  EXPECT_FALSE(j.contains("virtual_vs_targets"));
  EXPECT_FALSE(j.contains("ik_residuals"));
  EXPECT_EQ(j.at("virtual_vs_coils"), to_json(*report.virtual_vs_coils));
}

std::size_t count_lines(const std::string& s) {
  return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n'));
}

TEST(ReportTest, summary_lists_frames_coils_residuals_and_volume) {
  ValidationReport report;
  report.virtual_vs_coils = sample_comparison(false);
  report.virtual_vs_targets = sample_comparison(false);
  report.ik_residuals = ik_residual_stats({"TTipC"}, {{0.001}, {0.002}, {0.003}, {0.004}},
                                          {{true}, {true}, {true}, {false}});
  report.tongue_volume = volume_series_stats(6.0e-5, {6.0e-5, 5.7e-5, 6.3e-5});
  const std::string text = summary(report);
  EXPECT_NE(text.find("frames: 4 at 100 Hz, 0.500 s to 0.530 s\n"), std::string::npos) << text;
  EXPECT_NE(text.find("vs targets"), std::string::npos) << text;
  EXPECT_NE(text.find("vs coils"), std::string::npos) << text;
  // TTipC: RMSE sqrt(7.5) = 2.739 mm, max 4 mm; TBackC: 1 mm, 1 skipped.
  EXPECT_NE(text.find("TTipC"), std::string::npos) << text;
  EXPECT_NE(text.find("2.739 / 4.000"), std::string::npos) << text;
  EXPECT_NE(text.find("1.000 / 1.000"), std::string::npos) << text;
  EXPECT_NE(text.find("all coils"), std::string::npos) << text;
  EXPECT_NE(text.find("mean 2.500, median 2.500, p95 3.850, max 4.000; reached 75.0 % of 4"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("min 0.9500 (frame 1), max 1.0500 (frame 2), mean 1.0000"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("V0 60000 mm³"), std::string::npos) << text;
  EXPECT_LE(count_lines(text), 24u);
  EXPECT_EQ(text.back(), '\n');
  // TBackC's row ends with its skipped count (from the measured coils).
  const std::size_t row = text.find("  TBackC");
  ASSERT_NE(row, std::string::npos);
  const std::string line = text.substr(row, text.find('\n', row) - row);
  EXPECT_EQ(line.back(), '1') << line;
}

TEST(ReportTest, summary_of_partial_report) {
  ValidationReport report;
  EXPECT_EQ(summary(report), "frames: none measured\n");
  report.tongue_volume = volume_series_stats(1.0, {1.0, 1.02});
  const std::string text = summary(report);
  EXPECT_NE(text.find("frames: 2\n"), std::string::npos) << text;
  EXPECT_EQ(text.find("RMSE"), std::string::npos) << text;
  EXPECT_NE(text.find("max 1.0200 (frame 1)"), std::string::npos) << text;

  // A coil without samples reads "-".
  Frames reference(1, std::vector<Eigen::Vector3d>(
                          1, Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN())));
  ValidationReport empty_coil;
  empty_coil.virtual_vs_coils = compare({"TTipC"}, reference, reference, {100.0, 0.0});
  EXPECT_NE(summary(empty_coil).find("- / -"), std::string::npos) << summary(empty_coil);
}

} // namespace
} // namespace artimate::compare
