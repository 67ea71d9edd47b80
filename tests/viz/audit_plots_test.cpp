// Audit plot tests. They render through VTK, so CTest runs this binary under `xvfb-run -a`
// (the VizAuditPlotTest block in tests/CMakeLists.txt). PNGs are decoded with zlib alone
// (tests/viz/png_decode.h) and judged by pixel positions and colours.
#include "viz/audit_plots.h"

#include "core/error.h"
#include "core/file_io.h"
#include "helpers.h"
#include "viz/pixels.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

namespace artimate::viz {
namespace {

using test::decode_png;
using Image = test::PngImage;
using test::count_near;
using test::is_near_colour;

// Per image row (or column) the number of pixels near a colour.
std::vector<int> row_counts(const Image& img, std::array<int, 3> c, int tol) {
  std::vector<int> n(static_cast<std::size_t>(img.height), 0);
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      n[static_cast<std::size_t>(y)] += is_near_colour(img.rgb[std::size_t(y) * img.width + x], c, tol) ? 1 : 0;
    }
  }
  return n;
}
std::vector<int> column_counts(const Image& img, std::array<int, 3> c, int tol) {
  std::vector<int> n(static_cast<std::size_t>(img.width), 0);
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      n[static_cast<std::size_t>(x)] += is_near_colour(img.rgb[std::size_t(y) * img.width + x], c, tol) ? 1 : 0;
    }
  }
  return n;
}

// Centres of the runs of entries ≥ `threshold` (lines across the image).
std::vector<double> runs(const std::vector<int>& counts, int threshold) {
  std::vector<double> centres;
  for (std::size_t i = 0; i < counts.size();) {
    if (counts[i] < threshold) {
      ++i;
      continue;
    }
    std::size_t end = i;
    while (end < counts.size() && counts[end] >= threshold) {
      ++end;
    }
    centres.push_back(0.5 * double(i + end - 1));
    i = end;
  }
  return centres;
}

std::vector<double> times(int n, double rate) {
  std::vector<double> t;
  for (int i = 0; i < n; ++i) {
    t.push_back(i / rate);
  }
  return t;
}

constexpr std::array<int, 3> kBlue{31, 119, 180};
constexpr std::array<int, 3> kOrange{255, 127, 14};
constexpr std::array<int, 3> kRed{214, 39, 40};
constexpr std::array<int, 3> kRefGrey{64, 64, 64};
constexpr std::array<int, 3> kBand{110, 110, 110};
constexpr std::array<int, 3> kBoundary{160, 160, 160};

TEST(VizAuditPlotTest, volume_plot_has_requested_size_and_series_colours) {
  REQUIRE_DISPLAY();
  test::ScratchDir dir;
  const std::vector<double> t = times(400, 200.0);
  VolumeRatioSeries lbs{"LBS", {}}, dqs{"DQS", {}};
  for (double ti : t) {
    lbs.ratio.push_back(1.0 - 0.08 * std::sin(3 * ti));
    dqs.ratio.push_back(1.0 - 0.02 * std::sin(3 * ti));
  }
  VolumeRatioPlotOptions o;
  o.width = 800;
  o.height = 400;
  o.title = "tongue volume";
  plot_volume_ratio(t, {lbs, dqs}, dir / "v.png", o);
  const Image img = decode_png(read_file(dir / "v.png"));
  EXPECT_EQ(img.width, 800);
  EXPECT_EQ(img.height, 400);
  EXPECT_GT(count_near(img, {255, 255, 255}, 3), img.rgb.size() / 2);
  EXPECT_GT(count_near(img, kBlue, 40), 400u);
  EXPECT_GT(count_near(img, kOrange, 40), 400u);
  EXPECT_LT(count_near(img, kRed, 20), 20u); // no third series
  EXPECT_GT(count_near(img, kBand, 15), 300u); // the dashed 1 ± 1 % lines
}

