#pragma once
/// \file
/// \brief Offscreen plots of the volume audit to PNG: the volume ratio V/V0 over time with
/// the segmentation marked, and the histogram of the per-tet volume ratio J.
///
/// Inputs are plain arrays computed elsewhere (compare/audit.h): viz draws, it does not
/// measure. Rendering uses VTK's charts offscreen (an X server is needed: run under
/// `xvfb-run -a` on X11 builds of VTK); PNGs are written atomically (temporary file +
/// rename), so a target is either the complete new image or left as it was.

#include "viz/plot.h"

#include <cstddef>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace artimate::viz {

/// \brief One curve over time (e.g. "skinned", "passive RMS").
struct TimeSeries {
  std::string name;           ///< legend text (UTF-8)
  std::vector<double> values; ///< one per time; NaN leaves a gap
};

/// \brief A horizontal reference line (e.g. V/V0 = 1, a goal of 0.1 mm).
struct ReferenceLine {
  double value = 0.0;
  bool dashed = false; ///< dashed grey (110) instead of solid dark grey (64)
};

struct TimeSeriesPlotOptions {
  std::vector<PlotSegment> segments; ///< boundaries (vertical grey lines) and labels; empty = none
  std::vector<ReferenceLine> lines;  ///< drawn under the series, always inside the y range
  std::string y_label = "value";     ///< left axis title (the bottom one is "time (s)")
  int width = 1200;    ///< image width, pixels, in [64, 8192]
  int height = 500;    ///< image height, pixels, in [64, 8192]
  std::string title;   ///< above the chart; empty = none
  std::string what = "time-series plot"; ///< what the plot is called in messages
};

/// \brief Draws series over time: one coloured line per series (the palette of plot.h, in
/// order), the reference lines, the segment boundaries as vertical grey (160) lines and the
/// labels along the top axis, a legend in the right margin.
/// \param times_s frame times, seconds (the recording's clock), finite and non-decreasing,
///        at least one
/// \param series at least one; each with exactly times_s.size() values (finite or NaN)
/// \param png target file; its folder must exist
/// \throws InputError for empty inputs, a length mismatch (naming the series), a
///         non-finite or decreasing time (naming the frame), an infinite value or line, an
///         image size out of range or a bad segment interval; nothing is written
/// \throws IoError without an X display or when the file cannot be written
void plot_time_series(const std::vector<double>& times_s, const std::vector<TimeSeries>& series,
                      const std::filesystem::path& png, const TimeSeriesPlotOptions& options);

/// \brief One curve of V/V0 over time (e.g. "LBS", "DQS", "LBS + correction").
struct VolumeRatioSeries {
  std::string name;          ///< legend text (UTF-8)
  std::vector<double> ratio; ///< V/V0 per frame, one per time; NaN leaves a gap
};

struct VolumeRatioPlotOptions {
  std::vector<PlotSegment> segments; ///< boundaries (vertical grey lines) and labels; empty = none
  double band = 0.01;  ///< dashed lines at 1 ± band (the 1 % goal); 0 = none; in [0, 1)
  int width = 1200;    ///< image width, pixels, in [64, 8192]
  int height = 500;    ///< image height, pixels, in [64, 8192]
  std::string title;   ///< above the chart; empty = none
};

/// \brief Draws V/V0 over time: plot_time_series() with the y axis "V/V0", a solid line at
/// 1 and dashed lines at 1 ± band.
/// \throws as plot_time_series(), and InputError for a band out of range
void plot_volume_ratio(const std::vector<double>& times_s,
                       const std::vector<VolumeRatioSeries>& series,
                       const std::filesystem::path& png, const VolumeRatioPlotOptions& options);

/// \brief The bins a J histogram draws: equal width, and when the range straddles 0, 0 is a
/// bin edge so each bin holds only inverted (J ≤ 0) or only positive values.
struct JacobianHistogram {
  double lo = 0.0;    ///< left edge of bin 0
  double width = 0.0; ///< bin width (> 0)
  std::vector<double> counts; ///< values per bin; bin k is [lo + k·w, lo + (k+1)·w)
  std::vector<bool> is_inverted; ///< per bin: its upper edge is ≤ 0 (drawn red)
  std::size_t below = 0; ///< values < lo (only with an explicit range), not drawn
  std::size_t above = 0; ///< values ≥ the last edge (explicit range), not drawn
  std::size_t inverted = 0; ///< values ≤ 0 among all values (drawn or not)
};

struct JacobianHistogramOptions {
  int bins = 60;    ///< number of bins before 0 is aligned to an edge (≤ bins + 1 drawn); 1..10000
  double lo = std::numeric_limits<double>::quiet_NaN(); ///< range start; NaN = smallest value
  double hi = std::numeric_limits<double>::quiet_NaN(); ///< range end; NaN = largest value
  bool mark_identity = true; ///< dark grey vertical line at J = 1 (volume kept)
  int width = 900;           ///< image width, pixels, in [64, 8192]
  int height = 500;          ///< image height, pixels, in [64, 8192]
  std::string title;         ///< above the chart; empty = none
};

/// \brief Bins per-tet J values as plot_jacobian_histogram() draws them (no rendering).
/// A value of exactly 0 goes to the bin ending at 0 (it is inverted, i.e. degenerate).
/// \throws InputError if `values` is empty or has a non-finite value (naming its index),
///         bins is out of range, or lo/hi are not NaN and not lo < hi
JacobianHistogram bin_jacobians(const std::vector<double>& values,
                                const JacobianHistogramOptions& options = {});

/// \brief Draws the histogram of per-tet J (e.g. one frame's tets, or the worst frame's):
/// positive bins in blue (31, 119, 180), inverted bins (J ≤ 0) in red (214, 39, 40), a dark
/// grey line at J = 1, x axis "J (tet volume ratio)", y axis "tets".
/// \returns the bins drawn
/// \throws InputError as bin_jacobians(), or an image size out of range; nothing is written
/// \throws IoError without an X display or when the file cannot be written
JacobianHistogram plot_jacobian_histogram(const std::vector<double>& values,
                                          const std::filesystem::path& png,
                                          const JacobianHistogramOptions& options = {});

/// \brief Draws already binned J values (e.g. compare::JHistogram's counts over every tet of
/// every frame, converted: lo = its min, width = (max − min)/#bins), as above. Only
/// bins.lo, bins.width, bins.counts and bins.is_inverted are used; an empty is_inverted is
/// computed from the edges (upper edge ≤ 0). Of `options` only the image size, title and
/// mark_identity apply.
/// \throws InputError if there is no bin, the width is not finite and > 0, lo is not finite,
///         a count is negative or not finite, is_inverted has another size, or an image size
///         is out of range; nothing is written
/// \throws IoError without an X display or when the file cannot be written
void plot_jacobian_bins(const JacobianHistogram& bins, const std::filesystem::path& png,
                        const JacobianHistogramOptions& options = {});

} // namespace artimate::viz
