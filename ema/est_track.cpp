// Edinburgh Speech Tools track files (mngu0, MOCHA-TIMIT), ASCII or binary float32.
//
// Decisions worth knowing:
// - Header keys follow EST's own reader: `key value` lines until a line `EST_Header_End`;
//   DataType defaults to ascii (EST treats anything but "binary" as ascii, we refuse other
//   words); binary without ByteOrder is read as 01 (little-endian) and says so in metadata.
// - Break flags are present when BreaksPresent is true/1 (EST writes "true" always); a
//   frame with flag 0 is a break: its samples are kept as stored but marked invalid.
//   "BreaksPresent false" (or no such key) means no flag column. EST's own reader reads
//   flags whenever the key exists, whatever its value; no EST-written file says "false".
// - Rate: EqualSpace 1 takes the first step (snapped to a round rate within float32
//   precision); otherwise rows map to frames by the median step, gaps become invalid
//   frames and the rate is the least-squares fit (track_layout.h). Origin: the first time.
// - NumAuxChannels: ASCII aux fields are skipped; binary tracks carry none (as in EST).
// - Channels group into coils by suffix (track_layout.h); a channel that fits no coil
//   pattern is a FormatError naming it, because a lone scalar is not a coil position and
//   silently dropping data would hide it. "****" and unnamed channels are dropped.
// - Carstens channels as m2ci-msp's artk writes them (`Ch1_X, Ch1_Y, Ch1_Z, Ch1_phi,
//   Ch1_theta, Ch1_RMS, Ch1_Extra`): phi/theta are degrees, converted to unit vectors as the
//   AG50x readers do (ema/orientation.h); Extra is kept as the recording's extra field.
// - Binary byte order: the header's ByteOrder is checked against the data. When its time
//   column is not a finite, increasing series (or break flags not 0/1) but the other order's
//   is, the other order is used and metadata "est.byteorder_corrected" says so: converters
//   have written big-endian data under "ByteOrder 01" (and the reverse).
// - Units: a `LengthUnit` header key (written by Artimate) wins. Without it, 2-D tracks
//   with plain `_x/_y` names are MOCHA-TIMIT, whose values are hundredths of a millimetre
//   (Qin & Carreira-Perpinan's MOCHAtools divide them by 100 to get mm); everything else
//   (mngu0 `_px/_py/_pz`, 3-D `_x/_y/_z`) is millimetres.

#include "core/error.h"
#include "core/text.h"
#include "core/units.h"
#include "ema/formats.h"
#include "ema/orientation.h"
#include "ema/track_layout.h"

#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

namespace artimate::ema {

namespace {

const float kNaNf = std::numeric_limits<float>::quiet_NaN();

struct HeaderEntry {
  std::string value;
  std::int64_t line = 0;
};

struct EstHeader {
  std::map<std::string, HeaderEntry> keys;
  std::size_t data_start = 0;   // byte offset just after the EST_Header_End line
  std::int64_t end_line = 0;    // line number of EST_Header_End
};

bool is_text_line(std::string_view line) {
  for (char c : line) {
    const auto u = static_cast<unsigned char>(c);
    if ((u < 0x20 && c != '\t' && c != '\r') || u == 0x7f) {
      return false;
    }
  }
  return !find_invalid_utf8(line).has_value();
}

EstHeader parse_header(std::string_view bytes, const std::filesystem::path& file) {
  EstHeader header;
  std::size_t pos = 0;
  std::int64_t line_no = 0;
  auto next_line = [&]() {
    const std::size_t nl = bytes.find('\n', pos);
    const std::size_t end = nl == std::string_view::npos ? bytes.size() : nl;
    std::string_view line = bytes.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') {
      line.remove_suffix(1);
    }
    pos = nl == std::string_view::npos ? bytes.size() : nl + 1;
    ++line_no;
    return line;
  };

