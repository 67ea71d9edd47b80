#include "viz/plot.h"

#include "core/error.h"
#include "core/units.h"
#include "viz/chart_detail.h"

#include <vtkAxis.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContext2D.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPlot.h>
#include <vtkRect.h>
#include <vtkRenderWindow.h>
#include <vtkSmartPointer.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>
#include <vtkVector.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace artimate::viz {

namespace {

using detail::kBoundaryGrey;
using detail::kPalette;
using detail::Range;

std::vector<int> parse_axes(const std::string& axes) {
  if (axes.empty()) {
    throw InputError("plot: no axes given (expected some of x, y, z)");
  }
  std::vector<int> out;
  for (char ch : axes) {
    const int a = ch == 'x' ? 0 : ch == 'y' ? 1 : ch == 'z' ? 2 : -1;
    if (a < 0) {
      throw InputError(std::string("plot: unknown axis '") + ch + "' in '" + axes +
                       "' (expected x, y or z)");
    }
    if (std::find(out.begin(), out.end(), a) != out.end()) {
      throw InputError(std::string("plot: axis '") + ch + "' given twice in '" + axes + "'");
    }
    out.push_back(a);
  }
  return out;
}

// Coil traces are in millimetres: a flat trace gets at least ±1 mm (detail::padded's
// floor of 1e-3 suits the unitless V/V0 curves, not positions).
Range padded_mm(Range r) {
  if (r.empty()) {
    return Range{-1.0, 1.0};
  }
  double span = r.hi - r.lo;
  if (span < 1e-6) {
    span = std::max(1.0, std::abs(r.lo) * 0.01);
    return Range{r.lo - span, r.hi + span};
  }
  return Range{r.lo - 0.05 * span, r.hi + 0.05 * span};
}

} // namespace

