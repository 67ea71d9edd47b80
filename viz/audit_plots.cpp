#include "viz/audit_plots.h"

#include "core/error.h"
#include "viz/chart_detail.h"

#include <vtkChartLegend.h>
#include <vtkColor.h>
#include <vtkColorSeries.h>
#include <vtkContextScene.h>
#include <vtkPen.h>
#include <vtkPlotBar.h>
#include <vtkRect.h>
#include <vtkVector.h>

#include <cmath>
#include <cstdio>
#include <string>

namespace artimate::viz {
namespace {

using detail::Range;

constexpr std::array<unsigned char, 3> kReferenceGrey{64, 64, 64}; // V/V0 = 1, J = 1
constexpr std::array<unsigned char, 3> kBandGrey{110, 110, 110};   // 1 ± band, dashed
constexpr std::array<unsigned char, 3> kPositiveBlue{31, 119, 180};
constexpr std::array<unsigned char, 3> kInvertedRed{214, 39, 40};

std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

void check_segments(const char* context, const std::vector<PlotSegment>& segments) {
  for (const auto& s : segments) {
    if (!std::isfinite(s.start_s) || !std::isfinite(s.end_s) || s.end_s < s.start_s) {
      throw InputError(std::string(context) + ": segment '" + s.label +
                       "' has an invalid interval [" + num(s.start_s) + ", " + num(s.end_s) +
                       "] s");
    }
  }
}

// Boundaries as vertical lines over [y0, y1] and labels at the segments' middles on the top
// axis, as plot_trajectories() marks them.
void mark_segments(vtkChartXY* chart, std::vector<vtkSmartPointer<vtkTable>>& keep,
                   const std::vector<PlotSegment>& segments, double t0, double t1, double y0,
                   double y1) {
  std::vector<double> bounds;
  for (const auto& s : segments) {
    bounds.push_back(s.start_s);
    bounds.push_back(s.end_s);
  }
  std::sort(bounds.begin(), bounds.end());
  bounds.erase(std::unique(bounds.begin(), bounds.end()), bounds.end());
  const std::array<unsigned char, 3> grey{detail::kBoundaryGrey, detail::kBoundaryGrey,
                                          detail::kBoundaryGrey};
  for (double b : bounds) {
    if (b >= t0 && b <= t1) {
      detail::add_segment_line(chart, keep, b, y0, b, y1, grey, 1.0f);
    }
  }
  std::vector<double> positions;
  std::vector<std::string> labels;
  for (const auto& s : segments) {
    const double mid = 0.5 * (s.start_s + s.end_s);
    if (mid >= t0 && mid <= t1 && !s.label.empty()) {
      positions.push_back(mid);
      labels.push_back(s.label);
    }
  }
  detail::set_top_labels(chart, t0, t1, positions, labels);
}

void fixed_axes(vtkChartXY* chart, double x0, double x1, double y0, double y1) {
  for (int side : {vtkAxis::LEFT, vtkAxis::BOTTOM}) {
    chart->GetAxis(side)->SetVisible(true);
    chart->GetAxis(side)->SetBehavior(vtkAxis::FIXED);
  }
  chart->GetAxis(vtkAxis::LEFT)->SetRange(y0, y1);
  chart->GetAxis(vtkAxis::BOTTOM)->SetRange(x0, x1);
  chart->GetAxis(vtkAxis::RIGHT)->SetVisible(false);
  chart->GetAxis(vtkAxis::TOP)->SetVisible(false);
}

} // namespace

void plot_time_series(const std::vector<double>& times_s, const std::vector<TimeSeries>& series,
                      const std::filesystem::path& png, const TimeSeriesPlotOptions& options) {
  const std::string what = options.what;
  const char* ctx = what.c_str();
  detail::check_image_size(ctx, "width", options.width);
  detail::check_image_size(ctx, "height", options.height);
  if (times_s.empty()) {
    throw InputError(what + ": no frames (times_s is empty)");
  }
  if (series.empty()) {
    throw InputError(what + ": no series given");
  }
  for (std::size_t f = 0; f < times_s.size(); ++f) {
    if (!std::isfinite(times_s[f])) {
      throw InputError(what + ": time of frame " + std::to_string(f) + " is " +
                       num(times_s[f]) + ", expected a finite value in seconds");
    }
    if (f > 0 && times_s[f] < times_s[f - 1]) {
      throw InputError(what + ": time of frame " + std::to_string(f) + " (" +
                       num(times_s[f]) + " s) is before frame " + std::to_string(f - 1) + "'s (" +
                       num(times_s[f - 1]) + " s); expected non-decreasing times");
    }
  }
  for (const auto& s : series) {
    if (s.values.size() != times_s.size()) {
      throw InputError(what + ": series '" + s.name + "' has " + std::to_string(s.values.size()) +
                       " values for " + std::to_string(times_s.size()) + " frames");
    }
    for (std::size_t f = 0; f < s.values.size(); ++f) {
      if (std::isinf(s.values[f])) {
        throw InputError(what + ": series '" + s.name + "' frame " + std::to_string(f) +
                         ": value " + num(s.values[f]) + ", expected finite (or NaN for a gap)");
      }
    }
  }
  for (const ReferenceLine& l : options.lines) {
    if (!std::isfinite(l.value)) {
      throw InputError(what + ": reference line at " + num(l.value) + ", expected a finite value");
    }
  }
  check_segments(ctx, options.segments);

  std::size_t longest = 0;
  for (const auto& s : series) {
    longest = std::max(longest, detail::utf8_length(s.name));
  }
  const float left = 80.0f;
  const float right = 30.0f + 7.5f * static_cast<float>(longest) + 40.0f;
  const float bottom = 55.0f;
  const float top = 30.0f + (options.title.empty() ? 0.0f : 28.0f) +
                    (options.segments.empty() ? 0.0f : 22.0f);
  const float plot_w = float(options.width) - left - right;
  const float plot_h = float(options.height) - top - bottom;
  if (plot_w < 40.0f || plot_h < 30.0f) {
    throw InputError(what + ": image " + std::to_string(options.width) + "x" +
                     std::to_string(options.height) + " px is too small for the chart and series "
                     "names of " + std::to_string(longest) + " characters");
  }
  detail::require_chart_display(ctx);

  const double t0 = times_s.front();
  double t1 = times_s.back();
  if (!(t1 > t0)) {
    t1 = t0 + 1.0;
  }
  Range range;
  for (const ReferenceLine& l : options.lines) {
    range.add(l.value);
  }
  for (const auto& s : series) {
    for (double r : s.values) {
      range.add(r);
    }
  }
  const Range yr = detail::padded(range);

  detail::QuietVtk quiet;
  vtkNew<vtkContextView> view;
  std::vector<vtkSmartPointer<vtkTable>> keep;
  auto chart = vtkSmartPointer<vtkChartXY>::New();
  chart->SetLayoutStrategy(vtkChart::AXES_TO_RECT);
  chart->SetSize(vtkRectf(left, bottom, plot_w, plot_h));
  chart->SetAutoAxes(false);
  detail::style_axis(chart->GetAxis(vtkAxis::LEFT), options.y_label);
  detail::style_axis(chart->GetAxis(vtkAxis::BOTTOM), "time (s)");
  fixed_axes(chart, t0, t1, yr.lo, yr.hi);

  // Reference lines first, so the series are drawn over them.
  for (const ReferenceLine& l : options.lines) {
    vtkPlot* line = detail::add_segment_line(chart, keep, t0, l.value, t1, l.value,
                                             l.dashed ? kBandGrey : kReferenceGrey, 1.5f);
    if (l.dashed) {
      line->GetPen()->SetLineType(vtkPen::DASH_LINE);
    }
  }
  if (!options.segments.empty()) {
    mark_segments(chart, keep, options.segments, t0, t1, yr.lo, yr.hi);
  }
  auto table = vtkSmartPointer<vtkTable>::New();
  vtkNew<vtkDoubleArray> time;
  time->SetName("time");
  time->SetNumberOfTuples(static_cast<vtkIdType>(times_s.size()));
  for (std::size_t f = 0; f < times_s.size(); ++f) {
    time->SetValue(static_cast<vtkIdType>(f), times_s[f]);
  }
  table->AddColumn(time);
  for (std::size_t k = 0; k < series.size(); ++k) {
    vtkNew<vtkDoubleArray> col;
    // Column names must be unique for vtkTable; the legend shows the plot's label instead.
    col->SetName(("series " + std::to_string(k)).c_str());
    col->SetNumberOfTuples(static_cast<vtkIdType>(times_s.size()));
    for (std::size_t f = 0; f < times_s.size(); ++f) {
      col->SetValue(static_cast<vtkIdType>(f), series[k].values[f]); // NaN breaks the line
    }
    table->AddColumn(col);
  }
  keep.push_back(table);
  for (std::size_t k = 0; k < series.size(); ++k) {
    vtkPlot* line = chart->AddPlot(vtkChart::LINE);
    line->SetInputData(table, 0, static_cast<vtkIdType>(k + 1));
    line->SetLabel(series[k].name);
    const auto& rgb = detail::kPalette[k % detail::kPalette.size()];
    line->SetColor(rgb[0], rgb[1], rgb[2], 255);
    line->SetWidth(2.0f);
  }
  chart->SetShowLegend(true);
  vtkChartLegend* legend = chart->GetLegend();
  legend->SetHorizontalAlignment(vtkChartLegend::CUSTOM);
  legend->SetVerticalAlignment(vtkChartLegend::CUSTOM);
  legend->SetPoint(vtkVector2f(left + plot_w + 12.0f, bottom));
  legend->GetLabelProperties()->SetFontSize(12);
  if (!options.title.empty()) {
    chart->SetTitle(options.title);
    chart->GetTitleProperties()->SetFontSize(16);
  }
  view->GetScene()->AddItem(chart);

  detail::prepare_window(view, options.width, options.height);
  vtkRenderWindow* window = view->GetRenderWindow();
  window->Render();
  // The legend's height is known once painted: align its top with the plot area's top.
  const vtkRectf box = legend->GetBoundingRect(view->GetContext());
  legend->SetPoint(vtkVector2f(left + plot_w + 12.0f, bottom + plot_h - box.GetHeight()));
  window->Render();
  detail::write_window_png(window, png);
}

void plot_volume_ratio(const std::vector<double>& times_s,
                       const std::vector<VolumeRatioSeries>& series,
                       const std::filesystem::path& png, const VolumeRatioPlotOptions& options) {
  if (!(options.band >= 0.0 && options.band < 1.0)) {
    throw InputError("volume plot: band " + num(options.band) + " out of range [0, 1)");
  }
  TimeSeriesPlotOptions o;
  o.segments = options.segments;
  o.lines.push_back({1.0, false});
  if (options.band > 0.0) {
    o.lines.push_back({1.0 - options.band, true});
    o.lines.push_back({1.0 + options.band, true});
  }
  o.y_label = "V/V0";
  o.width = options.width;
  o.height = options.height;
  o.title = options.title;
  o.what = "volume plot";
  std::vector<TimeSeries> values;
  for (const VolumeRatioSeries& s : series) {
    values.push_back({s.name, s.ratio});
  }
  plot_time_series(times_s, values, png, o);
}

JacobianHistogram bin_jacobians(const std::vector<double>& values,
                                const JacobianHistogramOptions& options) {
  if (values.empty()) {
    throw InputError("J histogram: no values");
  }
  if (options.bins < 1 || options.bins > 10000) {
    throw InputError("J histogram: bins = " + std::to_string(options.bins) +
                     ", expected 1..10000");
  }
  const bool lo_given = !std::isnan(options.lo), hi_given = !std::isnan(options.hi);
  if ((lo_given && !std::isfinite(options.lo)) || (hi_given && !std::isfinite(options.hi))) {
    throw InputError("J histogram: range [" + num(options.lo) + ", " + num(options.hi) +
                     "] is not finite (NaN = automatic)");
  }
  Range data;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      throw InputError("J histogram: value " + std::to_string(i) + " is " + num(values[i]) +
                       ", expected a finite J");
    }
    data.add(values[i]);
  }
  double lo = lo_given ? options.lo : data.lo;
  double hi = hi_given ? options.hi : data.hi;
  if (lo_given && hi_given && !(lo < hi)) {
    throw InputError("J histogram: range [" + num(lo) + ", " + num(hi) + "] is empty, expected lo < hi");
  }
  if (!(hi > lo)) {
    // All values equal (or a one-sided range that leaves no room): a unit-free width of 10 %.
    const double half = std::max(0.05 * std::abs(lo), 0.05);
    if (lo_given) {
      hi = lo + 2 * half;
    } else if (hi_given) {
      lo = hi - 2 * half;
    } else {
      lo -= half;
      hi += half;
    }
  }
  JacobianHistogram h;
  h.width = (hi - lo) / options.bins;
  int n = options.bins;
  if (lo < 0.0 && hi > 0.0) {
    // Shift the grid down so 0 is an edge: a bin is then wholly inverted or wholly positive.
    const double k = std::ceil(-lo / h.width);
    lo = -k * h.width;
    n = static_cast<int>(std::ceil((hi - lo) / h.width - 1e-9));
  }
  h.lo = lo;
  const double end = lo + n * h.width;
  h.counts.assign(static_cast<std::size_t>(n), 0.0);
  h.is_inverted.assign(static_cast<std::size_t>(n), false);
  for (int k = 0; k < n; ++k) {
    h.is_inverted[static_cast<std::size_t>(k)] = lo + (k + 1) * h.width <= 1e-12 * h.width;
  }
  // Bins [0, K) end at or below 0, bins [K, n) start at or above 0 (K = 0 without inverted
  // bins); clamping to them keeps values near 0 on the right side despite rounding.
  const int first_positive =
      static_cast<int>(std::count(h.is_inverted.begin(), h.is_inverted.end(), true));
  for (double v : values) {
    h.inverted += v <= 0.0 ? 1 : 0;
    // Only an explicit range leaves values out; the automatic one spans the data.
    if (lo_given && v < lo) {
      ++h.below;
      continue;
    }
    if (hi_given && v >= end) {
      ++h.above;
      continue;
    }
    const int k = static_cast<int>(std::floor((v - lo) / h.width));
    const bool left_of_zero = v <= 0.0 && first_positive > 0;
    const int k_lo = left_of_zero ? 0 : std::min(first_positive, n - 1);
    const int k_hi = left_of_zero ? first_positive - 1 : n - 1;
    h.counts[static_cast<std::size_t>(std::clamp(k, k_lo, std::max(k_lo, k_hi)))] += 1.0;
  }
  return h;
}

