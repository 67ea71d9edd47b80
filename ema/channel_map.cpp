#include "ema/channel_map.h"

#include "core/error.h"
#include "core/file_io.h"
#include "core/text.h"

#include <algorithm>
#include <map>
#include <set>
#include <utility>

namespace artimate::ema {

namespace {

bool is_ascii_alnum(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
}

std::string lower(std::string_view s) { return ascii_lower(s); }

void check_utf8(std::string_view bytes, const std::filesystem::path& file) {
  if (const auto bad = find_invalid_utf8(bytes)) {
    throw FormatError::at_byte(file, static_cast<std::int64_t>(*bad),
                               "invalid UTF-8; expected a UTF-8 or ASCII text file");
  }
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) {
    out += (out.empty() ? "" : ", ") + s;
  }
  return out;
}

// Registers an entry, refusing a channel that an earlier line already named: silently
// letting the later line win would hide a mistake in the file.
void add_entry(ChannelMap& map, std::map<int, std::int64_t>& seen, ChannelMapEntry entry,
               const std::filesystem::path& file, std::int64_t shown_index) {
  const auto [it, inserted] = seen.emplace(entry.channel, entry.line);
  if (!inserted) {
    throw FormatError::at_line(file, entry.line,
                               "channel " + std::to_string(shown_index) +
                                   " is already named on line " + std::to_string(it->second));
  }
  map.entries.push_back(std::move(entry));
}

std::string name_or_throw(std::string_view text, const std::filesystem::path& file,
                          std::int64_t line) {
  std::string name = make_channel_identifier(text);
  if (name.empty()) {
    throw FormatError::at_line(file, line,
                               "channel name '" + std::string(text) +
                                   "' has no letter or digit; expected a coil name");
  }
  return name;
}

// Splits one CSV record (RFC 4180 quoting, no line breaks inside quotes).
std::vector<std::string> split_csv_line(std::string_view line, const std::filesystem::path& file,
                                        std::int64_t line_no) {
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false;
  bool was_quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        field += c;
      }
    } else if (c == '"' && trim(field).empty() && !was_quoted) {
      quoted = true;
      was_quoted = true;
      field.clear();
    } else if (c == ',') {
      fields.push_back(was_quoted ? field : std::string(trim(field)));
      field.clear();
      was_quoted = false;
    } else if (!was_quoted) {
      field += c;
    } else if (c != ' ' && c != '\t') {
      throw FormatError::at_line(file, line_no,
                                 "text after a closing quote in field " +
                                     std::to_string(fields.size() + 1) +
                                     "; expected ',' or the end of the line");
    }
  }
  if (quoted) {
    throw FormatError::at_line(file, line_no,
                               "unterminated quote in field " +
                                   std::to_string(fields.size() + 1));
  }
  fields.push_back(was_quoted ? field : std::string(trim(field)));
  return fields;
}

} // namespace

std::string make_channel_identifier(std::string_view text) {
  std::string out;
  out.reserve(text.size() + 3);
  bool pending_sep = false;
  for (const char c : text) {
    if (is_ascii_alnum(c)) {
      if (pending_sep && !out.empty()) {
        out += '_';
      }
      pending_sep = false;
      out += ascii_lower(c);
    } else {
      pending_sep = true;
    }
  }
  if (!out.empty() && out[0] >= '0' && out[0] <= '9') {
    out.insert(0, "ch_");
  }
  return out;
}