// Constant series at 1.02 and reference lines at 0.99, 1.00, 1.01: V/V0 maps linearly to y,
// so the rows are equally spaced and 1.02 lies twice as far above 1 as 1.01 does.
TEST(VizAuditPlotTest, volume_plot_places_ratios_linearly) {
  REQUIRE_DISPLAY();
  test::ScratchDir dir;
  const std::vector<double> t = times(100, 100.0);
  VolumeRatioSeries s{"corrected", std::vector<double>(t.size(), 1.02)};
  VolumeRatioPlotOptions o;
  o.width = 600;
  o.height = 500;
  plot_volume_ratio(t, {s}, dir / "lin.png", o);
  const Image img = decode_png(read_file(dir / "lin.png"));
  const std::vector<double> blue = runs(row_counts(img, kBlue, 30), img.width / 2);
  const std::vector<double> ref = runs(row_counts(img, kRefGrey, 20), img.width / 2);
  const std::vector<double> band = runs(row_counts(img, kBand, 15), img.width / 4);
  ASSERT_EQ(blue.size(), 1u);
  ASSERT_EQ(ref.size(), 1u);
  ASSERT_EQ(band.size(), 2u); // image rows grow downwards: band[0] is 1.01, band[1] 0.99
  const double step = ref[0] - band[0];
  EXPECT_GT(step, 20.0);
  EXPECT_NEAR(band[1] - ref[0], step, 1.5);
  EXPECT_NEAR(ref[0] - blue[0], 2 * step, 1.5);
}

TEST(VizAuditPlotTest, volume_plot_marks_segments_linearly_in_time) {
  REQUIRE_DISPLAY();
  test::ScratchDir dir;
  const std::vector<double> t = times(200, 100.0); // 0 .. 1.99 s
  VolumeRatioSeries s{"LBS", std::vector<double>(t.size(), 0.97)};
  VolumeRatioPlotOptions o;
  o.width = 700;
  o.height = 400;
  plot_volume_ratio(t, {s}, dir / "plain.png", o);
  o.segments = {{0.5, 1.0, "a"}, {1.0, 1.5, "ʃ"}};
  plot_volume_ratio(t, {s}, dir / "seg.png", o);
  const Image plain = decode_png(read_file(dir / "plain.png"));
  const Image seg = decode_png(read_file(dir / "seg.png"));
  const std::vector<int> cols = column_counts(seg, kBoundary, 12);
  const int peak = *std::max_element(cols.begin(), cols.end());
  ASSERT_GT(peak, seg.height / 3);
  const std::vector<double> lines = runs(cols, peak / 2);
  ASSERT_EQ(lines.size(), 3u); // 0.5, 1.0, 1.5 s
  EXPECT_NEAR(lines[1], 0.5 * (lines[0] + lines[2]), 1.5);
  EXPECT_GT(lines[2] - lines[0], 0.3 * seg.width);
  EXPECT_LT(count_near(plain, kBoundary, 12) + 300, count_near(seg, kBoundary, 12));
}

TEST(VizAuditPlotTest, volume_plot_leaves_nan_frames_out) {
  REQUIRE_DISPLAY();
  test::ScratchDir dir;
  const std::vector<double> t = times(200, 100.0);
  VolumeRatioSeries full{"full", std::vector<double>(t.size(), 1.03)};
  VolumeRatioSeries half = full;
  for (std::size_t i = 100; i < half.ratio.size(); ++i) {
    half.ratio[i] = std::numeric_limits<double>::quiet_NaN();
  }
  VolumeRatioPlotOptions o;
  o.width = 600;
  o.height = 300;
  plot_volume_ratio(t, {full}, dir / "full.png", o);
  plot_volume_ratio(t, {half}, dir / "half.png", o);
  const auto a = double(count_near(decode_png(read_file(dir / "full.png")), kBlue, 30));
  const auto b = double(count_near(decode_png(read_file(dir / "half.png")), kBlue, 30));
  EXPECT_NEAR(b / a, 0.5, 0.12); // half the line (plus the legend swatch)
}