  const std::string_view first = next_line();
  const auto magic = split_whitespace(first);
  if (magic.empty() || magic[0] != "EST_File") {
    throw FormatError::at_line(file, 1,
                               "expected 'EST_File Track' at the start, found '" +
                                   excerpt(first) + "'");
  }
  if (magic.size() != 2 || magic[1] != "Track") {
    throw FormatError::at_line(file, 1,
                               "EST file type '" + excerpt(trim(first.substr(8))) +
                                   "' is not a track; expected 'EST_File Track'");
  }
  for (;;) {
    if (pos >= bytes.size()) {
      throw FormatError::at_line(file, line_no,
                                 "the header ends without an EST_Header_End line");
    }
    const std::string_view raw = next_line();
    if (!is_text_line(raw)) {
      throw FormatError::at_line(file, line_no,
                                 "expected a header line 'key value' or EST_Header_End, "
                                 "found binary data: the header is missing EST_Header_End");
    }
    const std::string_view line = trim(raw);
    if (line.empty() || line[0] == ';') {
      continue; // blank lines and comments (EST's CommentChar is ';')
    }
    const auto tokens = split_whitespace(line);
    const std::string key(tokens[0]);
    if (key == "EST_Header_End") {
      if (tokens.size() != 1) {
        throw FormatError::at_line(file, line_no,
                                   "EST_Header_End must stand alone on its line, found '" +
                                       excerpt(line) + "'");
      }
      header.data_start = pos;
      header.end_line = line_no;
      return header;
    }
    const std::string value(trim(line.substr(tokens[0].size())));
    const auto [it, inserted] = header.keys.emplace(key, HeaderEntry{value, line_no});
    if (!inserted) {
      throw FormatError::at_line(file, line_no,
                                 "duplicate header key '" + key + "' (first given at line " +
                                     std::to_string(it->second.line) + ")");
    }
  }
}

std::int64_t header_int(const EstHeader& header, const std::string& key,
                        const std::filesystem::path& file, std::int64_t min_value,
                        std::optional<std::int64_t> fallback) {
  const auto it = header.keys.find(key);
  if (it == header.keys.end()) {
    if (fallback) {
      return *fallback;
    }
    throw FormatError::at_line(file, header.end_line,
                               "the header has no " + key + " line; expected '" + key +
                                   " <count>' before EST_Header_End");
  }
  const auto v = parse_int(it->second.value);
  if (!v || *v < min_value || *v > std::numeric_limits<std::int32_t>::max()) {
    throw FormatError::at_line(file, it->second.line,
                               key + ": expected an integer >= " + std::to_string(min_value) +
                                   ", found '" + excerpt(it->second.value) + "'");
  }
  return *v;
}

bool header_bool(const EstHeader& header, const std::string& key,
                 const std::filesystem::path& file, bool fallback) {
  const auto it = header.keys.find(key);
  if (it == header.keys.end()) {
    return fallback;
  }
  const std::string v = ascii_lower(it->second.value);
  if (v == "1" || v == "true") {
    return true;
  }
  if (v == "0" || v == "false") {
    return false;
  }
  throw FormatError::at_line(file, it->second.line,
                             key + ": expected true, false, 1 or 0, found '" +
                                 excerpt(it->second.value) + "'");
}

// Whole-field float32 parse (EST data are float32, so parsing straight to float keeps ASCII
// values identical to what was printed from a float).
std::optional<float> parse_f32(std::string_view field) {
  field = trim(field);
  if (field.empty()) {
    return std::nullopt;
  }
  const char* first = field.data();
  const char* last = field.data() + field.size();
  if (*first == '+') {
    ++first;
  }
  float v = 0.0f;
  auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec == std::errc::result_out_of_range) {
    const std::string copy(first, last);
    char* end = nullptr;
    v = std::strtof(copy.c_str(), &end);
    if (end != copy.c_str() + copy.size()) {
      return std::nullopt;
    }
    return v;
  }
  if (ec != std::errc() || ptr != last) {
    return std::nullopt;
  }
  return v;
}

/// Whether binary frames read in this byte order look like an EST track: finite times, each
/// after the previous and below 10^7 s, break flags 0 or 1.
bool plausible_frames(const char* p, std::size_t frames, std::size_t frame_bytes, bool breaks,
                      bool little_endian) {
  double previous = -std::numeric_limits<double>::infinity();
  for (std::size_t f = 0; f < frames; ++f, p += frame_bytes) {
    const double t = double(load_f32(p, little_endian));
    if (!std::isfinite(t) || !(t > previous) || std::abs(t) > 1e7) {
      return false;
    }
    previous = t;
    if (breaks) {
      const float flag = load_f32(p + 4, little_endian);
      if (flag != 0.0f && flag != 1.0f) {
        return false;
      }
    }
  }
  return true;
}

struct UnitChoice {
  double divisor = 1000.0; // file value / divisor = metres
  std::string name = "mm";
};