JacobianHistogram plot_jacobian_histogram(const std::vector<double>& values,
                                          const std::filesystem::path& png,
                                          const JacobianHistogramOptions& options) {
  detail::check_image_size("J histogram", "width", options.width);
  detail::check_image_size("J histogram", "height", options.height);
  const JacobianHistogram h = bin_jacobians(values, options);
  plot_jacobian_bins(h, png, options);
  return h;
}

void plot_jacobian_bins(const JacobianHistogram& bins, const std::filesystem::path& png,
                        const JacobianHistogramOptions& options) {
  const char* ctx = "J histogram";
  detail::check_image_size(ctx, "width", options.width);
  detail::check_image_size(ctx, "height", options.height);
  if (bins.counts.empty()) {
    throw InputError("J histogram: no bins");
  }
  if (!std::isfinite(bins.lo) || !(bins.width > 0.0) || !std::isfinite(bins.width)) {
    throw InputError("J histogram: bins start at " + num(bins.lo) + " with width " +
                     num(bins.width) + ", expected a finite start and a finite width > 0");
  }
  for (std::size_t k = 0; k < bins.counts.size(); ++k) {
    if (!(bins.counts[k] >= 0.0) || !std::isfinite(bins.counts[k])) {
      throw InputError("J histogram: count of bin " + std::to_string(k) + " is " +
                       num(bins.counts[k]) + ", expected a finite value ≥ 0");
    }
  }
  if (!bins.is_inverted.empty() && bins.is_inverted.size() != bins.counts.size()) {
    throw InputError("J histogram: " + std::to_string(bins.is_inverted.size()) +
                     " inverted flags for " + std::to_string(bins.counts.size()) + " bins");
  }
  JacobianHistogram h = bins;
  if (h.is_inverted.empty()) {
    h.is_inverted.resize(h.counts.size());
    for (std::size_t k = 0; k < h.counts.size(); ++k) {
      h.is_inverted[k] = h.lo + double(k + 1) * h.width <= 1e-12 * h.width;
    }
  }
  const float left = 80.0f, right = 30.0f, bottom = 55.0f;
  const float top = 30.0f + (options.title.empty() ? 0.0f : 28.0f);
  const float plot_w = float(options.width) - left - right;
  const float plot_h = float(options.height) - top - bottom;
  if (plot_w < 40.0f || plot_h < 30.0f) {
    throw InputError("J histogram: image " + std::to_string(options.width) + "x" +
                     std::to_string(options.height) + " px is too small for the chart");
  }
  detail::require_chart_display(ctx);

  const std::size_t n = h.counts.size();
  const double x0 = h.lo, x1 = h.lo + double(n) * h.width;
  double peak = 0.0;
  for (double c : h.counts) {
    peak = std::max(peak, c);
  }
  const double y1 = std::max(1.0, peak) * 1.05;

  detail::QuietVtk quiet;
  vtkNew<vtkContextView> view;
  std::vector<vtkSmartPointer<vtkTable>> keep;
  auto chart = vtkSmartPointer<vtkChartXY>::New();
  chart->SetLayoutStrategy(vtkChart::AXES_TO_RECT);
  chart->SetSize(vtkRectf(left, bottom, plot_w, plot_h));
  chart->SetAutoAxes(false);
  chart->SetShowLegend(false);
  chart->SetBarWidthFraction(1.0f);
  detail::style_axis(chart->GetAxis(vtkAxis::LEFT), "tets");
  detail::style_axis(chart->GetAxis(vtkAxis::BOTTOM), "J (tet volume ratio)");
  fixed_axes(chart, x0, x1, 0.0, y1);

  // One stacked bar plot (positive, inverted): each bin has one non-zero part, so every bar
  // is wholly one colour and the bars keep their positions (separate bar plots would be
  // placed side by side within a bin).
  auto table = vtkSmartPointer<vtkTable>::New();
  vtkNew<vtkDoubleArray> centre;
  centre->SetName("J");
  vtkNew<vtkDoubleArray> positive;
  positive->SetName("positive");
  vtkNew<vtkDoubleArray> inverted;
  inverted->SetName("inverted");
  for (std::size_t k = 0; k < n; ++k) {
    centre->InsertNextValue(h.lo + (double(k) + 0.5) * h.width);
    positive->InsertNextValue(h.is_inverted[k] ? 0.0 : h.counts[k]);
    inverted->InsertNextValue(h.is_inverted[k] ? h.counts[k] : 0.0);
  }
  table->AddColumn(centre);
  table->AddColumn(positive);
  table->AddColumn(inverted);
  keep.push_back(table);
  auto* bars = vtkPlotBar::SafeDownCast(chart->AddPlot(vtkChart::BAR));
  bars->SetInputData(table, "J", "positive");
  bars->SetInputArray(2, "inverted");
  vtkNew<vtkColorSeries> colours;
  colours->SetColorScheme(vtkColorSeries::CUSTOM);
  colours->ClearColors();
  colours->AddColor(vtkColor3ub(kPositiveBlue[0], kPositiveBlue[1], kPositiveBlue[2]));
  colours->AddColor(vtkColor3ub(kInvertedRed[0], kInvertedRed[1], kInvertedRed[2]));
  bars->SetColorSeries(colours);
  bars->GetPen()->SetLineType(vtkPen::NO_PEN);

  if (options.mark_identity && 1.0 >= x0 && 1.0 <= x1) {
    detail::add_segment_line(chart, keep, 1.0, 0.0, 1.0, y1, kReferenceGrey, 2.0f);
  }
  if (!options.title.empty()) {
    chart->SetTitle(options.title);
    chart->GetTitleProperties()->SetFontSize(16);
  }
  view->GetScene()->AddItem(chart);
  detail::prepare_window(view, options.width, options.height);
  vtkRenderWindow* window = view->GetRenderWindow();
  window->Render();
  detail::write_window_png(window, png);
}

} // namespace artimate::viz
