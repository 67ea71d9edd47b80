// Plot tests. They render through VTK, so CTest runs this binary under `xvfb-run -a`
// (see the viz block in tests/CMakeLists.txt). The PNG is decoded with zlib alone
// (tests/viz/png_decode.h), independently of VTK, and judged by pixel statistics.
#include "viz/plot.h"

#include "core/error.h"
#include "core/file_io.h"
#include "helpers.h"
#include "viz/pixels.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace artimate::viz {
namespace {

using Image = test::PngImage;
using test::count_near;
using test::decode_png;

std::size_t distinct_colours(const Image& img) {
  std::set<std::uint32_t> s;
  for (const auto& p : img.rgb) {
    s.insert((std::uint32_t(p[0]) << 16) | (std::uint32_t(p[1]) << 8) | p[2]);
  }
  return s.size();
}

// Three coils on slow sines, 2 s at 100 Hz, positions in metres (±10 mm).
ema::Recording sine_recording() {
  ema::Recording rec({"TT", "TB", "UL"}, 200, 100.0);
  for (std::int64_t f = 0; f < rec.num_frames(); ++f) {
    const double t = rec.time_s(f);
    for (int c = 0; c < rec.num_channels(); ++c) {
      rec.position(f, c) = 0.01 * Eigen::Vector3d(std::sin(2.0 * t + c), std::cos(3.0 * t + c),
                                                  std::sin(1.0 * t - c));
      rec.set_valid(f, c, true);
    }
  }
  return rec;
}

TEST(VizPlotTest, writes_png_of_requested_size_with_line_colours) {
  REQUIRE_DISPLAY();
  test::ScratchDir dir;
  const auto png = dir / "plot.png";
  PlotOptions options;
  options.width = 640;
  options.height = 480;
  plot_trajectories(sine_recording(), png, options);

  const Image img = decode_png(read_file(png));
  EXPECT_EQ(img.width, 640);
  EXPECT_EQ(img.height, 480);
  // Not blank: white background, text, grid, and three coloured traces.
  EXPECT_GT(distinct_colours(img), 10u);
  const std::size_t white = count_near(img, {255, 255, 255}, 3);
  EXPECT_GT(white, img.rgb.size() / 2) << "background should dominate";
  EXPECT_LT(white, img.rgb.size()) << "image is entirely white";
  // The first three palette colours (Tableau blue, orange, green) trace the three coils in
  // each of the three rows: each must cover a visible number of pixels.
  EXPECT_GT(count_near(img, {31, 119, 180}, 40), 300u);
  EXPECT_GT(count_near(img, {255, 127, 14}, 40), 300u);
  EXPECT_GT(count_near(img, {44, 160, 44}, 40), 300u);
  // No fourth channel, so no red trace.
  EXPECT_LT(count_near(img, {214, 39, 40}, 20), 20u);
}

TEST(VizPlotTest, draws_only_selected_channels_and_axes) {
  REQUIRE_DISPLAY();
  test::ScratchDir dir;
  const auto png = dir / "one.png";
  PlotOptions options;
  options.width = 400;
  options.height = 300;
  options.channels = {"UL"};
  options.axes = "z";
  plot_trajectories(sine_recording(), png, options);
  const Image img = decode_png(read_file(png));
  EXPECT_EQ(img.width, 400);
  EXPECT_EQ(img.height, 300);
  // The one selected coil takes the first palette colour; the others' colours are absent.
  EXPECT_GT(count_near(img, {31, 119, 180}, 40), 100u);
  EXPECT_LT(count_near(img, {255, 127, 14}, 20), 20u);
  EXPECT_LT(count_near(img, {44, 160, 44}, 20), 20u);
}

TEST(VizPlotTest, marks_segment_boundaries) {
  REQUIRE_DISPLAY();
  test::ScratchDir dir;
  PlotOptions options;
  options.width = 500;
  options.height = 400;
  options.axes = "x";
  plot_trajectories(sine_recording(), dir / "plain.png", options);
  options.segments = {{0.2, 0.7, "a"}, {0.7, 1.3, "b"}, {1.3, 1.8, "c"}};
  plot_trajectories(sine_recording(), dir / "segments.png", options);
  const Image plain = decode_png(read_file(dir / "plain.png"));
  const Image marked = decode_png(read_file(dir / "segments.png"));
  // Four boundaries (0.2, 0.7, 1.3, 1.8 s) as vertical grey (160) lines across the chart.
  const std::size_t grey_plain = count_near(plain, {160, 160, 160}, 12);
  const std::size_t grey_marked = count_near(marked, {160, 160, 160}, 12);
  EXPECT_GT(grey_marked, grey_plain + 4 * 100) << grey_plain << " vs " << grey_marked;
}

// Boundaries at 0.5, 1.0 and 1.5 s are vertical grey lines; time maps linearly to x, so the
// middle one lies halfway between the others, whatever the margins.
TEST(VizPlotTest, places_boundaries_linearly_in_time) {
  REQUIRE_DISPLAY();
  test::ScratchDir dir;
  PlotOptions options;
  options.width = 600;
  options.height = 400;
  options.axes = "x";
  options.channels = {"TT"};
  options.segments = {{0.5, 1.0, "a"}, {1.0, 1.5, "b"}};
  plot_trajectories(sine_recording(), dir / "b.png", options);
  const Image img = decode_png(read_file(dir / "b.png"));
  std::vector<int> grey(static_cast<std::size_t>(img.width), 0);
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      const auto& p = img.rgb[std::size_t(y) * img.width + x];
      if (std::abs(p[0] - 160) <= 12 && std::abs(p[1] - 160) <= 12 && std::abs(p[2] - 160) <= 12) {
        ++grey[static_cast<std::size_t>(x)];
      }
    }
  }
  const int peak = *std::max_element(grey.begin(), grey.end());
  ASSERT_GT(peak, img.height / 3) << "no vertical boundary line";
  std::vector<double> centres; // of runs of columns that are mostly grey
  for (int x = 0; x < img.width;) {
    if (grey[static_cast<std::size_t>(x)] * 2 < peak) {
      ++x;
      continue;
    }
    int end = x;
    while (end < img.width && grey[static_cast<std::size_t>(end)] * 2 >= peak) {
      ++end;
    }
    centres.push_back(0.5 * (x + end - 1));
    x = end;
  }
  ASSERT_EQ(centres.size(), 3u);
  EXPECT_NEAR(centres[1], 0.5 * (centres[0] + centres[2]), 1.5);
  EXPECT_GT(centres[2] - centres[0], 0.3 * img.width); // 1 s of a 1.99 s axis
}