UnitChoice choose_unit(const EstHeader& header, const CoilLayout& layout,
                       const std::filesystem::path& file) {
  const auto it = header.keys.find("LengthUnit");
  if (it != header.keys.end()) {
    try {
      const LengthUnit unit = parse_length_unit(it->second.value);
      // Exact divisors: dividing by 1000 is correctly rounded, multiplying by 0.001 is not.
      const double divisor = unit == LengthUnit::millimetre   ? 1000.0
                             : unit == LengthUnit::centimetre ? 100.0
                                                              : 1.0;
      return {divisor, to_string(unit)};
    } catch (const InputError&) {
      throw FormatError::at_line(file, it->second.line,
                                 "LengthUnit: expected mm, cm or m, found '" +
                                     excerpt(it->second.value) + "'");
    }
  }
  if (layout.dimensions == 2 && layout.axes[0] && layout.axes[1] && !layout.has_p_suffix) {
    return {1e5, "0.01mm"};
  }
  return {1000.0, "mm"};
}

} // namespace

Recording read_est(std::string_view bytes, const std::filesystem::path& file) {
  if (bytes.empty()) {
    throw FormatError::at_byte(file, 0, "empty file; expected 'EST_File Track'");
  }
  const EstHeader header = parse_header(bytes, file);

  // DataType and ByteOrder.
  bool binary = false;
  std::string datatype = "ascii";
  if (const auto it = header.keys.find("DataType"); it != header.keys.end()) {
    datatype = ascii_lower(it->second.value);
    if (datatype != "ascii" && datatype != "binary") {
      throw FormatError::at_line(file, it->second.line,
                                 "DataType: expected ascii or binary, found '" +
                                     excerpt(it->second.value) + "'");
    }
    binary = datatype == "binary";
  }
  bool little_endian = true;
  bool byteorder_corrected = false;
  std::string byteorder;
  bool byteorder_assumed = false;
  if (const auto it = header.keys.find("ByteOrder"); it != header.keys.end()) {
    byteorder = it->second.value;
    if (byteorder != "01" && byteorder != "10") {
      throw FormatError::at_line(file, it->second.line,
                                 "ByteOrder: expected 01 (little-endian) or 10 (big-endian), "
                                 "found '" + excerpt(byteorder) + "'");
    }
    little_endian = byteorder == "01";
  } else if (binary) {
    byteorder = "01";
    byteorder_assumed = true;
  }

  const std::int64_t num_frames = header_int(header, "NumFrames", file, 0, std::nullopt);
  const std::int64_t num_channels = header_int(header, "NumChannels", file, 1, std::nullopt);
  const std::int64_t num_aux = header_int(header, "NumAuxChannels", file, 0, 0);
  const bool equal_space = header_bool(header, "EqualSpace", file, false);
  const bool breaks = header_bool(header, "BreaksPresent", file, false);

  const std::size_t C = static_cast<std::size_t>(num_channels);
  const std::size_t N = static_cast<std::size_t>(num_frames);
  const std::size_t lead = breaks ? 2 : 1;
  const std::size_t available = bytes.size() - header.data_start;
  if (N < 2) {
    throw FormatError::at_line(file, header.keys.at("NumFrames").line,
                               "NumFrames " + std::to_string(N) +
                                   ": at least 2 frames are needed to derive the sample rate "
                                   "from the time column");
  }
  // Size checks before anything is allocated from the header's counts.
  const std::size_t frame_bytes = 4 * (lead + C);
  if (binary && available / frame_bytes < N) {
    const std::size_t complete = available / frame_bytes;
    throw FormatError::at_byte(
        file, static_cast<std::int64_t>(header.data_start + complete * frame_bytes),
        "truncated data: frame " + std::to_string(complete) + " of NumFrames " +
            std::to_string(N) + " needs " + std::to_string(frame_bytes) + " bytes (" +
            std::to_string(lead + C) + " float32), only " +
            std::to_string(available - complete * frame_bytes) + " remain");
  }
  if (!binary && available / N < lead + C + static_cast<std::size_t>(num_aux)) {
    throw FormatError::at_line(file, header.end_line + 1,
                               "the data (" + std::to_string(available) +
                                   " bytes) is too short for NumFrames " + std::to_string(N) +
                                   " lines of " +
                                   std::to_string(lead + C + std::size_t(num_aux)) +
                                   " fields; NumFrames or NumChannels does not match the data");
  }

  // Channel names; unnamed and "****" channels are dropped.
  std::vector<std::string> names(static_cast<std::size_t>(num_channels));
  std::vector<std::int64_t> name_line(static_cast<std::size_t>(num_channels), header.end_line);
  std::map<std::string, std::string> extra_keys;
  for (const auto& [key, entry] : header.keys) {
    if (key.rfind("Channel_", 0) == 0) {
      const auto index = parse_int(std::string_view(key).substr(8));
      if (!index || *index < 0 || *index >= num_channels) {
        throw FormatError::at_line(file, entry.line,
                                   "'" + key + "' does not name a channel in [0, " +
                                       std::to_string(num_channels) +
                                       ") (NumChannels " + std::to_string(num_channels) + ")");
      }
      const auto i = static_cast<std::size_t>(*index);
      names[i] = entry.value == "****" ? std::string() : entry.value;
      name_line[i] = entry.line;
    } else if (key != "DataType" && key != "ByteOrder" && key != "NumFrames" &&
               key != "NumChannels" && key != "NumAuxChannels" && key != "EqualSpace" &&
               key != "BreaksPresent" && key != "LengthUnit") {
      extra_keys["est.header." + key] = entry.value;
    }
  }
  const CoilLayout layout = group_coil_columns(
      names,
      [&](int column, const std::string& msg) {
        if (column < 0) {
          throw FormatError::at_line(file, header.end_line, "channels: " + msg);
        }
        throw FormatError::at_line(file, name_line[static_cast<std::size_t>(column)],
                                   "Channel_" + std::to_string(column) + ": " + msg);
      },
      /*allow_carstens=*/true);
  const UnitChoice unit = choose_unit(header, layout, file);

  // Frames: time, optional break flag, then the channel values.
  std::vector<double> times;
  std::vector<double> resolution;
  std::vector<bool> is_break;
  std::vector<float> values;
  std::vector<std::int64_t> row_line; // ASCII: line of each frame, for messages

  if (binary) {
    // EST binary tracks have no aux data (EST's own reader skips them for binary).
    if (available != N * frame_bytes) {
      throw FormatError::at_byte(
          file, static_cast<std::int64_t>(header.data_start + N * frame_bytes),
          std::to_string(available - N * frame_bytes) + " bytes after the last of NumFrames " +
              std::to_string(N) + " frames of " + std::to_string(frame_bytes) +
              " bytes; NumFrames or NumChannels does not match the data");
    }
    times.resize(N);
    resolution.resize(N);
    is_break.resize(N);
    values.resize(N * C);
    const char* p = bytes.data() + header.data_start;
    if (!plausible_frames(p, N, frame_bytes, breaks, little_endian) &&
        plausible_frames(p, N, frame_bytes, breaks, !little_endian)) {
      little_endian = !little_endian;
      byteorder_corrected = true;
    }
    for (std::size_t f = 0; f < N; ++f) {
      times[f] = double(load_f32(p, little_endian));
      resolution[f] = float32_resolution(times[f]);
      p += 4;
      if (breaks) {
        is_break[f] = load_f32(p, little_endian) == 0.0f;
        p += 4;
      }
      for (std::size_t c = 0; c < C; ++c, p += 4) {
        values[f * C + c] = load_f32(p, little_endian);
      }
    }
  } else {
    const std::string_view text = bytes.substr(header.data_start);
    const auto lines = split_lines(text);
    std::vector<std::pair<std::int64_t, std::string_view>> rows;
    for (std::size_t i = 0; i < lines.size(); ++i) {
      if (!trim(lines[i]).empty()) {
        const auto line_no = header.end_line + 1 + static_cast<std::int64_t>(i);
        if (rows.size() == N) {
          throw FormatError::at_line(file, line_no,
                                     "more frame lines than NumFrames " + std::to_string(N));
        }
        rows.emplace_back(line_no, lines[i]);
      }
    }
    if (rows.size() < N) {
      throw FormatError::at_line(
          file, header.end_line + static_cast<std::int64_t>(lines.size()),
          "NumFrames says " + std::to_string(N) + " but the data has only " +
              std::to_string(rows.size()) + " frame lines");
    }
    const std::size_t expected = lead + C + static_cast<std::size_t>(num_aux);
    times.resize(N);
    is_break.resize(N);
    values.resize(N * C);
    row_line.resize(N);
    std::vector<std::string_view> time_fields(N);
    for (std::size_t f = 0; f < N; ++f) {
      const auto [line_no, line] = rows[f];
      row_line[f] = line_no;
      const auto fields = split_whitespace(line);
      if (fields.size() != expected) {
        throw FormatError::at_line(
            file, line_no,
            "frame line has " + std::to_string(fields.size()) + " fields, expected " +
                std::to_string(expected) + " (time" + (breaks ? ", break flag" : "") + ", " +
                std::to_string(C) + " channel values" +
                (num_aux > 0 ? ", " + std::to_string(num_aux) + " aux values" : "") + ")");
      }
      const auto t = parse_f32(fields[0]);
      if (!t) {
        throw FormatError::at_line(file, line_no,
                                   "time: expected a number, found '" + excerpt(fields[0]) + "'");
      }
      times[f] = double(*t);
      time_fields[f] = fields[0];
      if (breaks) {
        const auto flag = parse_f32(fields[1]);
        if (!flag) {
          throw FormatError::at_line(file, line_no,
                                     "break flag: expected a number (1 value, 0 break), "
                                     "found '" + excerpt(fields[1]) + "'");
        }
        is_break[f] = *flag == 0.0f;
      }
      for (std::size_t c = 0; c < C; ++c) {
        const auto v = parse_f32(fields[lead + c]);
        if (!v) {
          throw FormatError::at_line(file, line_no,
                                     "Channel_" + std::to_string(c) +
                                         (names[c].empty() ? "" : " '" + names[c] + "'") +
                                         ": expected a number, found '" +
                                         excerpt(fields[lead + c]) + "'");
        }
        values[f * C + c] = *v;
      }
    }
    const double text_res = fixed_decimal_resolution(time_fields);
    resolution.resize(N);
    for (std::size_t f = 0; f < N; ++f) {
      resolution[f] = text_res + float32_resolution(times[f]);
    }
  }

  TimeGridOptions grid_options;
  grid_options.first_step_only = equal_space;
  grid_options.fill_gaps = !equal_space;
  const TimeGrid grid =
      fit_time_grid(times, resolution, grid_options, [&](std::size_t row, const std::string& m) {
        if (binary) {
          throw FormatError::at_byte(
              file, static_cast<std::int64_t>(header.data_start + row * frame_bytes),
              "frame " + std::to_string(row) + ": " + m);
        }
        throw FormatError::at_line(file, row_line.empty() ? header.end_line : row_line[row], m);
      });

  std::vector<std::string> coil_names;
  for (const auto& coil : layout.coils) {
    coil_names.push_back(coil.name);
  }
  Recording rec(coil_names, grid.num_frames, grid.sample_rate_hz);
  rec.set_time_origin_s(grid.time_origin_s);
  if (layout.has_orientation) {
    rec.enable_orientation();
  }
  if (layout.has_rms) {
    rec.set_quality_kind(QualityKind::rms);
  }
  if (layout.has_extra) {
    rec.enable_extra();
  }
  std::int64_t break_frames = 0;
  for (std::size_t r = 0; r < N; ++r) {
    const std::int64_t f = grid.frame_of_row[r];
    break_frames += is_break[r] ? 1 : 0;
    for (std::size_t k = 0; k < layout.coils.size(); ++k) {
      const CoilColumns& coil = layout.coils[k];
      const int c = static_cast<int>(k);
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      bool finite = true;
      for (int a = 0; a < 3; ++a) {
        const int col = coil.position[static_cast<std::size_t>(a)];
        if (col >= 0) {
          const float v = values[r * C + static_cast<std::size_t>(col)];
          finite = finite && std::isfinite(v);
          p[a] = double(v) / unit.divisor;
        }
      }
      rec.position(f, c) = p;
      rec.set_valid(f, c, finite && !is_break[r]);
      if (layout.has_orientation) {
        Eigen::Vector3d o = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
        if (coil.orientation[0] >= 0) {
          for (int a = 0; a < 3; ++a) {
            o[a] = double(values[r * C + static_cast<std::size_t>(coil.orientation[a])]);
          }
        } else if (coil.angles[0] >= 0) {
          o = angles_to_unit_vector(double(values[r * C + static_cast<std::size_t>(coil.angles[0])]),
                                    double(values[r * C + static_cast<std::size_t>(coil.angles[1])]));
        }
        rec.orientation(f, c) = o;
      }
      if (layout.has_rms) {
        rec.quality(f, c) = coil.rms >= 0 ? values[r * C + static_cast<std::size_t>(coil.rms)]
                                          : kNaNf;
      }
      if (layout.has_extra) {
        rec.extra(f, c) = coil.extra >= 0 ? values[r * C + static_cast<std::size_t>(coil.extra)]
                                          : kNaNf;
      }
    }
  }

  auto& meta = rec.metadata();
  meta = extra_keys;
  meta["format"] = "est";
  meta["est.datatype"] = datatype;
  if (!byteorder.empty()) {
    meta["est.byteorder"] = byteorder;
  }
  if (byteorder_assumed) {
    meta["est.byteorder_assumed"] = "true";
  }
  if (byteorder_corrected) {
    meta["est.byteorder_corrected"] = "true";
    meta["est.byteorder_used"] = little_endian ? "01" : "10";
  }
  if (layout.has_angles) {
    meta["layout"] = "angles";
  }
  meta["est.equalspace"] = equal_space ? "1" : "0";
  meta["est.breaks"] = std::to_string(break_frames);
  meta["source_unit"] = unit.name;
  meta["dimensions"] = std::to_string(layout.dimensions);
  if (grid.inserted_frames > 0) {
    meta["inserted_frames"] = std::to_string(grid.inserted_frames);
  }
  return rec;
}