TEST(VizAuditPlotTest, histogram_bins_known_answers) {
  // Automatic range [0.5, 1.5], 4 bins of 0.25.
  JacobianHistogramOptions o;
  o.bins = 4;
  const JacobianHistogram h = bin_jacobians({0.5, 0.6, 0.8, 1.0, 1.1, 1.5}, o);
  EXPECT_DOUBLE_EQ(h.lo, 0.5);
  EXPECT_DOUBLE_EQ(h.width, 0.25);
  EXPECT_EQ(h.counts, (std::vector<double>{2, 1, 2, 1})); // 1.5 (the max) in the last bin
  EXPECT_EQ(h.inverted, 0u);
  EXPECT_EQ(h.below + h.above, 0u);
  // Range straddling 0: [-0.3, 1.2] with 5 bins of 0.3 is shifted to start at -0.3 (0 is an
  // edge already); -0.3 and 0 are inverted, in bin 0.
  o.bins = 5;
  const JacobianHistogram s = bin_jacobians({-0.3, 0.0, 0.1, 0.45, 1.2}, o);
  EXPECT_NEAR(s.lo, -0.3, 1e-15);
  EXPECT_NEAR(s.width, 0.3, 1e-15);
  ASSERT_EQ(s.counts.size(), 5u);
  EXPECT_EQ(s.counts, (std::vector<double>{2, 1, 1, 0, 1}));
  EXPECT_EQ(s.is_inverted, (std::vector<bool>{true, false, false, false, false}));
  EXPECT_EQ(s.inverted, 2u);
  // [-0.1, 0.9] in 4 bins of 0.25: the grid moves down to -0.25 so 0 is an edge, and one
  // more bin is needed to reach 0.9.
  o.bins = 4;
  const JacobianHistogram m = bin_jacobians({-0.1, 0.9}, o);
  EXPECT_NEAR(m.lo, -0.25, 1e-15);
  ASSERT_EQ(m.counts.size(), 5u);
  EXPECT_EQ(m.counts, (std::vector<double>{1, 0, 0, 0, 1}));
  // Explicit range: values outside are counted, not drawn.
  o.lo = 0.5;
  o.hi = 1.5;
  const JacobianHistogram e = bin_jacobians({-1.0, 0.2, 0.7, 1.5, 3.0}, o);
  EXPECT_EQ(e.below, 2u);
  EXPECT_EQ(e.above, 2u);
  EXPECT_EQ(e.inverted, 1u);
  EXPECT_EQ(e.counts, (std::vector<double>{1, 0, 0, 0}));
  // All values equal: a bin around them.
  const JacobianHistogram c = bin_jacobians({1.0, 1.0, 1.0}, JacobianHistogramOptions{});
  double total = 0;
  for (double x : c.counts) {
    total += x;
  }
  EXPECT_EQ(total, 3.0);
  EXPECT_LT(c.lo, 1.0);
}

// Two bins, 10 values in [0, 1) and 30 in [1, 2): the bars' heights in pixels are 1 : 3.
TEST(VizAuditPlotTest, histogram_bar_heights_follow_counts) {
  REQUIRE_DISPLAY();
  test::ScratchDir dir;
  std::vector<double> j(10, 0.5);
  j.insert(j.end(), 30, 1.5);
  JacobianHistogramOptions o;
  o.bins = 2;
  o.lo = 0.0;
  o.hi = 2.0;
  o.mark_identity = false;
  o.width = 500;
  o.height = 450;
  const JacobianHistogram h = plot_jacobian_histogram(j, dir / "h.png", o);
  EXPECT_EQ(h.counts, (std::vector<double>{10, 30}));
  const Image img = decode_png(read_file(dir / "h.png"));
  EXPECT_EQ(img.width, 500);
  EXPECT_EQ(img.height, 450);
  const std::vector<int> cols = column_counts(img, kBlue, 10);
  // The plot area is 500 − 80 − 30 px wide, bins 195 px each: the split between bars lies near
  // 80 + 195 = 275 px; the tallest column left of it belongs to the 10-count bar.
  int left_bar = 0, right_bar = 0;
  for (int x = 0; x < img.width; ++x) {
    const int c = cols[static_cast<std::size_t>(x)];
    if (x < 270) {
      left_bar = std::max(left_bar, c);
    } else if (x > 280) {
      right_bar = std::max(right_bar, c);
    }
  }
  ASSERT_GT(left_bar, 10);
  EXPECT_NEAR(double(right_bar) / double(left_bar), 3.0, 0.1);
  EXPECT_LT(count_near(img, kRed, 20), 5u); // nothing inverted
}

