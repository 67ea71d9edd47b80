#include "apps/cli.h"

#include "core/text.h"

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <vector>

namespace artimate::cli {

void print_error(std::string_view message) {
  std::cerr << "artimate: error: " << message << '\n' << std::flush;
}

void print_note(const GlobalOptions& globals, std::string_view message) {
  if (!globals.quiet) {
    std::cerr << message << '\n' << std::flush;
  }
}

void print_warnings(const GlobalOptions& globals, const std::vector<std::string>& warnings) {
  for (const std::string& w : warnings) {
    print_note(globals, "warning: " + w);
  }
}

void print_report(const GlobalOptions& globals, const nlohmann::json& report,
                  const std::string& summary, bool json) {
  if (json) {
    std::cout << report.dump(2) << "\n";
  } else if (!globals.quiet) {
    std::cout << summary;
  }
}

bool stderr_is_terminal() { return ::isatty(STDERR_FILENO) == 1; }

void check_output_path(const std::filesystem::path& out, bool force) {
  std::error_code ec;
  if (std::filesystem::exists(out, ec) && !force) {
    throw CommandError(out.string() + ": exists; pass --force to overwrite it");
  }
  if (std::filesystem::is_directory(out, ec)) {
    throw CommandError(out.string() + ": is a folder, expected a file name");
  }
  const std::filesystem::path parent = out.parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent, ec)) {
    throw CommandError(out.string() + ": folder " + parent.string() + " does not exist");
  }
}

ProgressBar::ProgressBar(const GlobalOptions& globals)
    : enabled_(!globals.quiet && stderr_is_terminal()) {}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::update(std::string_view stage, double fraction) {
  if (!enabled_) {
    return;
  }
  const auto now = std::chrono::steady_clock::now();
  const bool done = fraction >= 1.0;
  if (drawn_ && !done && now - last_ < std::chrono::milliseconds(50)) {
    return;
  }
  last_ = now;
  fraction = std::clamp(std::isfinite(fraction) ? fraction : 0.0, 0.0, 1.0);
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(std::lround(fraction * kWidth));
  std::string line = "\r[";
  line.append(static_cast<std::size_t>(filled), '#');
  line.append(static_cast<std::size_t>(kWidth - filled), ' ');
  line += "] ";
  const int percent = static_cast<int>(std::lround(fraction * 100.0));
  line += (percent < 10 ? "  " : percent < 100 ? " " : "") + std::to_string(percent) + "% ";
  line += stage.substr(0, 40);
  line += "\x1b[K"; // clear the rest of a longer previous line
  std::cerr << line << std::flush;
  drawn_ = true;
}

void ProgressBar::finish() {
  if (enabled_ && drawn_) {
    std::cerr << "\r\x1b[K" << std::flush;
    drawn_ = false;
  }
}

ProgressCallback ProgressBar::callback() {
  if (!enabled_) {
    return {};
  }
  return [this](std::string_view stage, double fraction) { update(stage, fraction); };
}

std::vector<std::string> split_list(std::string_view text, std::string_view option) {
  std::vector<std::string> out;
  for (std::string_view item : split(text, ',')) {
    item = trim(item);
    if (item.empty()) {
      throw UsageError(std::string(option) + ": empty item in '" + std::string(text) + "'");
    }
    out.emplace_back(item);
  }
  return out;
}

pipeline::FrameSelection parse_frame_selection(std::string_view text, std::string_view option) {
  const std::string opt(option);
  const std::string_view all = trim(text);
  if (all.empty()) {
    throw UsageError(opt + ": empty frame list (expected e.g. 0,10,20-30, 40-100:20 or all)");
  }
  pipeline::FrameSelection sel;
  sel.what = opt;
  if (all == "all") {
    return sel;
  }
  sel.all = false;
  for (const std::string& item : split_list(all, option)) {
    const std::string bad = opt + ": '" + item + "' is not a frame N, a range A-B or A-B:STEP";
    std::string_view range = item;
    std::int64_t step = 1;
    if (const auto colon = item.find(':'); colon != std::string::npos) {
      const auto st = parse_int(trim(std::string_view(item).substr(colon + 1)));
      if (!st) {
        throw UsageError(bad);
      }
      if (*st < 1) {
        throw UsageError(opt + ": the step in '" + item + "' must be at least 1");
      }
      step = *st;
      range = std::string_view(item).substr(0, colon);
    }
    const auto dash = range.find('-', 1); // a leading '-' is a sign: a negative frame
    pipeline::FrameSelection::Range r;
    r.step = step;
    if (dash == std::string_view::npos) {
      const auto f = parse_int(trim(range));
      if (!f || step != 1) {
        throw UsageError(step != 1 ? opt + ": '" + item + "': a step needs a range A-B:STEP" : bad);
      }
      r.first = r.last = *f;
    } else {
      const auto a = parse_int(trim(range.substr(0, dash)));
      const auto b = parse_int(trim(range.substr(dash + 1)));
      if (!a || !b) {
        throw UsageError(bad);
      }
      r.first = *a;
      r.last = *b;
      if (r.last < r.first) {
        throw UsageError(opt + ": the range '" + item + "' runs backwards");
      }
    }
    if (r.first < 0) {
      throw UsageError(opt + ": frame " + std::to_string(r.first) + " in '" + item + "' is negative");
    }
    sel.ranges.push_back(r);
  }
  return sel;
}

std::string parse_error_of(const std::function<void(const std::string&)>& parse,
                           const std::string& text) {
  try {
    parse(text);
    return {};
  } catch (const std::exception& e) {
    return e.what();
  }
}

std::string fixed(double value, int decimals) {
  if (std::isnan(value)) {
    return "nan";
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return buf;
}

} // namespace artimate::cli