std::string write_est(const Recording& recording, const EstWriteOptions& options) {
  check_column_writable(recording, "write_est", "");
  const bool orient = recording.has_orientation();
  const bool rms = recording.quality_kind() == QualityKind::rms;
  const int per_coil = 3 + (orient ? 3 : 0) + (rms ? 1 : 0);
  const int C = recording.num_channels();

  std::string out = "EST_File Track\n";
  out += options.binary ? "DataType binary\n" : "DataType ascii\n";
  if (options.binary) {
    out += options.little_endian ? "ByteOrder 01\n" : "ByteOrder 10\n";
  }
  out += "NumFrames " + std::to_string(recording.num_frames()) + "\n";
  out += "NumChannels " + std::to_string(C * per_coil) + "\n";
  out += "NumAuxChannels 0\n";
  out += "EqualSpace 1\n";
  out += "BreaksPresent true\n";
  out += "CommentChar ;\n";
  out += "LengthUnit mm\n\n";
  int index = 0;
  auto channel = [&](const std::string& name) {
    out += "Channel_" + std::to_string(index++) + " " + name + "\n";
  };
  for (const auto& name : recording.channel_names()) {
    channel(name + "_x");
    channel(name + "_y");
    channel(name + "_z");
    if (orient) {
      channel(name + "_ox");
      channel(name + "_oy");
      channel(name + "_oz");
    }
    if (rms) {
      channel(name + "_rms");
    }
  }
  out += "EST_Header_End\n";

  std::vector<float> frame;
  for (std::int64_t f = 0; f < recording.num_frames(); ++f) {
    bool any_valid = false;
    for (int c = 0; c < C; ++c) {
      any_valid = any_valid || recording.is_valid(f, c);
    }
    frame.clear();
    frame.push_back(static_cast<float>(recording.time_s(f)));
    frame.push_back(any_valid ? 1.0f : 0.0f);
    for (int c = 0; c < C; ++c) {
      // In a frame flagged valid, an invalid sample must read back as invalid: NaN. A break
      // frame invalidates all its samples, so it can keep the stored values.
      const bool keep = recording.is_valid(f, c) || !any_valid;
      const Eigen::Vector3d& p = recording.position(f, c);
      for (int a = 0; a < 3; ++a) {
        frame.push_back(keep ? static_cast<float>(p[a] * 1000.0) : kNaNf);
      }
      if (orient) {
        const Eigen::Vector3d& o = recording.orientation(f, c);
        for (int a = 0; a < 3; ++a) {
          frame.push_back(static_cast<float>(o[a]));
        }
      }
      if (rms) {
        frame.push_back(recording.quality(f, c));
      }
    }
    if (options.binary) {
      for (float v : frame) {
        store_f32(out, v, options.little_endian);
      }
    } else {
      for (std::size_t i = 0; i < frame.size(); ++i) {
        if (i > 0) {
          out += ' ';
        }
        out += i == 1 ? (any_valid ? "1" : "0") : format_float(frame[i]);
      }
      out += '\n';
    }
  }
  return out;
}

} // namespace artimate::ema
