#pragma once
/// \file
/// \brief Internal to viz/ (not installed API): the pieces every offscreen VTK chart shares
/// — the palette, size checks, the X display check, padded axis ranges, a Unicode font for
/// labels, axis styling, segment marks, and rendering a context view to a PNG written
/// atomically. Used by viz/plot.cpp and viz/audit_plots.cpp (viz/render.cpp takes the size
/// check and the font); silencing VTK's output window comes from viz/render_detail.h.

#include "core/error.h"
#include "core/file_io.h"
#include "viz/render_detail.h"

#include <vtkAxis.h>
#include <vtkChartXY.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPlot.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace artimate::viz::detail {

constexpr int kMinImageSize = 64;
constexpr int kMaxImageSize = 8192;
constexpr unsigned char kBoundaryGrey = 160; ///< segment boundaries

/// Tableau-10, then its light variants (Tableau-20's second halves): up to 20 distinct
/// series colours, readable on white and by most colour-blind readers.
constexpr std::array<std::array<unsigned char, 3>, 20> kPalette{{
    {31, 119, 180}, {255, 127, 14}, {44, 160, 44}, {214, 39, 40}, {148, 103, 189},
    {140, 86, 75}, {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207},
    {174, 199, 232}, {255, 187, 120}, {152, 223, 138}, {255, 152, 150}, {197, 176, 213},
    {196, 156, 148}, {247, 182, 210}, {199, 199, 199}, {219, 219, 141}, {158, 218, 229}}};

/// \throws InputError "<context>: image <what> <value> px out of range [64, 8192]"
inline void check_image_size(std::string_view context, const char* what, int value) {
  if (value < kMinImageSize || value > kMaxImageSize) {
    throw InputError(std::string(context) + ": image " + what + " " + std::to_string(value) +
                     " px out of range [" + std::to_string(kMinImageSize) + ", " +
                     std::to_string(kMaxImageSize) + "]");
  }
}

/// Debian's VTK renders through GLX and aborts the process without an X server, so fail
/// first with an actionable message. (QuietVtk and has_display come from render_detail.h.)
/// \throws IoError when DISPLAY is unset or empty (Linux)
inline void require_chart_display(std::string_view context) {
  if (!has_display()) {
    throw IoError(std::string(context) +
                  ": no X display for offscreen rendering (DISPLAY is not set); "
                  "run under `xvfb-run -a`");
  }
}

/// Code points of a UTF-8 string (continuation bytes not counted), for sizing margins.
inline std::size_t utf8_length(const std::string& s) {
  std::size_t n = 0;
  for (unsigned char ch : s) {
    n += (ch & 0xC0) != 0x80 ? 1 : 0;
  }
  return n;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (std::isfinite(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  bool empty() const { return !(lo <= hi); }
};

/// A padded (5 % each side), non-degenerate range, so flat or empty data still get a
/// readable axis.
inline Range padded(Range r) {
  if (r.empty()) {
    return Range{-1.0, 1.0};
  }
  double span = r.hi - r.lo;
  if (span < 1e-9 * std::max(1.0, std::abs(r.lo))) {
    span = std::max(1e-3, std::abs(r.lo) * 0.01);
    return Range{r.lo - span, r.hi + span};
  }
  return Range{r.lo - 0.05 * span, r.hi + 0.05 * span};
}

/// The built-in VTK fonts lack IPA glyphs (ʃ, ə, ː); phone labels need a Unicode font.
/// Empty when none of the usual Debian/Fedora/macOS locations has one.
inline std::string unicode_font_file() {
  for (const char* candidate : {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                                "/usr/share/fonts/dejavu/DejaVuSans.ttf",
                                "/Library/Fonts/Arial Unicode.ttf"}) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(candidate, ec)) {
      return candidate;
    }
  }
  return {};
}

inline void style_axis(vtkAxis* axis, const std::string& title) {
  axis->SetTitle(title);
  axis->GetTitleProperties()->SetFontSize(14);
  axis->GetTitleProperties()->BoldOff();
  axis->GetLabelProperties()->SetFontSize(12);
}

/// A straight two-point line (x0, y0)–(x1, y1) added to `chart`, kept out of the legend.
/// The table is appended to `keep` so it outlives the rendering.
inline vtkPlot* add_segment_line(vtkChartXY* chart, std::vector<vtkSmartPointer<vtkTable>>& keep,
                                 double x0, double y0, double x1, double y1,
                                 const std::array<unsigned char, 3>& rgb, float width) {
  auto table = vtkSmartPointer<vtkTable>::New();
  vtkNew<vtkDoubleArray> xs;
  xs->SetName("x");
  xs->InsertNextValue(x0);
  xs->InsertNextValue(x1);
  vtkNew<vtkDoubleArray> ys;
  ys->SetName("y");
  ys->InsertNextValue(y0);
  ys->InsertNextValue(y1);
  table->AddColumn(xs);
  table->AddColumn(ys);
  keep.push_back(table);
  vtkPlot* line = chart->AddPlot(vtkChart::LINE);
  line->SetInputData(table, 0, 1);
  line->SetColor(rgb[0], rgb[1], rgb[2], 255);
  line->SetWidth(width);
  line->SetLegendVisibility(false);
  return line;
}

/// Labels along the chart's top axis at the given x positions (Unicode font when found).
inline void set_top_labels(vtkChartXY* chart, double x0, double x1,
                           const std::vector<double>& positions,
                           const std::vector<std::string>& labels) {
  vtkAxis* top = chart->GetAxis(vtkAxis::TOP);
  vtkNew<vtkDoubleArray> pos;
  vtkNew<vtkStringArray> text;
  for (std::size_t i = 0; i < positions.size(); ++i) {
    pos->InsertNextValue(positions[i]);
    text->InsertNextValue(labels[i]);
  }
  top->SetVisible(true);
  top->SetBehavior(vtkAxis::FIXED);
  top->SetRange(x0, x1);
  top->SetTitle("");
  top->SetGridVisible(false);
  top->GetLabelProperties()->SetFontSize(12);
  if (const std::string font = unicode_font_file(); !font.empty()) {
    top->GetLabelProperties()->SetFontFamily(VTK_FONT_FILE);
    top->GetLabelProperties()->SetFontFile(font.c_str());
  }
  top->SetCustomTickPositions(pos, text);
}

/// Sets up `view`'s window for offscreen rendering at width × height on white.
inline void prepare_window(vtkContextView* view, int width, int height) {
  view->GetRenderer()->SetBackground(1.0, 1.0, 1.0);
  vtkRenderWindow* window = view->GetRenderWindow();
  window->SetOffScreenRendering(1);
  window->SetMultiSamples(0);
  window->SetSize(width, height);
}

/// Grabs the rendered window as RGB, encodes it as PNG in memory and writes it atomically.
/// \throws IoError if encoding produced nothing or the file cannot be written
inline void write_window_png(vtkRenderWindow* window, const std::filesystem::path& png) {
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  vtkNew<vtkPNGWriter> writer;
  writer->SetInputConnection(grab->GetOutputPort());
  writer->WriteToMemoryOn();
  writer->Write();
  vtkUnsignedCharArray* bytes = writer->GetResult();
  if (bytes == nullptr || bytes->GetNumberOfValues() == 0) {
    throw IoError(png.string() + ": PNG encoding of the rendered plot produced no data");
  }
  write_file_atomic(png, std::string_view(reinterpret_cast<const char*>(bytes->GetPointer(0)),
                                          static_cast<std::size_t>(bytes->GetNumberOfValues())));
}

} // namespace artimate::viz::detail
