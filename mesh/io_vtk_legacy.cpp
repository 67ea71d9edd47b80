// Legacy VTK PolyData (.vtk), ASCII and BINARY (big-endian), file versions 1.0–5.1: the
// header (4 lines), POINTS, and the cell sections VERTICES, LINES, POLYGONS and
// TRIANGLE_STRIPS in either layout (before 5.0: "n size" then per cell a count and ids;
// 5.x: OFFSETS and CONNECTIVITY arrays). Attribute sections (POINT_DATA, CELL_DATA, FIELD)
// end the geometry and are not read. Written by VTK's own writer in io_vtk.cpp; read here
// because VTK 9.1's reader crashes on malformed input.

#include "core/error.h"
#include "core/text.h"
#include "mesh/io_formats.h"

#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <utility>

namespace artimate::mesh::detail {

namespace {

struct DataType {
  std::size_t size;
  bool is_float;
  bool is_signed;
};

std::optional<DataType> parse_data_type(std::string_view name) {
  static const std::pair<std::string_view, DataType> types[] = {
      {"unsigned_char", {1, false, false}},
      {"char", {1, false, true}},
      {"unsigned_short", {2, false, false}},
      {"short", {2, false, true}},
      {"unsigned_int", {4, false, false}},
      {"int", {4, false, true}},
      {"unsigned_long", {8, false, false}},
      {"long", {8, false, true}},
      {"vtktypeuint32", {4, false, false}},
      {"vtktypeint32", {4, false, true}},
      {"vtktypeuint64", {8, false, false}},
      {"vtktypeint64", {8, false, true}},
      {"vtkidtype", {8, false, true}},
      {"float", {4, true, true}},
      {"double", {8, true, true}}};
  std::string lower(name);
  for (char& c : lower) {
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  for (const auto& [text, type] : types) {
    if (lower == text) {
      return type;
    }
  }
  return std::nullopt;
}

std::string upper(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  }
  return out;
}

constexpr double kMaxExactInteger = 9007199254740992.0; // 2^53

/// Sequential access to the file: lines for keywords, tokens for ASCII values, raw bytes
/// for BINARY values; it knows the current line and byte offset for messages.
class Cursor {
public:
  Cursor(std::string_view bytes, const std::filesystem::path& file) : s_(bytes), file_(file) {}

  bool at_end() const { return pos_ >= s_.size(); }
  /// Number of the line read_line() returned last (1-based).
  std::int64_t last_line() const { return last_line_; }
  std::size_t offset() const { return pos_; }
  std::size_t remaining() const { return s_.size() - pos_; }

  /// The rest of the current line, trimmed; moves to the start of the next line.
  std::string_view read_line() {
    const std::size_t eol = std::min(s_.find('\n', pos_), s_.size());
    const std::string_view line = trim(s_.substr(pos_, eol - pos_));
    last_line_ = line_;
    if (eol < s_.size()) {
      pos_ = eol + 1;
      ++line_;
    } else {
      pos_ = eol;
    }
    return line;
  }

  /// Next white-space-separated token, possibly on a later line.
  std::string_view token(const char* what) {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) {
      if (s_[pos_] == '\n') {
        ++line_;
      }
      ++pos_;
    }
    if (pos_ >= s_.size()) {
      throw FormatError::at_line(file_, line_, std::string("file ends while reading ") + what);
    }
    const std::size_t start = pos_;
    while (pos_ < s_.size() && !std::isspace(static_cast<unsigned char>(s_[pos_]))) {
      ++pos_;
    }
    return s_.substr(start, pos_ - start);
  }

  double ascii_value(const DataType& type, const char* what) {
    const std::string_view t = token(what);
    const auto v = parse_double(t);
    if (!v || !std::isfinite(*v) || (!type.is_float && *v != std::floor(*v))) {
      throw FormatError::at_line(file_, line_,
                                 std::string(what) + " '" + std::string(t) + "' is not " +
                                     (type.is_float ? "a finite number" : "an integer"));
    }
    // Integers are carried as doubles and later as int64: beyond 2^53 neither is exact, and
    // converting a larger double to int64 is undefined.
    if (!type.is_float && std::abs(*v) > kMaxExactInteger) {
      throw FormatError::at_line(file_, line_,
                                 std::string(what) + " '" + std::string(t) + "' is out of range");
    }
    return *v;
  }

