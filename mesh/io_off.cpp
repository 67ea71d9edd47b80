// Object File Format (Geomview): optional [ST][C][N]OFF keyword, counts `V F E`, then one
// vertex per line (extra values such as colours or normals ignored) and one face per line
// `n i0 .. in-1 [colour]`. '#' starts a comment. 4OFF, nOFF and binary OFF are refused.

#include "core/error.h"
#include "core/text.h"
#include "mesh/io_formats.h"

#include <cmath>
#include <limits>
#include <string>

namespace artimate::mesh::detail {

namespace {

struct Line {
  std::vector<std::string_view> tokens;
  std::int64_t number;
};

/// True if `word` is an OFF keyword: optional ST, C, N, 4, n prefixes followed by OFF.
bool is_off_keyword(std::string_view word, bool& homogeneous, bool& dimensioned) {
  if (word.size() < 3 || word.substr(word.size() - 3) != "OFF") {
    return false;
  }
  std::string_view prefix = word.substr(0, word.size() - 3);
  if (prefix.substr(0, 2) == "ST") {
    prefix.remove_prefix(2);
  }
  for (const char c : prefix) {
    if (c == '4') {
      homogeneous = true;
    } else if (c == 'n') {
      dimensioned = true;
    } else if (c != 'C' && c != 'N') {
      return false;
    }
  }
  return true;
}

std::int64_t parse_count(std::string_view token, const std::filesystem::path& file,
                         std::int64_t line, const char* what) {
  const auto value = parse_int(token);
  if (!value || *value < 0 || *value > std::numeric_limits<int>::max()) {
    throw FormatError::at_line(file, line,
                               std::string(what) + " '" + std::string(token) +
                                   "' is not a count (a non-negative integer)");
  }
  return *value;
}

} // namespace

ParsedMesh read_off(std::string_view bytes, const std::filesystem::path& file) {
  std::vector<Line> lines;
  std::int64_t line_no = 0;
  for (std::string_view line : split_lines(bytes)) {
    ++line_no;
    if (const auto hash = line.find('#'); hash != std::string_view::npos) {
      line = line.substr(0, hash);
    }
    auto tokens = split_whitespace(line);
    if (!tokens.empty()) {
      lines.push_back({std::move(tokens), line_no});
    }
  }
  if (lines.empty()) {
    throw FormatError(file, "no OFF content (only comments and blank lines)");
  }
  std::size_t next = 0;
  std::vector<std::string_view> counts = lines[0].tokens;
  std::int64_t counts_line = lines[0].number;
  bool homogeneous = false;
  bool dimensioned = false;
  if (is_off_keyword(counts[0], homogeneous, dimensioned)) {
    if (homogeneous || dimensioned) {
      throw FormatError::at_line(file, lines[0].number,
                                 "OFF variant '" + std::string(counts[0]) +
                                     "' (4-D or n-D vertices) is not supported");
    }
    counts.erase(counts.begin());
    if (!counts.empty() && counts[0] == "BINARY") {
      throw FormatError::at_line(file, lines[0].number, "binary OFF is not supported");
    }
    next = 1;
    if (counts.empty()) {
      if (lines.size() < 2) {
        throw FormatError::at_line(file, lines[0].number,
                                   "file ends after the OFF keyword; expected 'V F E' counts");
      }
      counts = lines[1].tokens;
      counts_line = lines[1].number;
      next = 2;
    }
  } else if (!parse_int(counts[0])) {
    throw FormatError::at_line(file, lines[0].number,
                               "expected 'OFF' or the vertex count, found '" +
                                   std::string(counts[0]) + "'");
  } else {
    next = 1; // the keyword is optional in the format
  }
  if (counts.size() < 2) {
    throw FormatError::at_line(file, counts_line,
                               "expected counts 'V F E', found " + std::to_string(counts.size()) +
                                   " values");
  }
  const std::int64_t nv = parse_count(counts[0], file, counts_line, "vertex count");
  const std::int64_t nf = parse_count(counts[1], file, counts_line, "face count");

  ParsedMesh parsed;
  MeshBuilder builder;
  const std::int64_t last_line = lines.back().number;
  for (std::int64_t v = 0; v < nv; ++v, ++next) {
    if (next >= lines.size()) {
      throw FormatError::at_line(file, last_line,
                                 "file ends after " + std::to_string(v) + " of " +
                                     std::to_string(nv) + " vertices");
    }
    const Line& line = lines[next];
    if (line.tokens.size() < 3) {
      throw FormatError::at_line(file, line.number,
                                 "vertex has " + std::to_string(line.tokens.size()) +
                                     " values, expected 3 coordinates");
    }
    double xyz[3];
    for (std::size_t k = 0; k < 3; ++k) {
      const auto value = parse_double(line.tokens[k]);
      if (!value || !std::isfinite(*value)) {
        throw FormatError::at_line(file, line.number,
                                   "vertex coordinate '" + std::string(line.tokens[k]) +
                                       "' is not a finite number");
      }
      xyz[k] = *value;
    }
    builder.add_vertex(xyz[0], xyz[1], xyz[2]);
  }
  std::vector<int> polygon;
  for (std::int64_t f = 0; f < nf; ++f, ++next) {
    if (next >= lines.size()) {
      throw FormatError::at_line(file, last_line,
                                 "file ends after " + std::to_string(f) + " of " +
                                     std::to_string(nf) + " faces");
    }
    const Line& line = lines[next];
    const auto n = parse_int(line.tokens[0]);
    if (!n || *n < 3) {
      throw FormatError::at_line(file, line.number,
                                 "face starts with '" + std::string(line.tokens[0]) +
                                     "', expected its vertex count (3 or more)");
    }
    if (static_cast<std::uint64_t>(*n) >= line.tokens.size()) { // *n + 1 could overflow
      throw FormatError::at_line(file, line.number,
                                 "face declares " + std::to_string(*n) + " vertices but lists " +
                                     std::to_string(line.tokens.size() - 1));
    }
    polygon.clear();
    for (std::int64_t k = 1; k <= *n; ++k) {
      const std::string_view token = line.tokens[static_cast<std::size_t>(k)];
      const auto index = parse_int(token);
      if (!index || *index < 0 || *index >= nv) {
        throw FormatError::at_line(file, line.number,
                                   "face vertex index '" + std::string(token) + "' is not in 0.." +
                                       std::to_string(nv - 1));
      }
      polygon.push_back(static_cast<int>(*index));
    }
    if (builder.add_polygon(polygon)) {
      ++parsed.num_polygons_triangulated;
    }
  }
  parsed.mesh = builder.build();
  return parsed;
}

std::string write_off(const SurfaceMesh& mesh, const WriteMeshOptions& options) {
  std::string out = "OFF\n";
  out += std::to_string(mesh.num_vertices()) + " " + std::to_string(mesh.num_faces()) + " 0\n";
  for (Eigen::Index v = 0; v < mesh.num_vertices(); ++v) {
    for (int k = 0; k < 3; ++k) {
      if (k > 0) {
        out += ' ';
      }
      append_number(out, mesh.vertices(v, k), options.significant_digits);
    }
    out += '\n';
  }
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    out += "3 " + std::to_string(mesh.faces(f, 0)) + " " + std::to_string(mesh.faces(f, 1)) + " " +
           std::to_string(mesh.faces(f, 2)) + "\n";
  }
  return out;
}

} // namespace artimate::mesh::detail