TEST(VizAuditPlotTest, histogram_draws_inverted_bins_red_and_marks_identity) {
  REQUIRE_DISPLAY();
  test::ScratchDir dir;
  std::vector<double> j;
  for (int i = 0; i < 1000; ++i) {
    j.push_back(0.7 + 0.6 * (i % 100) / 100.0); // 0.7 .. 1.3
  }
  JacobianHistogramOptions o;
  o.width = 600;
  o.height = 400;
  o.bins = 30;
  plot_jacobian_histogram(j, dir / "ok.png", o);
  j.insert(j.end(), 200, -0.2);
  const JacobianHistogram h = plot_jacobian_histogram(j, dir / "inv.png", o);
  EXPECT_EQ(h.inverted, 200u);
  const Image ok = decode_png(read_file(dir / "ok.png"));
  const Image inv = decode_png(read_file(dir / "inv.png"));
  EXPECT_LT(count_near(ok, kRed, 20), 5u);
  EXPECT_GT(count_near(ok, kBlue, 10), 2000u);
  EXPECT_GT(count_near(inv, kRed, 10), 200u);
  // J = 1 is a dark grey vertical line; the bars span the automatic range [0.7, 1.294]
  // edge to edge, so its column lies (1 − 0.7)/(1.294 − 0.7) of the way across them.
  const std::vector<double> line = runs(column_counts(ok, kRefGrey, 20), ok.height / 2);
  ASSERT_EQ(line.size(), 1u);
  const std::vector<int> blue = column_counts(ok, kBlue, 10);
  int first = -1, last = -1;
  for (int x = 0; x < ok.width; ++x) {
    if (blue[static_cast<std::size_t>(x)] > 0) {
      last = x;
      first = first < 0 ? x : first;
    }
  }
  const double expected = first + (last - first) * (1.0 - 0.7) / (1.294 - 0.7);
  EXPECT_NEAR(line[0], expected, 3.0);
  // Red bars lie left of all blue ones.
  const std::vector<int> red = column_counts(inv, kRed, 10);
  const std::vector<int> blue_inv = column_counts(inv, kBlue, 10);
  int last_red = -1, first_blue = inv.width;
  for (int x = 0; x < inv.width; ++x) {
    if (red[static_cast<std::size_t>(x)] > 3) {
      last_red = x;
    }
    if (blue_inv[static_cast<std::size_t>(x)] > 3 && first_blue == inv.width) {
      first_blue = x;
    }
  }
  EXPECT_LT(last_red, first_blue);
}

// Pre-binned counts (as the audit accumulates them over all frames): [-0.5, 2.5) in 6 bins
// of 0.5; bin 0 ([-0.5, 0)) is inverted and drawn red, the rest blue, heights 2 : 8 : 4.
TEST(VizAuditPlotTest, histogram_of_prebinned_counts) {
  REQUIRE_DISPLAY();
  test::ScratchDir dir;
  JacobianHistogram bins;
  bins.lo = -0.5;
  bins.width = 0.5;
  bins.counts = {2, 0, 8, 4, 0, 0};
  JacobianHistogramOptions o;
  o.width = 620;
  o.height = 420;
  o.mark_identity = false;
  plot_jacobian_bins(bins, dir / "b.png", o);
  const Image img = decode_png(read_file(dir / "b.png"));
  EXPECT_EQ(img.width, 620);
  int red = 0, blue = 0;
  const std::vector<int> rc = column_counts(img, kRed, 10), bc = column_counts(img, kBlue, 10);
  for (int x = 0; x < img.width; ++x) {
    red = std::max(red, rc[static_cast<std::size_t>(x)]);
    blue = std::max(blue, bc[static_cast<std::size_t>(x)]);
  }
  ASSERT_GT(red, 5);
  EXPECT_NEAR(double(blue) / double(red), 4.0, 0.15); // the 8-count bar over the 2-count one

  JacobianHistogram bad = bins;
  bad.width = 0.0;
  EXPECT_THROW(plot_jacobian_bins(bad, dir / "x.png", o), InputError);
  bad = bins;
  bad.counts[2] = -1.0;
  EXPECT_THROW(plot_jacobian_bins(bad, dir / "x.png", o), InputError);
  bad = bins;
  bad.counts.clear();
  EXPECT_THROW(plot_jacobian_bins(bad, dir / "x.png", o), InputError);
  bad = bins;
  bad.is_inverted = {true};
  EXPECT_THROW(plot_jacobian_bins(bad, dir / "x.png", o), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir / "x.png"));
}

