#include "ema/track_layout.h"

#include "core/error.h"
#include "core/text.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <set>

namespace artimate::ema {

namespace {

bool ends_with_ci(std::string_view s, std::string_view suffix) {
  if (s.size() < suffix.size()) {
    return false;
  }
  const std::string_view tail = s.substr(s.size() - suffix.size());
  for (std::size_t i = 0; i < suffix.size(); ++i) {
    if (ascii_lower(tail[i]) != suffix[i]) {
      return false;
    }
  }
  return true;
}

const char* field_suffix(CoilField f) {
  switch (f) {
  case CoilField::px:
    return "_x";
  case CoilField::py:
    return "_y";
  case CoilField::pz:
    return "_z";
  case CoilField::ox:
    return "_ox";
  case CoilField::oy:
    return "_oy";
  case CoilField::oz:
    return "_oz";
  case CoilField::rms:
    return "_rms";
  case CoilField::phi:
    return "_phi";
  case CoilField::theta:
    return "_theta";
  case CoilField::extra:
    return "_extra";
  }
  return "";
}

std::string axes_text(const std::array<bool, 3>& axes) {
  std::string s;
  const char* names[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    if (axes[static_cast<std::size_t>(a)]) {
      s += names[a];
    }
  }
  return s.empty() ? "none" : s;
}

// The lower median: with an even count it is the smaller middle value, so that with few
// rows one long step (a gap) cannot pull the typical step up to meet it.
double lower_median(std::vector<double> v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>((v.size() - 1) / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// The shortest decimal rate (0 to 3 decimals) within `rel_tol` of `rate`, else `rate`:
// float32 or fixed-decimal time stamps cannot pin the rate down further than that, and a
// round number is then the honest reading (200 Hz rather than 199.9999952 Hz).
double snap_rate(double rate, double rel_tol) {
  double scale = 1.0;
  for (int d = 0; d <= 3; ++d, scale *= 10.0) {
    const double c = std::round(rate * scale) / scale;
    if (c > 0.0 && std::abs(c - rate) <= rel_tol * rate) {
      return c;
    }
  }
  return rate;
}

constexpr double kDoubleEps = 2.220446049250313e-16;

} // namespace

std::optional<std::pair<std::string, CoilField>> split_coil_column(std::string_view name) {
  // Longer suffixes first, so that "T1_ox" is an orientation and not coil "T1_o", axis x.
  static const std::pair<const char*, CoilField> kSuffixes[] = {
      {"_theta", CoilField::theta}, {"_extra", CoilField::extra}, {"_phi", CoilField::phi},
      {"_rms", CoilField::rms}, {"_px", CoilField::px}, {"_py", CoilField::py},
      {"_pz", CoilField::pz},   {"_ox", CoilField::ox}, {"_oy", CoilField::oy},
      {"_oz", CoilField::oz},   {"_x", CoilField::px},  {"_y", CoilField::py},
      {"_z", CoilField::pz},
  };
  for (const auto& [suffix, field] : kSuffixes) {
    const std::string_view sv(suffix);
    if (ends_with_ci(name, sv) && name.size() > sv.size()) {
      return std::make_pair(std::string(name.substr(0, name.size() - sv.size())), field);
    }
  }
  return std::nullopt;
}

CoilLayout group_coil_columns(const std::vector<std::string>& names, const ColumnFailure& fail,
                              bool allow_carstens) {
  CoilLayout layout;
  std::map<std::string, std::size_t> coil_index;
  std::vector<int> first_column;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string& name = names[i];
    if (name.empty()) {
      continue;
    }
    const int column = static_cast<int>(i);
    auto split = split_coil_column(name);
    if (split && !allow_carstens &&
        (split->second == CoilField::phi || split->second == CoilField::theta ||
         split->second == CoilField::extra)) {
      split.reset();
    }
    if (!split) {
      fail(column, "'" + name +
                       "' does not name a coil field; expected <coil>_x, _y, _z (or _px, _py, "
                       "_pz), <coil>_ox, _oy, _oz" +
                       std::string(allow_carstens ? ", <coil>_phi, _theta, <coil>_extra" : "") +
                       " or <coil>_rms");
      continue;
    }
    const auto [it, inserted] = coil_index.emplace(split->first, layout.coils.size());
    if (inserted) {
      layout.coils.push_back(CoilColumns{split->first, {{-1, -1, -1}}, {{-1, -1, -1}}, -1, {{-1, -1}}, -1});
      first_column.push_back(column);
    }
    CoilColumns& coil = layout.coils[it->second];
    int* slot = nullptr;
    switch (split->second) {
    case CoilField::px:
    case CoilField::py:
    case CoilField::pz:
      slot = &coil.position[static_cast<std::size_t>(int(split->second) - int(CoilField::px))];
      if (ends_with_ci(name, "_px") || ends_with_ci(name, "_py") || ends_with_ci(name, "_pz")) {
        layout.has_p_suffix = true;
      }
      break;
    case CoilField::ox:
    case CoilField::oy:
    case CoilField::oz:
      slot = &coil.orientation[static_cast<std::size_t>(int(split->second) - int(CoilField::ox))];
      break;
    case CoilField::rms:
      slot = &coil.rms;
      break;
    case CoilField::phi:
      slot = &coil.angles[0];
      break;
    case CoilField::theta:
      slot = &coil.angles[1];
      break;
    case CoilField::extra:
      slot = &coil.extra;
      break;
    }
    if (*slot >= 0) {
      fail(column, "duplicate column '" + name + "': coil '" + coil.name + "' already has its " +
                       std::string(field_suffix(split->second)).substr(1) + " in column " +
                       std::to_string(*slot + 1) + " ('" +
                       names[static_cast<std::size_t>(*slot)] + "')");
    }
    *slot = column;
  }
  if (layout.coils.empty()) {
    fail(-1, "no coil columns; expected <coil>_x, <coil>_y, <coil>_z columns");
    return layout;
  }
  for (std::size_t k = 0; k < layout.coils.size(); ++k) {
    const CoilColumns& coil = layout.coils[k];
    std::array<bool, 3> axes{};
    int count = 0;
    for (std::size_t a = 0; a < 3; ++a) {
      axes[a] = coil.position[a] >= 0;
      count += axes[a] ? 1 : 0;
    }
    if (count < 2) {
      fail(first_column[k], "coil '" + coil.name + "' has position axes " + axes_text(axes) +
                                "; expected at least two of <coil>_x, _y, _z");
    }
    if (k == 0) {
      layout.axes = axes;
    } else if (axes != layout.axes) {
      fail(first_column[k], "coil '" + coil.name + "' has position axes " + axes_text(axes) +
                                " but coil '" + layout.coils[0].name + "' has " +
                                axes_text(layout.axes) + "; all coils need the same axes");
    }
    int orientation_count = 0;
    for (int c : coil.orientation) {
      orientation_count += c >= 0 ? 1 : 0;
    }
    if (orientation_count != 0 && orientation_count != 3) {
      fail(first_column[k], "coil '" + coil.name +
                                "' has only some of <coil>_ox, _oy, _oz; expected all three");
    }
    const int angle_count = (coil.angles[0] >= 0 ? 1 : 0) + (coil.angles[1] >= 0 ? 1 : 0);
    if (angle_count == 1) {
      fail(first_column[k], "coil '" + coil.name + "' has only one of <coil>_phi, _theta; "
                                "expected both");
    }
    if (angle_count == 2 && orientation_count == 3) {
      fail(first_column[k], "coil '" + coil.name + "' has both _phi/_theta angles and "
                                "_ox/_oy/_oz; expected one orientation");
    }
    layout.has_angles = layout.has_angles || angle_count == 2;
    layout.has_extra = layout.has_extra || coil.extra >= 0;
    layout.has_orientation = layout.has_orientation || orientation_count == 3 || angle_count == 2;
    layout.has_rms = layout.has_rms || coil.rms >= 0;
  }
  layout.dimensions = (layout.axes[0] && layout.axes[1] && layout.axes[2]) ? 3 : 2;
  return layout;
}

std::optional<std::pair<std::string, std::string>> split_unit(std::string_view name) {
  const std::size_t open = name.find('[');
  if (open == std::string_view::npos) {
    if (name.find(']') != std::string_view::npos) {
      return std::nullopt;
    }
    return std::make_pair(std::string(trim(name)), std::string());
  }
  const std::size_t close = name.find(']', open);
  if (close == std::string_view::npos || !trim(name.substr(close + 1)).empty()) {
    return std::nullopt;
  }
  return std::make_pair(std::string(trim(name.substr(0, open))),
                        std::string(trim(name.substr(open + 1, close - open - 1))));
}

TimeGrid fit_time_grid(const std::vector<double>& times, const std::vector<double>& resolution,
                       const TimeGridOptions& options, const RowFailure& fail) {
  const std::size_t n = times.size();
  if (n < 2) {
    fail(0, "found " + std::to_string(n) +
                " frame(s); at least 2 are needed to derive the sample rate from the times");
    return {};
  }
  auto res = [&](std::size_t i) { return resolution.empty() ? 0.0 : resolution[i]; };
  std::vector<double> steps(n - 1);
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(times[i])) {
      fail(i, "time " + format_double(times[i]) + " s is not a finite number");
    }
    if (i > 0) {
      steps[i - 1] = times[i] - times[i - 1];
      if (!(steps[i - 1] > 0.0)) {
        fail(i, "time " + format_double(times[i]) + " s is not after the previous time " +
                    format_double(times[i - 1]) + " s; expected increasing times");
      }
    }
  }