void plot_trajectories(const ema::Recording& recording, const std::filesystem::path& png,
                       const PlotOptions& options) {
  // Preconditions first, before any VTK object exists.
  const std::vector<int> axes = parse_axes(options.axes);
  detail::check_image_size("plot", "width", options.width);
  detail::check_image_size("plot", "height", options.height);
  if (recording.num_frames() < 1 || recording.num_channels() < 1) {
    throw InputError("plot: the recording has no samples (" +
                     std::to_string(recording.num_channels()) + " channels, " +
                     std::to_string(recording.num_frames()) + " frames)");
  }
  std::vector<int> channels;
  if (options.channels.empty()) {
    for (int c = 0; c < recording.num_channels(); ++c) {
      channels.push_back(c);
    }
  } else {
    for (const auto& name : options.channels) {
      channels.push_back(recording.channel_index(name));
    }
  }
  for (const auto& s : options.segments) {
    if (!std::isfinite(s.start_s) || !std::isfinite(s.end_s) || s.end_s < s.start_s) {
      throw InputError("plot: segment '" + s.label + "' has an invalid interval [" +
                       std::to_string(s.start_s) + ", " + std::to_string(s.end_s) + "] s");
    }
  }
  // Layout in scene pixels (origin bottom left). The charts are placed by hand (AXES_TO_RECT)
  // rather than by vtkChartMatrix so that every row's plot area has the same x extent, with
  // the legend outside the plot area in a right margin sized to the channel names.
  const int rows = static_cast<int>(axes.size());
  std::size_t longest_name = 0;
  for (int c : channels) {
    longest_name = std::max(longest_name,
                            detail::utf8_length(recording.channel_names()[static_cast<std::size_t>(c)]));
  }
  const float left = 80.0f;
  const float right = 30.0f + 7.5f * static_cast<float>(longest_name) + 40.0f;
  const float bottom = 55.0f;
  const float top = 30.0f + (options.title.empty() ? 0.0f : 28.0f) +
                    (options.segments.empty() ? 0.0f : 22.0f);
  const float gap = 42.0f;
  const float plot_w = float(options.width) - left - right;
  const float plot_h = (float(options.height) - top - bottom - gap * float(rows - 1)) / float(rows);
  if (plot_w < 40.0f || plot_h < 30.0f) {
    throw InputError("plot: image " + std::to_string(options.width) + "x" +
                     std::to_string(options.height) + " px is too small for " +
                     std::to_string(rows) + " chart rows and channel names of " +
                     std::to_string(longest_name) + " characters");
  }
  detail::require_chart_display("plot");

  const std::int64_t n = recording.num_frames();
  const double t0 = recording.time_s(0);
  double t1 = recording.time_s(n - 1);
  if (!(t1 > t0)) {
    t1 = t0 + 1.0 / recording.sample_rate_hz();
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();

  detail::QuietVtk quiet;
  vtkNew<vtkContextView> view;

  std::vector<vtkSmartPointer<vtkTable>> tables; // keep alive until rendering is done
  std::vector<vtkSmartPointer<vtkChartXY>> charts;
  for (int r = 0; r < rows; ++r) {
    const int axis = axes[static_cast<std::size_t>(r)];
    // One table per row: column 0 time, then one column per channel (mm, NaN where invalid
    // so vtkPlotLine breaks the line instead of drawing through bad samples).
    auto table = vtkSmartPointer<vtkTable>::New();
    vtkNew<vtkDoubleArray> time;
    time->SetName("time");
    time->SetNumberOfTuples(n);
    for (std::int64_t f = 0; f < n; ++f) {
      time->SetValue(f, recording.time_s(f));
    }
    table->AddColumn(time);
    Range range;
    for (int c : channels) {
      vtkNew<vtkDoubleArray> col;
      col->SetName(recording.channel_names()[static_cast<std::size_t>(c)].c_str());
      col->SetNumberOfTuples(n);
      for (std::int64_t f = 0; f < n; ++f) {
        const double v = recording.position(f, c)[axis];
        if (recording.is_valid(f, c) && std::isfinite(v)) {
          const double mm = m_to_mm(v);
          col->SetValue(f, mm);
          range.add(mm);
        } else {
          col->SetValue(f, nan);
        }
      }
      table->AddColumn(col);
    }
    tables.push_back(table);
    const Range yr = padded_mm(range);

    auto chart = vtkSmartPointer<vtkChartXY>::New();
    charts.push_back(chart);
    chart->SetLayoutStrategy(vtkChart::AXES_TO_RECT);
    const float y0 = bottom + float(rows - 1 - r) * (plot_h + gap); // first axis on top
    chart->SetSize(vtkRectf(left, y0, plot_w, plot_h));
    chart->SetAutoAxes(false);
    chart->SetShowLegend(r == 0);
    if (r == 0) {
      vtkChartLegend* legend = chart->GetLegend();
      // Placed by hand in the right margin (CUSTOM: vtkChartXY leaves it where we put it);
      // its bottom is fixed after a first render, once its height is known.
      legend->SetHorizontalAlignment(vtkChartLegend::CUSTOM);
      legend->SetVerticalAlignment(vtkChartLegend::CUSTOM);
      legend->SetPoint(vtkVector2f(left + plot_w + 12.0f, y0));
      legend->GetLabelProperties()->SetFontSize(12);
    }
    const char axis_name = "xyz"[axis];
    detail::style_axis(chart->GetAxis(vtkAxis::LEFT), std::string(1, axis_name) + " (mm)");
    detail::style_axis(chart->GetAxis(vtkAxis::BOTTOM), r + 1 == rows ? "time (s)" : "");
    for (int side : {vtkAxis::LEFT, vtkAxis::BOTTOM}) {
      chart->GetAxis(side)->SetVisible(true);
      chart->GetAxis(side)->SetBehavior(vtkAxis::FIXED);
    }
    chart->GetAxis(vtkAxis::LEFT)->SetRange(yr.lo, yr.hi);
    chart->GetAxis(vtkAxis::BOTTOM)->SetRange(t0, t1);
    chart->GetAxis(vtkAxis::RIGHT)->SetVisible(false);
    chart->GetAxis(vtkAxis::TOP)->SetVisible(false);

    for (std::size_t k = 0; k < channels.size(); ++k) {
      vtkPlot* line = chart->AddPlot(vtkChart::LINE);
      line->SetInputData(table, 0, static_cast<vtkIdType>(k + 1));
      const auto& rgb = kPalette[k % kPalette.size()];
      line->SetColor(rgb[0], rgb[1], rgb[2], 255);
      line->SetWidth(2.0f);
    }

    if (!options.segments.empty()) {
      // Boundaries: one two-point line each, kept out of the legend.
      std::vector<double> bounds;
      for (const auto& s : options.segments) {
        bounds.push_back(s.start_s);
        bounds.push_back(s.end_s);
      }
      std::sort(bounds.begin(), bounds.end());
      bounds.erase(std::unique(bounds.begin(), bounds.end()), bounds.end());
      for (double b : bounds) {
        if (b < t0 || b > t1) {
          continue;
        }
        detail::add_segment_line(chart, tables, b, yr.lo, b, yr.hi,
                                 {kBoundaryGrey, kBoundaryGrey, kBoundaryGrey}, 1.0f);
      }
      // Labels along the top axis of the top row, at each segment's middle.
      if (r == 0) {
        std::vector<double> positions;
        std::vector<std::string> labels;
        for (const auto& s : options.segments) {
          const double mid = 0.5 * (s.start_s + s.end_s);
          if (mid >= t0 && mid <= t1 && !s.label.empty()) {
            positions.push_back(mid);
            labels.push_back(s.label);
          }
        }
        detail::set_top_labels(chart, t0, t1, positions, labels);
      }
    }
    view->GetScene()->AddItem(chart);
  }
  if (!options.title.empty()) {
    // Drawn as the top chart's title, centred above its plot area (and segment labels).
    charts.front()->SetTitle(options.title);
    charts.front()->GetTitleProperties()->SetFontSize(16);
  }

  detail::prepare_window(view, options.width, options.height);
  vtkRenderWindow* window = view->GetRenderWindow();
  window->Render();
  // The legend's size is known once it has been painted: align its top with the top chart's.
  {
    vtkChartLegend* legend = charts.front()->GetLegend();
    const vtkRectf box = legend->GetBoundingRect(view->GetContext());
    const float top_edge = bottom + float(rows - 1) * (plot_h + gap) + plot_h;
    legend->SetPoint(vtkVector2f(left + plot_w + 12.0f, top_edge - box.GetHeight()));
    window->Render();
  }

  detail::write_window_png(window, png);
}

} // namespace artimate::viz