TEST(VizPlotTest, leaves_invalid_samples_out) {
  REQUIRE_DISPLAY();
  test::ScratchDir dir;
  ema::Recording rec = sine_recording();
  for (std::int64_t f = 0; f < rec.num_frames(); ++f) {
    rec.set_valid(f, 0, false); // TT entirely invalid: no blue trace at all
  }
  PlotOptions options;
  options.width = 400;
  options.height = 300;
  plot_trajectories(rec, dir / "gaps.png", options);
  const Image img = decode_png(read_file(dir / "gaps.png"));
  // Legend swatch only (a short line), not a trace across the chart.
  EXPECT_LT(count_near(img, {31, 119, 180}, 20), 150u);
  EXPECT_GT(count_near(img, {255, 127, 14}, 40), 150u);
}

TEST(VizPlotTest, rejects_bad_options_without_writing) {
  test::ScratchDir dir;
  const auto png = dir / "out.png";
  write_file_atomic(png, std::string_view("old"));
  const ema::Recording rec = sine_recording();
  const ema::Recording before = rec;

  PlotOptions unknown;
  unknown.channels = {"NOPE"};
  EXPECT_THROW(plot_trajectories(rec, png, unknown), InputError);
  PlotOptions bad_axis;
  bad_axis.axes = "xw";
  EXPECT_THROW(plot_trajectories(rec, png, bad_axis), InputError);
  PlotOptions twice;
  twice.axes = "xx";
  EXPECT_THROW(plot_trajectories(rec, png, twice), InputError);
  PlotOptions no_axes;
  no_axes.axes = "";
  EXPECT_THROW(plot_trajectories(rec, png, no_axes), InputError);
  PlotOptions tiny;
  tiny.width = 10;
  EXPECT_THROW(plot_trajectories(rec, png, tiny), InputError);
  PlotOptions huge;
  huge.height = 100000;
  EXPECT_THROW(plot_trajectories(rec, png, huge), InputError);
  PlotOptions crowded; // 3 rows of ~-10 px each do not fit in 100 px
  crowded.width = 300;
  crowded.height = 100;
  EXPECT_THROW(plot_trajectories(rec, png, crowded), InputError);
  PlotOptions bad_segment;
  bad_segment.segments = {{1.0, 0.5, "backwards"}};
  EXPECT_THROW(plot_trajectories(rec, png, bad_segment), InputError);
  EXPECT_THROW(plot_trajectories(ema::Recording({"A"}, 0, 100.0), png, PlotOptions{}),
               InputError);

  EXPECT_EQ(read_file(png), "old");
  ASSERT_EQ(rec.num_frames(), before.num_frames());
  for (std::int64_t f = 0; f < rec.num_frames(); ++f) {
    for (int c = 0; c < rec.num_channels(); ++c) {
      EXPECT_EQ(rec.position(f, c), before.position(f, c));
    }
  }
}

TEST(VizPlotTest, fails_cleanly_without_display) {
  test::ScratchDir dir;
  const auto png = dir / "out.png";
  const test::NoDisplay no_display; // DISPLAY unset until the test ends
  EXPECT_THROW(plot_trajectories(sine_recording(), png, PlotOptions{}), IoError);
  EXPECT_FALSE(std::filesystem::exists(png));
}

TEST(VizPlotTest, missing_folder_is_io_error) {
  REQUIRE_DISPLAY();
  test::ScratchDir dir;
  PlotOptions options;
  options.width = 400;
  options.height = 400;
  EXPECT_THROW(plot_trajectories(sine_recording(), dir / "no" / "such" / "p.png", options),
               IoError);
}

} // namespace
} // namespace artimate::viz