TEST(VizAuditPlotTest, rejects_bad_input_without_writing) {
  test::ScratchDir dir;
  const auto png = dir / "out.png";
  write_file_atomic(png, std::string_view("old"));
  const std::vector<double> t = times(10, 100.0);
  const VolumeRatioSeries ok{"ok", std::vector<double>(10, 1.0)};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const VolumeRatioPlotOptions defaults;
  EXPECT_THROW(plot_volume_ratio({}, {ok}, png, defaults), InputError);
  EXPECT_THROW(plot_volume_ratio(t, {}, png, defaults), InputError);
  EXPECT_THROW(plot_volume_ratio(t, {{"short", std::vector<double>(9, 1.0)}}, png, defaults),
               InputError);
  EXPECT_THROW(plot_volume_ratio(t, {{"inf", std::vector<double>(10, inf)}}, png, defaults),
               InputError);
  std::vector<double> backwards = t;
  backwards[5] = 0.0;
  EXPECT_THROW(plot_volume_ratio(backwards, {ok}, png, defaults), InputError);
  std::vector<double> nan_time = t;
  nan_time[3] = nan;
  EXPECT_THROW(plot_volume_ratio(nan_time, {ok}, png, defaults), InputError);
  VolumeRatioPlotOptions bad = defaults;
  bad.band = 1.0;
  EXPECT_THROW(plot_volume_ratio(t, {ok}, png, bad), InputError);
  bad = defaults;
  bad.width = 10;
  EXPECT_THROW(plot_volume_ratio(t, {ok}, png, bad), InputError);
  bad = defaults;
  bad.segments = {{1.0, 0.5, "backwards"}};
  EXPECT_THROW(plot_volume_ratio(t, {ok}, png, bad), InputError);
  bad = defaults;
  bad.width = 100; // the legend margin leaves no room
  bad.height = 64;
  EXPECT_THROW(plot_volume_ratio(t, {ok}, png, bad), InputError);

  JacobianHistogramOptions h;
  EXPECT_THROW(plot_jacobian_histogram({}, png, h), InputError);
  EXPECT_THROW(plot_jacobian_histogram({1.0, nan}, png, h), InputError);
  EXPECT_THROW(plot_jacobian_histogram({1.0, inf}, png, h), InputError);
  h.bins = 0;
  EXPECT_THROW(plot_jacobian_histogram({1.0}, png, h), InputError);
  h = {};
  h.lo = 2.0;
  h.hi = 1.0;
  EXPECT_THROW(plot_jacobian_histogram({1.0}, png, h), InputError);
  h = {};
  h.hi = inf;
  EXPECT_THROW(bin_jacobians({1.0}, h), InputError);
  h = {};
  h.height = 9000;
  EXPECT_THROW(plot_jacobian_histogram({1.0}, png, h), InputError);
  EXPECT_EQ(read_file(png), "old");
  EXPECT_EQ(ok.ratio, std::vector<double>(10, 1.0));
}

TEST(VizAuditPlotTest, fails_cleanly_without_display) {
  test::ScratchDir dir;
  const test::NoDisplay no_display; // DISPLAY unset until the test ends
  const std::vector<double> t = times(10, 100.0);
  EXPECT_THROW(plot_volume_ratio(t, {{"a", std::vector<double>(10, 1.0)}}, dir / "v.png",
                                 VolumeRatioPlotOptions{}),
               IoError);
  EXPECT_THROW(plot_jacobian_histogram({1.0, 0.9}, dir / "h.png", JacobianHistogramOptions{}),
               IoError);
  EXPECT_FALSE(std::filesystem::exists(dir / "v.png"));
  EXPECT_FALSE(std::filesystem::exists(dir / "h.png"));
}

TEST(VizAuditPlotTest, missing_folder_is_io_error) {
  REQUIRE_DISPLAY();
  test::ScratchDir dir;
  EXPECT_THROW(plot_jacobian_histogram({1.0, 0.9}, dir / "no" / "h.png", JacobianHistogramOptions{}),
               IoError);
}

} // namespace
} // namespace artimate::viz