  double binary_value(const DataType& type, const char* what) {
    if (pos_ + type.size > s_.size()) {
      throw FormatError::at_byte(file_, static_cast<std::int64_t>(pos_),
                                 std::string("file ends while reading ") + what);
    }
    unsigned char b[8];
    std::memcpy(b, s_.data() + pos_, type.size);
    if (host_is_little_endian()) { // legacy VTK binary is big-endian
      for (std::size_t i = 0; i < type.size / 2; ++i) {
        std::swap(b[i], b[type.size - 1 - i]);
      }
    }
    pos_ += type.size;
    if (type.is_float) {
      if (type.size == 4) {
        float f;
        std::memcpy(&f, b, 4);
        return f;
      }
      double d;
      std::memcpy(&d, b, 8);
      return d;
    }
    std::uint64_t u = 0;
    std::memcpy(&u, b, type.size); // low bytes on a little-endian host after the swap
    if (!host_is_little_endian()) {
      u >>= 8 * (8 - type.size);
    }
    if (type.is_signed && type.size < 8 && (u >> (8 * type.size - 1)) != 0) {
      u |= ~std::uint64_t{0} << (8 * type.size); // sign-extend
    }
    const double v = type.is_signed ? static_cast<double>(static_cast<std::int64_t>(u))
                                    : static_cast<double>(u);
    if (std::abs(v) > kMaxExactInteger) {
      throw FormatError::at_byte(file_, static_cast<std::int64_t>(pos_ - type.size),
                                 std::string(what) + " " + std::to_string(v) + " is out of range");
    }
    return v;
  }

  /// After a binary block VTK writes a newline before the next keyword.
  void skip_newline() {
    if (pos_ < s_.size() && s_[pos_] == '\r') {
      ++pos_;
    }
    if (pos_ < s_.size() && s_[pos_] == '\n') {
      ++pos_;
    }
  }

private:
  std::string_view s_;
  const std::filesystem::path& file_;
  std::size_t pos_ = 0;
  std::int64_t line_ = 1; // line holding pos_
  std::int64_t last_line_ = 0;
};

struct Cells {
  std::vector<std::int64_t> offsets; // #cells + 1
  std::vector<std::int64_t> ids;
  std::int64_t line = 0;
};

} // namespace