ChannelMap parse_names_file(std::string_view bytes, const std::filesystem::path& file,
                            const NamesFileOptions& options) {
  if (options.first_index < 0) {
    throw InputError("parse_names_file: first_index must be 0 or positive, got " +
                     std::to_string(options.first_index));
  }
  bytes = strip_utf8_bom(bytes); // spreadsheet exports often start with a BOM
  check_utf8(bytes, file);
  ChannelMap map;
  map.source = file;
  std::map<int, std::int64_t> seen;
  enum class Form { unknown, list, pairs } form = Form::unknown;
  std::int64_t first_entry_line = 0;
  int next_channel = 0;
  const auto lines = split_lines(bytes);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::int64_t line_no = static_cast<std::int64_t>(i) + 1;
    const std::string_view text = trim(lines[i]);
    if (text.empty() || text.front() == '#') {
      continue;
    }
    const auto fields = split_whitespace(text);
    const auto index = parse_int(fields.front());
    const bool looks_like_pair = fields.size() >= 2 && index.has_value();
    if (form == Form::unknown) {
      form = looks_like_pair ? Form::pairs : Form::list;
      first_entry_line = line_no;
    }
    ChannelMapEntry entry;
    entry.line = line_no;
    if (form == Form::pairs) {
      if (!looks_like_pair) {
        throw FormatError::at_line(file, line_no,
                                   "expected `index name` as on line " +
                                       std::to_string(first_entry_line) + ", found '" +
                                       std::string(text) + "'");
      }
      if (*index < options.first_index || *index - options.first_index > 1000000) {
        throw FormatError::at_line(file, line_no,
                                   "channel index " + std::to_string(*index) +
                                       " out of range; channels are numbered from " +
                                       std::to_string(options.first_index));
      }
      const std::string_view rest = trim(text.substr(
          static_cast<std::size_t>(fields[1].data() - text.data())));
      entry.channel = static_cast<int>(*index - options.first_index);
      entry.description = std::string(rest);
      entry.name = name_or_throw(rest, file, line_no);
      add_entry(map, seen, std::move(entry), file, *index);
    } else {
      const std::int64_t shown = next_channel + options.first_index;
      entry.channel = next_channel++;
      entry.description = std::string(text);
      entry.name = name_or_throw(text, file, line_no);
      add_entry(map, seen, std::move(entry), file, shown);
    }
  }
  if (map.entries.empty()) {
    throw FormatError(file, "no channel names found; expected one name per line or "
                            "`index name` pairs");
  }
  return map;
}

ChannelMap read_names_file(const std::filesystem::path& file, const NamesFileOptions& options) {
  return parse_names_file(read_file(file), file, options);
}

ChannelMap parse_sensor_map_csv(std::string_view bytes, const std::filesystem::path& file) {
  bytes = strip_utf8_bom(bytes); // spreadsheet exports often start with a BOM
  check_utf8(bytes, file);
  const auto lines = split_lines(bytes);
  std::size_t i = 0;
  while (i < lines.size() && trim(lines[i]).empty()) {
    ++i;
  }
  if (i == lines.size()) {
    throw FormatError(file, "empty file; expected a header row `channel,sensor_notes,"
                            "sensor_location`");
  }
  const std::int64_t header_line = static_cast<std::int64_t>(i) + 1;
  const auto header = split_csv_line(lines[i], file, header_line);
  int col_channel = -1;
  int col_location = -1;
  int col_notes = -1;
  for (std::size_t k = 0; k < header.size(); ++k) {
    const std::string h = lower(trim(header[k]));
    int* slot = h == "channel" ? &col_channel
                : h == "sensor_location" ? &col_location
                : h == "sensor_notes" ? &col_notes
                                       : nullptr;
    if (slot != nullptr) {
      if (*slot >= 0) {
        throw FormatError::at_line(file, header_line, "column '" + h + "' appears twice");
      }
      *slot = static_cast<int>(k);
    }
  }
  if (col_channel < 0 || (col_location < 0 && col_notes < 0)) {
    throw FormatError::at_line(file, header_line,
                               "header must name the columns 'channel' and "
                               "'sensor_location' or 'sensor_notes'; found '" +
                                   std::string(trim(lines[i])) + "'");
  }
  const std::size_t needed =
      static_cast<std::size_t>(std::max({col_channel, col_location, col_notes})) + 1;

  ChannelMap map;
  map.source = file;
  std::map<int, std::int64_t> seen;
  for (++i; i < lines.size(); ++i) {
    const std::int64_t line_no = static_cast<std::int64_t>(i) + 1;
    if (trim(lines[i]).empty()) {
      continue;
    }
    const auto fields = split_csv_line(lines[i], file, line_no);
    if (fields.size() < needed) {
      throw FormatError::at_line(file, line_no,
                                 "found " + std::to_string(fields.size()) +
                                     " fields; expected at least " + std::to_string(needed) +
                                     " (as in the header)");
    }
    const std::string& channel_text = fields[static_cast<std::size_t>(col_channel)];
    const auto channel = parse_int(channel_text);
    if (!channel || *channel < 1 || *channel > 1000000) {
      throw FormatError::at_line(file, line_no,
                                 "channel '" + channel_text +
                                     "' is not a channel number; expected an integer >= 1");
    }
    const std::string location =
        col_location >= 0 ? fields[static_cast<std::size_t>(col_location)] : std::string();
    const std::string notes =
        col_notes >= 0 ? fields[static_cast<std::size_t>(col_notes)] : std::string();
    // "Other" is a category, not a name; the notes then say what the coil is.
    const bool generic = make_channel_identifier(location).empty() ||
                         make_channel_identifier(location) == "other";
    std::string text = location;
    if (generic && !make_channel_identifier(notes).empty()) {
      text = notes;
    }
    if (make_channel_identifier(text).empty()) {
      continue; // nothing to name the channel with; it keeps its name
    }
    ChannelMapEntry entry;
    entry.channel = static_cast<int>(*channel - 1);
    entry.line = line_no;
    entry.description = text;
    entry.name = make_channel_identifier(text);
    add_entry(map, seen, std::move(entry), file, *channel);
  }
  if (map.entries.empty()) {
    throw FormatError(file, "no sensor rows with a location or notes found");
  }
  return map;
}