  TimeGrid grid;
  grid.time_origin_s = times[0];
  grid.frame_of_row.resize(n);
  if (options.first_step_only || !options.fill_gaps) {
    for (std::size_t i = 0; i < n; ++i) {
      grid.frame_of_row[i] = static_cast<std::int64_t>(i);
    }
  }
  // Time stamps so close together that the rate overflows (denormal steps) are not a grid.
  auto checked = [&](double rate) {
    if (!std::isfinite(rate) || !(rate > 0.0)) {
      fail(1, "the times give no finite sample rate (step " + format_double(steps[0]) + " s)");
    }
    return rate;
  };
  if (options.first_step_only) {
    const double step = steps[0];
    const double tol = res(0) + res(1) +
                       4.0 * kDoubleEps * std::max(std::abs(times[0]), std::abs(times[1]));
    grid.sample_rate_hz = checked(snap_rate(1.0 / step, tol / step));
    grid.num_frames = static_cast<std::int64_t>(n);
    return grid;
  }

  const double typical = lower_median(steps);
  if (options.fill_gaps) {
    // A gap is read from the step length; capping it keeps one bad time stamp from asking
    // for billions of frames.
    const double max_gap = std::max(1000.0, double(n));
    std::int64_t frame = 0;
    for (std::size_t i = 1; i < n; ++i) {
      const double ratio = steps[i - 1] / typical;
      if (ratio - 1.0 > max_gap) {
        fail(i, "time jumps from " + format_double(times[i - 1]) + " s to " +
                    format_double(times[i]) + " s, a gap of about " +
                    format_double(std::round(ratio) - 1.0) + " frames at the typical step " +
                    format_double(typical) + " s");
      }
      const auto k = std::max<std::int64_t>(1, std::llround(ratio));
      grid.inserted_frames += k - 1;
      frame += k;
      grid.frame_of_row[i] = frame;
    }
  }
  grid.num_frames = grid.frame_of_row.back() + 1;

