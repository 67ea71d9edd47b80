#include "ema/segmentation.h"

#include "core/error.h"
#include "core/file_io.h"
#include "core/text.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <system_error>

namespace artimate::ema {

namespace detail {
// Implemented in ema/segmentation_lab.cpp; declared here rather than in the header because
// only the dispatcher needs the `detected` flag (it adds a hint to the backwards-time error).
Segmentation read_column_lab(std::string_view bytes, const std::filesystem::path& file,
                             const SegmentationReadOptions& options, bool is_htk,
                             bool detected);
} // namespace detail

namespace {

std::string in_quotes(std::string_view s) {
  return "'" + std::string(s) + "'";
}

std::string names_list(const Segmentation& segmentation) {
  if (segmentation.tiers.empty()) {
    return "(none)";
  }
  std::string out;
  for (const Tier& t : segmentation.tiers) {
    out += (out.empty() ? "" : ", ") + in_quotes(t.name);
  }
  return out;
}

std::string item_place(const Tier& tier, std::size_t i) {
  const Segment& s = tier.items[i];
  return "tier " + in_quotes(tier.name) + " item " + std::to_string(i) + " [" +
         detail::format_shortest(s.start_s) + ", " + detail::format_shortest(s.end_s) + "]";
}

std::string shown_line(std::string_view line) {
  line = trim(line);
  if (line.size() > 60) {
    return in_quotes(std::string(line.substr(0, 60)) + "...");
  }
  return in_quotes(line);
}

std::int64_t line_of_offset(std::string_view bytes, std::size_t offset) {
  const auto end = bytes.begin() + static_cast<std::ptrdiff_t>(offset);
  return 1 + static_cast<std::int64_t>(std::count(bytes.begin(), end, '\n'));
}

[[noreturn]] void throw_encoding(const std::filesystem::path& file, std::int64_t line,
                                 std::size_t offset, const std::string& message) {
  throw FormatError::at_line(file, line, "byte offset " + std::to_string(offset) + ": " + message);
}

void append_utf8(std::string& out, std::uint32_t cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

// Praat writes UTF-16 (with a byte-order mark) whenever a TextGrid holds non-ASCII text and
// the user has not chosen UTF-8, so this path matters for IPA labels.
std::string decode_utf16(std::string_view bytes, bool little_endian,
                         const std::filesystem::path& file) {
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::size_t n = bytes.size();
  std::string out;
  out.reserve(n);
  std::int64_t line = 1;
  auto unit_at = [&](std::size_t i) -> std::uint32_t {
    return little_endian ? (p[i] | (p[i + 1] << 8)) : ((p[i] << 8) | p[i + 1]);
  };
  std::size_t i = 2;
  while (i < n) {
    if (i + 1 >= n) {
      throw_encoding(file, line, i,
                     "UTF-16 text (byte-order mark " +
                         std::string(little_endian ? "FF FE" : "FE FF") +
                         ") ends in the middle of a 2-byte unit");
    }
    std::uint32_t cp = unit_at(i);
    const std::size_t start = i;
    i += 2;
    if (cp >= 0xD800 && cp <= 0xDBFF) {
      if (i + 1 >= n) {
        throw_encoding(file, line, start, "invalid UTF-16: high surrogate without its pair");
      }
      const std::uint32_t low = unit_at(i);
      if (low < 0xDC00 || low > 0xDFFF) {
        throw_encoding(file, line, start, "invalid UTF-16: high surrogate without its pair");
      }
      i += 2;
      cp = 0x10000 + ((cp - 0xD800) << 10) + (low - 0xDC00);
    } else if (cp >= 0xDC00 && cp <= 0xDFFF) {
      throw_encoding(file, line, start, "invalid UTF-16: low surrogate without its pair");
    } else if (cp == 0) {
      throw_encoding(file, line, start, "NUL character in UTF-16 text");
    }
    if (cp == '\n') {
      ++line;
    }
    append_utf8(out, cp);
  }
  return out;
}

bool is_column_lab_line(std::string_view line) {
  const auto fields = split_whitespace(line);
  return fields.size() >= 2 && parse_double(fields[0]) && parse_double(fields[1]);
}

/// "start,end,..." with numeric times and at least 3 fields, or the header "start,end,...".
bool is_trans_line(std::string_view line) {
  const auto fields = split(trim(line), ',');
  if (fields.size() < 3) {
    return false;
  }
  return (parse_double(trim(fields[0])) && parse_double(trim(fields[1]))) ||
         (trim(fields[0]) == "start" && trim(fields[1]) == "end");
}

bool textgrid_is_short(const std::vector<std::string_view>& lines, std::size_t first) {
  if (lines[first].find("ooTextFile short") != std::string_view::npos) {
    return true;
  }
  bool seen_class = false;
  for (std::size_t i = first + 1; i < lines.size(); ++i) {
    const std::string_view t = trim(lines[i]);
    if (t.empty() || t.front() == '!') {
      continue;
    }
    if (!seen_class && t.find("TextGrid") != std::string_view::npos) {
      seen_class = true;
      continue;
    }
    // The long form labels every value ("xmin = 0"); the short form has bare values.
    return t.find('=') == std::string_view::npos;
  }
  return false;
}

// HTK times are integer counts of 100 ns, MOCHA times are seconds with decimals. Integers
// that are all small cannot be told apart: in 100 ns units they would span under 1 ms, in
// seconds they are plausible; a wrong guess is off by 10^7, so ask the caller instead.
SegmentationFormat detect_column_unit(const std::vector<std::string_view>& lines,
                                      const std::filesystem::path& file,
                                      std::int64_t first_line) {
  bool has_decimal = false;
  std::int64_t largest = 0;
  for (std::string_view line : lines) {
    const std::string_view t = trim(line);
    if (t == "///") {
      break;
    }
    const auto fields = split_whitespace(t);
    for (std::size_t k = 0; k < fields.size() && k < 2; ++k) {
      if (const auto v = parse_int(fields[k])) {
        largest = std::max(largest, *v < 0 ? -*v : *v);
      } else if (parse_double(fields[k])) {
        has_decimal = true;
      }
    }
  }
  if (has_decimal) {
    return SegmentationFormat::mocha_lab;
  }
  if (largest >= 10000) {
    return SegmentationFormat::htk_lab;
  }
  throw FormatError::at_line(
      file, first_line,
      "cannot tell HTK (integer times in 100 ns units) from MOCHA (times in seconds): every "
      "time is a small integer (largest " +
          std::to_string(largest) +
          "); set the format explicitly (SegmentationReadOptions::format = htk_lab or "
          "mocha_lab)");
}

SegmentationFormat detect_from_text(std::string_view text, const std::filesystem::path& file) {
  const auto lines = split_lines(text);
  std::size_t first = 0;
  while (first < lines.size() && trim(lines[first]).empty()) {
    ++first;
  }
  if (first == lines.size()) {
    throw FormatError::at_line(file, 1,
                               "empty file: expected a Praat TextGrid or a .lab label file");
  }
  const std::int64_t first_line = static_cast<std::int64_t>(first) + 1;
  const std::string_view head = trim(lines[first]);
  const std::string ext = lower_extension(file);
  if (head.rfind("File type", 0) == 0 && head.find("ooTextFile") != std::string_view::npos) {
    return textgrid_is_short(lines, first) ? SegmentationFormat::textgrid_short
                                           : SegmentationFormat::textgrid_long;
  }
  if (ext == "textgrid") {
    throw FormatError::at_line(file, first_line,
                               "not a Praat TextGrid: expected the first line "
                               "'File type = \"ooTextFile\"', found " +
                                   shown_line(head));
  }
  for (std::string_view line : lines) {
    if (trim(line) == "#") {
      return SegmentationFormat::xwaves_lab;
    }
  }
  if (is_trans_line(head) || ext == "trans") {
    return SegmentationFormat::mview_trans;
  }
  if (is_column_lab_line(head)) {
    return detect_column_unit(lines, file, first_line);
  }
  if (ext == "lab") {
    // Header-like text without "#": let the Xwaves reader report the missing line.
    return SegmentationFormat::xwaves_lab;
  }
  throw FormatError::at_line(
      file, first_line,
      "unknown segmentation format: expected a Praat TextGrid ('File type = \"ooTextFile\"'), "
      "an Xwaves .lab (header, '#', 'end_time colour label' lines) or HTK/MOCHA "
      "'start end label' lines; found " +
          shown_line(head));
}

} // namespace

// ---- Types ---------------------------------------------------------------------------

std::optional<std::size_t> Tier::index_at(double t) const {
  if (items.empty() || std::isnan(t)) {
    return std::nullopt;
  }
  if (!is_interval) {
    const auto it = std::lower_bound(items.begin(), items.end(), t,
                                     [](const Segment& s, double v) { return s.start_s < v; });
    if (it != items.end() && it->start_s == t) {
      return static_cast<std::size_t>(it - items.begin());
    }
    return std::nullopt;
  }
  // The last item starting at or before t is the only candidate, since items do not overlap.
  const auto it = std::upper_bound(items.begin(), items.end(), t,
                                   [](double v, const Segment& s) { return v < s.start_s; });
  if (it == items.begin()) {
    return std::nullopt;
  }
  const std::size_t i = static_cast<std::size_t>(it - items.begin()) - 1;
  const Segment& s = items[i];
  if (t < s.end_s) {
    return i;
  }
  if (i + 1 == items.size() && t == s.end_s && s.start_s < s.end_s) {
    return i;
  }
  return std::nullopt;
}

const Segment* Tier::segment_at(double t) const {
  const auto i = index_at(t);
  return i ? &items[*i] : nullptr;
}

const Tier* Segmentation::find_tier(std::string_view name) const {
  for (const Tier& t : tiers) {
    if (t.name == name) {
      return &t;
    }
  }
  return nullptr;
}

Tier* Segmentation::find_tier(std::string_view name) {
  for (Tier& t : tiers) {
    if (t.name == name) {
      return &t;
    }
  }
  return nullptr;
}

const Tier& Segmentation::tier(std::string_view name) const {
  if (const Tier* t = find_tier(name)) {
    return *t;
  }
  throw InputError("no tier named " + in_quotes(name) + "; the tiers are " + names_list(*this));
}

std::vector<std::string> Segmentation::tier_names() const {
  std::vector<std::string> out;
  out.reserve(tiers.size());
  for (const Tier& t : tiers) {
    out.push_back(t.name);
  }
  return out;
}

bool operator==(const Segment& a, const Segment& b) {
  return a.start_s == b.start_s && a.end_s == b.end_s && a.label == b.label;
}
bool operator!=(const Segment& a, const Segment& b) { return !(a == b); }
bool operator==(const Tier& a, const Tier& b) {
  return a.name == b.name && a.is_interval == b.is_interval && a.items == b.items;
}
bool operator!=(const Tier& a, const Tier& b) { return !(a == b); }
bool operator==(const Segmentation& a, const Segmentation& b) {
  return a.tiers == b.tiers && a.start_s == b.start_s && a.end_s == b.end_s &&
         a.xwaves_header == b.xwaves_header;
}
bool operator!=(const Segmentation& a, const Segmentation& b) { return !(a == b); }

void validate(const Tier& tier) {
  if (const auto bad = find_invalid_utf8(tier.name)) {
    throw InputError("tier name is not valid UTF-8 (byte " + std::to_string(*bad) + ")");
  }
  for (std::size_t i = 0; i < tier.items.size(); ++i) {
    const Segment& s = tier.items[i];
    if (!std::isfinite(s.start_s) || !std::isfinite(s.end_s)) {
      throw InputError(item_place(tier, i) + ": times must be finite");
    }
    if (s.start_s > s.end_s) {
      throw InputError(item_place(tier, i) + ": starts after it ends");
    }
    if (!tier.is_interval && s.start_s != s.end_s) {
      throw InputError(item_place(tier, i) +
                       ": an item of a point tier must have start_s == end_s");
    }
    if (i > 0) {
      const Segment& prev = tier.items[i - 1];
      if (s.start_s < prev.start_s) {
        throw InputError(item_place(tier, i) + ": not sorted, it starts before item " +
                         std::to_string(i - 1) + " (" + detail::format_shortest(prev.start_s) +
                         " s)");
      }
      if (tier.is_interval && s.start_s < prev.end_s) {
        throw InputError(item_place(tier, i) + ": overlaps item " + std::to_string(i - 1) +
                         ", which ends at " + detail::format_shortest(prev.end_s) + " s");
      }
    }
    if (const auto bad = find_invalid_utf8(s.label)) {
      throw InputError(item_place(tier, i) + ": label is not valid UTF-8 (byte " +
                       std::to_string(*bad) + ")");
    }
  }
}

void validate(const Segmentation& segmentation) {
  for (const Tier& t : segmentation.tiers) {
    validate(t);
  }
  const auto& a = segmentation.start_s;
  const auto& b = segmentation.end_s;
  if ((a && !std::isfinite(*a)) || (b && !std::isfinite(*b))) {
    throw InputError("segmentation domain must be finite");
  }
  if (a && b && *a > *b) {
    throw InputError("segmentation domain starts (" + detail::format_shortest(*a) +
                     " s) after it ends (" + detail::format_shortest(*b) + " s)");
  }
  for (const Tier& t : segmentation.tiers) {
    for (std::size_t i = 0; i < t.items.size(); ++i) {
      if ((a && t.items[i].start_s < *a) || (b && t.items[i].end_s > *b)) {
        throw InputError(item_place(t, i) + ": lies outside the segmentation domain [" +
                         (a ? detail::format_shortest(*a) : std::string("-")) + ", " +
                         (b ? detail::format_shortest(*b) : std::string("-")) + "]");
      }
    }
  }
}

// ---- Format names ----------------------------------------------------------------------

std::string to_string(SegmentationFormat format) {
  switch (format) {
  case SegmentationFormat::xwaves_lab: return "xwaves";
  case SegmentationFormat::htk_lab: return "htk";
  case SegmentationFormat::mocha_lab: return "mocha";
  case SegmentationFormat::textgrid_long: return "textgrid";
  case SegmentationFormat::textgrid_short: return "textgrid-short";
  case SegmentationFormat::mview_trans: return "trans";
  }
  return "unknown";
}

SegmentationFormat parse_segmentation_format(std::string_view name) {
  std::string n(name);
  for (char& c : n) {
    if (c >= 'A' && c <= 'Z') {
      c = static_cast<char>(c - 'A' + 'a');
    }
  }
  if (n == "xwaves" || n == "lab" || n == "esps") return SegmentationFormat::xwaves_lab;
  if (n == "htk") return SegmentationFormat::htk_lab;
  if (n == "mocha") return SegmentationFormat::mocha_lab;
  if (n == "textgrid" || n == "textgrid-long") return SegmentationFormat::textgrid_long;
  if (n == "textgrid-short") return SegmentationFormat::textgrid_short;
  if (n == "trans" || n == "mview") return SegmentationFormat::mview_trans;
  throw InputError("unknown segmentation format " + in_quotes(name) +
                   "; expected xwaves, htk, mocha, textgrid, textgrid-short or trans");
}

// ---- Dispatch ------------------------------------------------------------------------

SegmentationFormat detect_segmentation_format(std::string_view bytes,
                                              const std::filesystem::path& file) {
  return detect_from_text(detail::decode_segmentation_text(bytes, file), file);
}

Segmentation read_segmentation(const std::filesystem::path& file,
                               const SegmentationReadOptions& options) {
  return read_segmentation_bytes(read_file(file), file, options);
}

Segmentation read_segmentation_bytes(std::string_view bytes, const std::filesystem::path& file,
                                     const SegmentationReadOptions& options) {
  const bool detected = !options.format;
  const SegmentationFormat format =
      detected ? detect_segmentation_format(bytes, file) : *options.format;
  switch (format) {
  case SegmentationFormat::xwaves_lab: return read_xwaves_lab(bytes, file, options);
  case SegmentationFormat::htk_lab:
    return detail::read_column_lab(bytes, file, options, true, detected);
  case SegmentationFormat::mocha_lab:
    return detail::read_column_lab(bytes, file, options, false, detected);
  case SegmentationFormat::textgrid_long:
  case SegmentationFormat::textgrid_short: return read_textgrid(bytes, file, options);
  case SegmentationFormat::mview_trans: return read_mview_trans(bytes, file, options);
  }
  throw InputError("unknown segmentation format");
}

std::string write_segmentation_bytes(const Segmentation& segmentation, SegmentationFormat format,
                                     const SegmentationWriteOptions& options) {
  switch (format) {
  case SegmentationFormat::xwaves_lab: return write_xwaves_lab(segmentation, options);
  case SegmentationFormat::htk_lab: return write_htk_lab(segmentation, options);
  case SegmentationFormat::mocha_lab: return write_mocha_lab(segmentation, options);
  case SegmentationFormat::textgrid_long: return write_textgrid(segmentation, false);
  case SegmentationFormat::textgrid_short: return write_textgrid(segmentation, true);
  case SegmentationFormat::mview_trans:
    throw InputError("cannot write MVIEW .trans files (Artimate reads them); write .lab or .TextGrid");
  }
  throw InputError("unknown segmentation format");
}

void write_segmentation(const Segmentation& segmentation, const std::filesystem::path& file,
                        const SegmentationWriteOptions& options) {
  SegmentationFormat format = SegmentationFormat::xwaves_lab;
  if (options.format) {
    format = *options.format;
  } else {
    const std::string ext = lower_extension(file);
    if (ext == "textgrid") {
      format = SegmentationFormat::textgrid_long;
    } else if (ext == "lab") {
      format = SegmentationFormat::xwaves_lab;
    } else {
      throw InputError(file.string() + ": cannot tell the segmentation format from the "
                       "extension " + in_quotes(ext.empty() ? "" : "." + ext) +
                       "; use .lab or .TextGrid, or set SegmentationWriteOptions::format");
    }
  }
  // Serialise first: every InputError is raised before the file system is touched.
  const std::string bytes = write_segmentation_bytes(segmentation, format, options);
  write_file_atomic(file, bytes);
}

// ---- Shared helpers ------------------------------------------------------------------

namespace detail {

std::string decode_segmentation_text(std::string_view bytes, const std::filesystem::path& file) {
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  if (bytes.size() >= 2 && ((p[0] == 0xFF && p[1] == 0xFE) || (p[0] == 0xFE && p[1] == 0xFF))) {
    return decode_utf16(bytes, p[0] == 0xFF, file);
  }
  std::size_t start = 0;
  if (bytes.size() >= 3 && p[0] == 0xEF && p[1] == 0xBB && p[2] == 0xBF) {
    start = 3;
  }
  const std::string_view body = bytes.substr(start);
  if (const auto bad = find_invalid_utf8(body)) {
    const std::size_t offset = start + *bad;
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02X", static_cast<unsigned>(p[offset]));
    throw_encoding(file, line_of_offset(bytes, offset), offset,
                   std::string("invalid UTF-8 at byte ") + hex +
                       "; label files must be UTF-8, or UTF-16 with a byte-order mark");
  }
  if (const std::size_t nul = body.find('\0'); nul != std::string_view::npos) {
    const std::size_t offset = start + nul;
    throw_encoding(file, line_of_offset(bytes, offset), offset,
                   "NUL byte in text (UTF-16 without a byte-order mark is not supported)");
  }
  return std::string(body);
}

std::string format_shortest(double value) {
  if (value == 0.0) {
    value = 0.0; // no "-0"
  }
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, res.ptr);
}

std::string format_label_time(double seconds) {
  if (seconds == 0.0) {
    seconds = 0.0;
  }
  // Six decimals is the layout of ESPS/Xwaves and keeps files written by others byte for
  // byte; fall back to the shortest exact text when six decimals would lose the value.
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, seconds, std::chars_format::fixed, 6);
  if (res.ec == std::errc()) {
    double back = 0.0;
    const auto parsed = std::from_chars(buf, res.ptr, back);
    if (parsed.ec == std::errc() && back == seconds) {
      return std::string(buf, res.ptr);
    }
  }
  return format_shortest(seconds);
}

const Tier& select_tier_for_writing(const Segmentation& segmentation,
                                    const SegmentationWriteOptions& options,
                                    std::string_view format_name) {
  if (options.tier) {
    if (const Tier* t = segmentation.find_tier(*options.tier)) {
      return *t;
    }
    throw InputError("cannot write " + std::string(format_name) + ": no tier named " +
                     in_quotes(*options.tier) + "; the tiers are " + names_list(segmentation));
  }
  if (segmentation.tiers.size() == 1) {
    return segmentation.tiers.front();
  }
  if (segmentation.tiers.empty()) {
    throw InputError("cannot write " + std::string(format_name) +
                     ": the segmentation has no tiers");
  }
  throw InputError("cannot write " + std::string(format_name) + ", which holds one tier: " +
                   std::to_string(segmentation.tiers.size()) + " tiers (" +
                   names_list(segmentation) +
                   "); choose one with SegmentationWriteOptions::tier");
}

std::string single_tier_name(const std::filesystem::path& file,
                             const SegmentationReadOptions& options) {
  if (options.tier_name_from_file) {
    const std::string stem = file.stem().string();
    if (!stem.empty()) {
      return stem;
    }
  }
  return options.tier_name;
}

} // namespace detail

} // namespace artimate::ema
