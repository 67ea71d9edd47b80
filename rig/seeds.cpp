#include "rig/seeds.h"

#include "core/error.h"
#include "core/file_io.h"
#include "core/text.h"

#include <cmath>

namespace artimate::rig {

std::vector<SeedFileEntry> parse_seeds_csv(std::string_view text, const std::filesystem::path& file,
                                           const ReadSeedsOptions& options) {
  if (auto bad = find_invalid_utf8(text)) {
    throw FormatError::at_byte(file, static_cast<std::int64_t>(*bad), "invalid UTF-8");
  }
  const auto lines = split_lines(text);
  std::size_t i = 0;
  while (i < lines.size() && is_blank_or_comment(lines[i])) {
    ++i;
  }
  if (i == lines.size()) {
    throw FormatError(file, "no header row: expected columns name,x,y,z[,role]");
  }
  const char sep = detect_csv_separator(lines[i]);
  int col_name = -1, col_x = -1, col_y = -1, col_z = -1, col_role = -1;
  std::optional<LengthUnit> header_unit;
  const auto header = split(lines[i], sep);
  for (std::size_t k = 0; k < header.size(); ++k) {
    std::string h = ascii_lower(trim(header[k]));
    const int c = static_cast<int>(k);
    if (h == "name") {
      col_name = c;
      continue;
    }
    if (h == "role") {
      col_role = c;
      continue;
    }
    if (!h.empty() && (h[0] == 'x' || h[0] == 'y' || h[0] == 'z') &&
        (h.size() == 1 || h[1] == '_')) {
      if (h.size() > 2) {
        try {
          header_unit = parse_length_unit(h.substr(2));
        } catch (const InputError&) {
          throw FormatError::at_line(file, static_cast<std::int64_t>(i + 1),
                                     "column '" + h + "': unknown unit suffix (use _m, _cm, _mm)");
        }
      }
      (h[0] == 'x' ? col_x : h[0] == 'y' ? col_y : col_z) = c;
    }
  }
  if (col_name < 0 || col_x < 0 || col_y < 0 || col_z < 0) {
    throw FormatError::at_line(file, static_cast<std::int64_t>(i + 1),
                               "header must name the columns name, x, y, z (found '" +
                                   std::string(trim(lines[i])) + "')");
  }
  const double scale = metres_per(options.unit.value_or(header_unit.value_or(LengthUnit::metre)));
  std::vector<SeedFileEntry> out;
  for (++i; i < lines.size(); ++i) {
    if (is_blank_or_comment(lines[i])) {
      continue;
    }
    const auto line_no = static_cast<std::int64_t>(i + 1);
    const auto f = split(lines[i], sep);
    const int need = std::max({col_name, col_x, col_y, col_z, col_role}) + 1;
    if (static_cast<int>(f.size()) < need) {
      throw FormatError::at_line(file, line_no, std::to_string(f.size()) + " fields, expected " +
                                                    std::to_string(need));
    }
    SeedFileEntry e;
    e.seed.name = std::string(trim(f[col_name]));
    if (e.seed.name.empty()) {
      throw FormatError::at_line(file, line_no, "empty seed name");
    }
    for (const auto& other : out) {
      if (other.seed.name == e.seed.name) {
        throw FormatError::at_line(file, line_no, "seed '" + e.seed.name + "' is listed twice");
      }
    }
    const int cols[3] = {col_x, col_y, col_z};
    for (int a = 0; a < 3; ++a) {
      const double v = parse_double_or_throw(f[cols[a]], file, line_no,
                                             std::string("seed ") + e.seed.name + " " + "xyz"[a]);
      if (!std::isfinite(v)) {
        throw FormatError::at_line(file, line_no, "seed " + e.seed.name + ": coordinate is not finite");
      }
      e.seed.position[a] = v * scale;
    }
    if (col_role >= 0) {
      e.role = std::string(trim(f[col_role]));
    }
    out.push_back(std::move(e));
  }
  if (out.empty()) {
    throw FormatError(file, "no seeds after the header");
  }
  return out;
}

std::vector<SeedFileEntry> read_seeds_csv(const std::filesystem::path& file,
                                          const ReadSeedsOptions& options) {
  return parse_seeds_csv(read_file(file), file, options);
}

std::vector<mesh::Landmark> seed_landmarks(const std::vector<SeedFileEntry>& entries) {
  std::vector<mesh::Landmark> out;
  out.reserve(entries.size());
  for (const auto& e : entries) {
    out.push_back(e.seed);
  }
  return out;
}

} // namespace artimate::rig