  // Least-squares slope of time against frame index: jittered clocks (NDI's audio time)
  // average out, where the median step would round the rate to the clock's tick.
  double mean_k = 0.0;
  double mean_t = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    mean_k += double(grid.frame_of_row[i]);
    mean_t += times[i] - times[0];
  }
  mean_k /= double(n);
  mean_t /= double(n);
  double skt = 0.0;
  double skk = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double dk = double(grid.frame_of_row[i]) - mean_k;
    skt += dk * (times[i] - times[0] - mean_t);
    skk += dk * dk;
  }
  const double period = skt / skk;
  double max_res = 0.0;
  double max_abs = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    max_res = std::max(max_res, res(i));
    max_abs = std::max(max_abs, std::abs(times[i]));
  }
  const double span = times[n - 1] - times[0];
  const double tol = (2.0 * max_res + 8.0 * kDoubleEps * max_abs) / span;
  grid.sample_rate_hz = checked(snap_rate(1.0 / period, tol));
  return grid;
}

double fixed_decimal_resolution(const std::vector<std::string_view>& fields) {
  int decimals = -1;
  for (std::string_view f : fields) {
    f = trim(f);
    if (f.find_first_of("eE") != std::string_view::npos) {
      return 0.0;
    }
    const std::size_t dot = f.find('.');
    const int d = dot == std::string_view::npos ? 0 : static_cast<int>(f.size() - dot - 1);
    if (decimals >= 0 && d != decimals) {
      return 0.0;
    }
    decimals = d;
  }
  if (decimals <= 0) {
    return 0.0;
  }
  return 0.5 * std::pow(10.0, -decimals);
}