ChannelMap read_sensor_map_csv(const std::filesystem::path& file) {
  return parse_sensor_map_csv(read_file(file), file);
}

ChannelMap read_channel_map(const std::filesystem::path& file, const NamesFileOptions& options) {
  if (lower_extension(file) == "csv") {
    return read_sensor_map_csv(file);
  }
  return read_names_file(file, options);
}

Recording apply_channel_map(Recording recording, const ChannelMap& map,
                            const ApplyChannelMapOptions& options) {
  const int nc = recording.num_channels();
  std::vector<const ChannelMapEntry*> by_channel(static_cast<std::size_t>(nc), nullptr);
  const std::string src = map.source.empty() ? std::string("channel map") : map.source.string();
  for (const auto& e : map.entries) {
    if (e.channel < 0 || e.channel >= nc) {
      throw InputError(src + ":" + std::to_string(e.line) + ": channel " +
                       std::to_string(e.channel + 1) + " ('" + e.name +
                       "') is not in the recording, which has " + std::to_string(nc) +
                       " channels");
    }
    if (by_channel[static_cast<std::size_t>(e.channel)] != nullptr) {
      throw InputError(src + ":" + std::to_string(e.line) + ": channel " +
                       std::to_string(e.channel + 1) + " is named twice in the map");
    }
    by_channel[static_cast<std::size_t>(e.channel)] = &e;
  }
  if (options.require_all_channels) {
    std::vector<std::string> unnamed;
    for (int c = 0; c < nc; ++c) {
      if (by_channel[static_cast<std::size_t>(c)] == nullptr) {
        unnamed.push_back(std::to_string(c + 1) + " (" +
                          recording.channel_names()[static_cast<std::size_t>(c)] + ")");
      }
    }
    if (!unnamed.empty()) {
      throw InputError(src + ": names no channel " + join(unnamed) + " of the recording's " +
                       std::to_string(nc));
    }
  }

  std::set<std::string> taken;
  for (int c = 0; c < nc; ++c) {
    if (by_channel[static_cast<std::size_t>(c)] == nullptr) {
      taken.insert(recording.channel_names()[static_cast<std::size_t>(c)]);
    }
  }
  Recording out = std::move(recording);
  for (int c = 0; c < nc; ++c) {
    const ChannelMapEntry* e = by_channel[static_cast<std::size_t>(c)];
    if (e == nullptr) {
      continue;
    }
    std::string name = e->name;
    for (int k = 2; taken.count(name) != 0; ++k) {
      name = e->name + "_" + std::to_string(k);
    }
    taken.insert(name);
    out.set_channel_name(c, name);
  }
  out.metadata()["channel_map"] = src;
  return out;
}

void CoilRoles::validate(const Recording& recording) const {
  std::vector<std::string> unknown;
  std::vector<std::string> repeated;
  std::map<std::string, std::string> role_of;
  auto check = [&](const std::string& name, const char* role) {
    if (recording.find_channel(name) < 0) {
      unknown.push_back("'" + name + "' (" + role + ")");
    }
    const auto [it, inserted] = role_of.emplace(name, role);
    if (!inserted) {
      repeated.push_back("'" + name + "' (" + it->second + " and " + role + ")");
    }
  };
  for (const auto& n : reference) {
    check(n, "reference");
  }
  if (!jaw.empty()) {
    check(jaw, "jaw");
  }
  for (const auto& n : tongue) {
    check(n, "tongue");
  }
  for (const auto& n : other) {
    check(n, "other");
  }
  std::string problems;
  if (!unknown.empty()) {
    problems += "unknown coil" + std::string(unknown.size() > 1 ? "s " : " ") + join(unknown);
  }
  if (!repeated.empty()) {
    problems += std::string(problems.empty() ? "" : "; ") + "coil" +
                (repeated.size() > 1 ? "s " : " ") + join(repeated) +
                " listed more than once";
  }
  if (!reference.empty() && reference.size() < 3) {
    problems += std::string(problems.empty() ? "" : "; ") + "head correction needs at least " +
                "3 reference coils, got " + std::to_string(reference.size());
  }
  if (!problems.empty()) {
    throw InputError("coil roles: " + problems + " (recording channels: " +
                     join(recording.channel_names()) + ")");
  }
}

} // namespace artimate::ema