ParsedMesh read_vtk_legacy(std::string_view bytes, const std::filesystem::path& file) {
  Cursor in(bytes, file);
  const std::string_view version_line = in.read_line();
  if (version_line.substr(0, 14) != "# vtk DataFile") {
    throw FormatError::at_line(file, 1, "expected '# vtk DataFile Version ...' (legacy VTK)");
  }
  const std::vector<std::string_view> words = split_whitespace(version_line);
  const auto major = words.size() >= 5 ? parse_int(words[4].substr(0, words[4].find('.')))
                                       : std::optional<std::int64_t>{};
  if (!major) {
    throw FormatError::at_line(file, 1,
                               "expected '# vtk DataFile Version <major>.<minor>', found '" +
                                   std::string(version_line) + "'");
  }
  in.read_line(); // title
  const std::string encoding = upper(in.read_line());
  if (encoding != "ASCII" && encoding != "BINARY") {
    throw FormatError::at_line(file, 3, "expected ASCII or BINARY, found '" + encoding + "'");
  }
  const bool binary = encoding == "BINARY";
  const std::string_view dataset_line = in.read_line();
  const std::vector<std::string_view> dataset = split_whitespace(dataset_line);
  if (dataset.size() != 2 || upper(dataset[0]) != "DATASET" || upper(dataset[1]) != "POLYDATA") {
    throw FormatError::at_line(
        file, 4, "expected 'DATASET POLYDATA', found '" + std::string(dataset_line) + "'");
  }

  auto value = [&](const DataType& type, const char* what) {
    return binary ? in.binary_value(type, what) : in.ascii_value(type, what);
  };
  auto count = [&](std::string_view token, const char* what) {
    const auto n = parse_int(token);
    if (!n || *n < 0) {
      throw FormatError::at_line(
          file, in.last_line(), std::string(what) + " '" + std::string(token) + "' is not a count");
    }
    // Every value takes at least one byte (binary) or two (ASCII, with its separator).
    if (static_cast<std::uint64_t>(*n) > in.remaining()) {
      throw FormatError::at_line(file, in.last_line(),
                                 std::string(what) + " " + std::to_string(*n) +
                                     " is more than the file can hold");
    }
    return *n;
  };
  const DataType index_type = {8, false, true}; // for the pre-5.0 layout, "int" in files
  const DataType int32 = {4, false, true};

  ParsedMesh parsed;
  parsed.encoding = binary ? MeshEncoding::binary : MeshEncoding::ascii;
  MeshBuilder builder;
  bool have_points = false;
  Cells polys;
  Cells strips;
  std::int64_t ignored_cells = 0;
  while (!in.at_end()) {
    const std::string_view line = in.read_line();
    if (line.empty()) {
      continue;
    }
    const std::vector<std::string_view> tok = split_whitespace(line);
    const std::string kw = upper(tok[0]);
    if (kw == "POINTS") {
      if (tok.size() != 3 || have_points) {
        throw FormatError::at_line(file, in.last_line(),
                                   have_points ? "second POINTS section"
                                               : "expected 'POINTS <count> <type>'");
      }
      const std::int64_t n = count(tok[1], "point count");
      const auto type = parse_data_type(tok[2]);
      if (!type) {
        throw FormatError::at_line(file, in.last_line(),
                                   "unknown data type '" + std::string(tok[2]) + "'");
      }
      for (std::int64_t i = 0; i < n; ++i) {
        double xyz[3];
        for (double& c : xyz) {
          c = value(*type, "point coordinate");
          if (!std::isfinite(c)) {
            throw FormatError::at_byte(file, static_cast<std::int64_t>(in.offset()),
                                       "point " + std::to_string(i) + " is not finite");
          }
        }
        builder.add_vertex(xyz[0], xyz[1], xyz[2]);
      }
      if (binary) {
        in.skip_newline();
      }
      have_points = true;
    } else if (kw == "VERTICES" || kw == "LINES" || kw == "POLYGONS" || kw == "TRIANGLE_STRIPS") {
      if (tok.size() != 3) {
        throw FormatError::at_line(file, in.last_line(), "expected '" + kw + " <count> <size>'");
      }
      Cells cells;
      cells.line = in.last_line();
      const std::int64_t a = count(tok[1], "cell count");
      const std::int64_t b = count(tok[2], "cell size");
      if (*major >= 5) {
        // OFFSETS <type> with a values, then CONNECTIVITY <type> with b values.
        for (const char* part : {"OFFSETS", "CONNECTIVITY"}) {
          std::string_view header = in.read_line();
          while (header.empty() && !in.at_end()) {
            header = in.read_line();
          }
          const std::vector<std::string_view> h = split_whitespace(header);
          const auto type = h.size() == 2 ? parse_data_type(h[1]) : std::nullopt;
          if (h.size() != 2 || upper(h[0]) != part || !type || type->is_float) {
            throw FormatError::at_line(file, in.last_line(),
                                       std::string("expected '") + part + " <integer type>'");
          }
          const bool offsets = std::strcmp(part, "OFFSETS") == 0;
          const std::int64_t n = offsets ? a : b;
          for (std::int64_t i = 0; i < n; ++i) {
            const auto v = static_cast<std::int64_t>(value(*type, "cell index"));
            (offsets ? cells.offsets : cells.ids).push_back(v);
          }
          if (binary) {
            in.skip_newline();
          }
        }
        bool valid = !cells.offsets.empty() && cells.offsets.front() == 0 &&
                     cells.offsets.back() == static_cast<std::int64_t>(cells.ids.size());
        for (std::size_t i = 1; valid && i < cells.offsets.size(); ++i) {
          valid = cells.offsets[i] >= cells.offsets[i - 1];
        }
        if (!valid && !(a == 0 && b == 0)) {
          throw FormatError::at_line(file, cells.line,
                                     kw +
                                         " offsets do not start at 0, rise, and end at the "
                                         "connectivity size " +
                                         std::to_string(b));
        }
        if (cells.offsets.empty()) {
          cells.offsets.push_back(0);
        }
      } else {
        // a cells in b integers: per cell its size then its point ids.
        cells.offsets.push_back(0);
        std::int64_t read = 0;
        for (std::int64_t c = 0; c < a; ++c) {
          const auto n = static_cast<std::int64_t>(value(binary ? int32 : index_type, "cell size"));
          // read ≤ b holds here; compare without forming read + 1 + n, which can overflow.
          if (n < 0 || n > b - read - 1) {
            throw FormatError::at_line(file, cells.line,
                                       kw + " cell " + std::to_string(c) + " of size " +
                                           std::to_string(n) + " overruns the declared " +
                                           std::to_string(b) + " values");
          }
          for (std::int64_t k = 0; k < n; ++k) {
            cells.ids.push_back(
                static_cast<std::int64_t>(value(binary ? int32 : index_type, "cell index")));
          }
          read += 1 + n;
          cells.offsets.push_back(static_cast<std::int64_t>(cells.ids.size()));
        }
        if (read != b) {
          throw FormatError::at_line(file, cells.line,
                                     kw + " declares " + std::to_string(b) + " values but its " +
                                         std::to_string(a) + " cells hold " + std::to_string(read));
        }
        if (binary) {
          in.skip_newline();
        }
      }
      if (kw == "POLYGONS") {
        polys = std::move(cells);
      } else if (kw == "TRIANGLE_STRIPS") {
        strips = std::move(cells);
      } else {
        ignored_cells += static_cast<std::int64_t>(cells.offsets.size()) - 1;
      }
    } else if (kw == "METADATA") {
      // Array metadata (VTK ≥ 8): lines up to the next blank line.
      while (!in.at_end() && !in.read_line().empty()) {
      }
    } else if (kw == "POINT_DATA" || kw == "CELL_DATA" || kw == "FIELD") {
      break; // attributes follow; the geometry is complete
    } else {
      throw FormatError::at_line(file, in.last_line(),
                                 "unexpected '" + std::string(tok[0]) +
                                     "' in legacy VTK POLYDATA (expected POINTS, POLYGONS, ...)");
    }
  }
  if (!have_points) {
    throw FormatError(file, "legacy VTK POLYDATA has no POINTS section");
  }

  const std::int64_t nv = builder.num_vertices();
  std::vector<int> polygon;
  auto add_cells = [&](const Cells& cells, bool is_strip) {
    for (std::size_t c = 0; c + 1 < cells.offsets.size(); ++c) {
      polygon.clear();
      for (std::int64_t k = cells.offsets[c]; k < cells.offsets[c + 1]; ++k) {
        const std::int64_t id = cells.ids[static_cast<std::size_t>(k)];
        if (id < 0 || id >= nv) {
          throw FormatError::at_line(file, cells.line,
                                     std::string(is_strip ? "strip " : "polygon ") +
                                         std::to_string(c) + " refers to point " +
                                         std::to_string(id) + ", expected 0.." +
                                         std::to_string(nv - 1));
        }
        polygon.push_back(static_cast<int>(id));
      }
      if (!is_strip) {
        if (polygon.size() < 3) {
          throw FormatError::at_line(file, cells.line,
                                     "polygon " + std::to_string(c) + " has " +
                                         std::to_string(polygon.size()) + " points");
        }
        if (builder.add_polygon(polygon)) {
          ++parsed.num_polygons_triangulated;
        }
        continue;
      }
      // Every other triangle of a strip is flipped to keep one orientation.
      for (std::size_t k = 0; k + 2 < polygon.size(); ++k) {
        const bool even = k % 2 == 0;
        builder.add_polygon({polygon[even ? k : k + 1], polygon[even ? k + 1 : k], polygon[k + 2]});
      }
    }
  };
  add_cells(polys, false);
  add_cells(strips, true);
  if (ignored_cells > 0) {
    parsed.warnings.push_back("ignored " + std::to_string(ignored_cells) +
                              " vertex and line cells");
  }
  parsed.mesh = builder.build();
  return parsed;
}

} // namespace artimate::mesh::detail