double float32_resolution(double t) { return std::abs(t) * 5.9604644775390625e-8; }

void check_column_writable(const Recording& recording, std::string_view writer,
                           std::string_view forbidden) {
  const std::string who(writer);
  if (recording.num_channels() == 0) {
    throw InputError(who + ": the recording has no channels");
  }
  if (recording.num_frames() < 2) {
    throw InputError(who + ": the recording has " + std::to_string(recording.num_frames()) +
                     " frame(s); at least 2 are needed so that a reader can recover the "
                     "sample rate from the time column");
  }
  if (!(recording.sample_rate_hz() > 0.0) || !std::isfinite(recording.sample_rate_hz())) {
    throw InputError(who + ": sample rate " + format_double(recording.sample_rate_hz()) +
                     " Hz is not a positive number");
  }
  std::set<std::string> seen;
  for (int c = 0; c < recording.num_channels(); ++c) {
    const std::string& name = recording.channel_names()[static_cast<std::size_t>(c)];
    if (name.empty()) {
      throw InputError(who + ": channel " + std::to_string(c) + " has an empty name");
    }
    // Inner spaces are fine ("Sensor 1" from NDI files): both the readers and EST keep the
    // rest of the line or field; leading/trailing ones would be trimmed away on reading.
    bool bad = name.front() == ' ' || name.back() == ' ';
    for (char ch : name) {
      const auto u = static_cast<unsigned char>(ch);
      bad = bad || u < 0x20 || u == 0x7f || forbidden.find(ch) != std::string_view::npos;
    }
    if (bad) {
      throw InputError(who + ": channel name '" + name +
                       "' starts or ends with a space, or contains a control character" +
                       (forbidden.empty() ? std::string()
                                          : " or one of " + std::string(forbidden)) +
                       "; rename the channel first");
    }
    if (!seen.insert(name).second) {
      throw InputError(who + ": two channels are named '" + name +
                       "'; channel names must be unique");
    }
  }
}

std::string format_double(double v) {
  if (std::isnan(v)) {
    return "nan";
  }
  if (std::isinf(v)) {
    return v > 0 ? "inf" : "-inf";
  }
  char buf[64];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  (void)ec;
  return std::string(buf, ptr);
}

} // namespace artimate::ema
