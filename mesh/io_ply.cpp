// Stanford PLY, ASCII and binary of either byte order. Any element and property layout
// is accepted: `vertex` must have x, y, z; `face` must have a `vertex_indices` (or
// `vertex_index`) list; other elements and properties are read past and ignored.

#include "core/error.h"
#include "core/limits.h"
#include "core/text.h"
#include "mesh/io_formats.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <utility>

namespace artimate::mesh::detail {

namespace {

enum class Type { int8, uint8, int16, uint16, int32, uint32, float32, float64 };

std::optional<Type> parse_type(std::string_view name) {
  // PLY 1.0 names and the sized aliases later writers use.
  static const std::pair<std::string_view, Type> names[] = {
      {"char", Type::int8},      {"int8", Type::int8},       {"uchar", Type::uint8},
      {"uint8", Type::uint8},    {"short", Type::int16},     {"int16", Type::int16},
      {"ushort", Type::uint16},  {"uint16", Type::uint16},   {"int", Type::int32},
      {"int32", Type::int32},    {"uint", Type::uint32},     {"uint32", Type::uint32},
      {"float", Type::float32},  {"float32", Type::float32}, {"double", Type::float64},
      {"float64", Type::float64}};
  for (const auto& [text, type] : names) {
    if (name == text) {
      return type;
    }
  }
  return std::nullopt;
}

std::size_t size_of(Type t) {
  switch (t) {
  case Type::int8:
  case Type::uint8:
    return 1;
  case Type::int16:
  case Type::uint16:
    return 2;
  case Type::int32:
  case Type::uint32:
  case Type::float32:
    return 4;
  case Type::float64:
    return 8;
  }
  return 1;
}

bool is_integer(Type t) { return t != Type::float32 && t != Type::float64; }

struct Property {
  std::string name;
  Type type = Type::float32;
  bool is_list = false;
  Type count_type = Type::uint8;
  std::int64_t line = 0; // header line, for messages
};

struct Element {
  std::string name;
  std::int64_t count = 0;
  std::vector<Property> properties;
};

enum class Layout { ascii, little, big };

/// Reads one binary scalar as a double (exact for every PLY type).
double load_binary(const char* p, Type t, bool little) {
  unsigned char b[8];
  const std::size_t n = size_of(t);
  std::memcpy(b, p, n);
  if (little != host_is_little_endian()) {
    for (std::size_t i = 0; i < n / 2; ++i) {
      std::swap(b[i], b[n - 1 - i]);
    }
  }
  switch (t) {
  case Type::int8: {
    std::int8_t v;
    std::memcpy(&v, b, 1);
    return v;
  }
  case Type::uint8:
    return b[0];
  case Type::int16: {
    std::int16_t v;
    std::memcpy(&v, b, 2);
    return v;
  }
  case Type::uint16: {
    std::uint16_t v;
    std::memcpy(&v, b, 2);
    return v;
  }
  case Type::int32: {
    std::int32_t v;
    std::memcpy(&v, b, 4);
    return v;
  }
  case Type::uint32: {
    std::uint32_t v;
    std::memcpy(&v, b, 4);
    return v;
  }
  case Type::float32: {
    float v;
    std::memcpy(&v, b, 4);
    return v;
  }
  case Type::float64: {
    double v;
    std::memcpy(&v, b, 8);
    return v;
  }
  }
  return 0.0;
}

/// Where a value was read: a line for ASCII, a byte offset for binary.
struct Place {
  bool is_line = true;
  std::int64_t where = 0;
};

[[noreturn]] void fail(const std::filesystem::path& file, const Place& place,
                       const std::string& message) {
  if (place.is_line) {
    throw FormatError::at_line(file, place.where, message);
  }
  throw FormatError::at_byte(file, place.where, message);
}

/// Sequential reader of values from the body, in either encoding.
class BodyReader {
public:
  BodyReader(std::string_view body, std::int64_t body_offset, std::int64_t first_line,
             Layout layout, const std::filesystem::path& file)
      : body_(body), offset0_(body_offset), layout_(layout), file_(file) {
    if (layout_ == Layout::ascii) {
      std::int64_t n = first_line;
      for (std::string_view line : split_lines(body_)) {
        for (std::string_view token : split_whitespace(line)) {
          tokens_.push_back({token, n});
        }
        ++n;
      }
      last_line_ = n - 1;
    }
  }

  /// Next value of type `t`; `describe()` names it, called only when reading fails.
  template <typename Describe> double next(Type t, const Describe& describe) {
    if (layout_ == Layout::ascii) {
      if (pos_ >= tokens_.size()) {
        fail(file_, {true, last_line_}, "file ends while reading " + describe());
      }
      const auto& [token, line] = tokens_[pos_++];
      place_ = {true, line};
      const auto value = parse_double(token);
      if (!value || (is_integer(t) && *value != std::floor(*value))) {
        fail(file_, place_,
             describe() + " '" + std::string(token) + "' is not " +
                 (is_integer(t) ? "an integer" : "a number"));
      }
      return *value;
    }
    const std::size_t n = size_of(t);
    place_ = {false, offset0_ + static_cast<std::int64_t>(pos_)};
    if (pos_ + n > body_.size()) {
      fail(file_, place_,
           "file ends while reading " + describe() + " (" + std::to_string(n) + " bytes needed, " +
               std::to_string(body_.size() - pos_) + " left)");
    }
    const double v = load_binary(body_.data() + pos_, t, layout_ == Layout::little);
    pos_ += n;
    return v;
  }

  const Place& place() const { return place_; }

private:
  std::string_view body_;
  std::int64_t offset0_;
  Layout layout_;
  const std::filesystem::path& file_;
  std::vector<std::pair<std::string_view, std::int64_t>> tokens_;
  std::int64_t last_line_ = 0;
  std::size_t pos_ = 0;
  Place place_;
};

} // namespace

ParsedMesh read_ply(std::string_view bytes, const std::filesystem::path& file) {
  // --- header: text lines up to end_header ---
  std::vector<Element> elements;
  Layout layout = Layout::ascii;
  bool have_format = false;
  std::size_t pos = 0;
  std::int64_t line_no = 0;
  bool ended = false;
  while (pos < bytes.size() && !ended) {
    std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string_view::npos) {
      eol = bytes.size();
    }
    const std::string_view line = trim(bytes.substr(pos, eol - pos));
    pos = eol < bytes.size() ? eol + 1 : eol;
    ++line_no;
    const std::vector<std::string_view> tok = split_whitespace(line);
    if (line_no == 1) {
      if (tok.size() != 1 || tok[0] != "ply") {
        throw FormatError::at_line(file, 1, "expected 'ply' on the first line");
      }
      continue;
    }
    if (tok.empty() || tok[0] == "comment" || tok[0] == "obj_info") {
      continue;
    }
    if (tok[0] == "format") {
      if (tok.size() < 3 || tok[2] != "1.0") {
        throw FormatError::at_line(file, line_no, "expected 'format <encoding> 1.0'");
      }
      if (tok[1] == "ascii") {
        layout = Layout::ascii;
      } else if (tok[1] == "binary_little_endian") {
        layout = Layout::little;
      } else if (tok[1] == "binary_big_endian") {
        layout = Layout::big;
      } else {
        throw FormatError::at_line(file, line_no,
                                   "unknown PLY encoding '" + std::string(tok[1]) +
                                       "' (expected ascii, binary_little_endian, "
                                       "binary_big_endian)");
      }
      have_format = true;
    } else if (tok[0] == "element") {
      const auto count = tok.size() == 3 ? parse_int(tok[2]) : std::nullopt;
      if (!count || *count < 0) {
        throw FormatError::at_line(file, line_no, "expected 'element <name> <count>'");
      }
      elements.push_back({std::string(tok[1]), *count, {}});
    } else if (tok[0] == "property") {
      if (elements.empty()) {
        throw FormatError::at_line(file, line_no, "property before any element");
      }
      Property p;
      p.line = line_no;
      if (tok.size() == 5 && tok[1] == "list") {
        const auto count_type = parse_type(tok[2]);
        const auto item_type = parse_type(tok[3]);
        if (!count_type || !item_type || !is_integer(*count_type)) {
          throw FormatError::at_line(file, line_no,
                                     "bad list property types '" + std::string(tok[2]) + " " +
                                         std::string(tok[3]) + "'");
        }
        p.is_list = true;
        p.count_type = *count_type;
        p.type = *item_type;
        p.name = std::string(tok[4]);
      } else if (tok.size() == 3) {
        const auto type = parse_type(tok[1]);
        if (!type) {
          throw FormatError::at_line(file, line_no,
                                     "unknown property type '" + std::string(tok[1]) + "'");
        }
        p.type = *type;
        p.name = std::string(tok[2]);
      } else {
        throw FormatError::at_line(file, line_no,
                                   "expected 'property <type> <name>' or 'property list "
                                   "<count type> <item type> <name>'");
      }
      elements.back().properties.push_back(p);
    } else if (tok[0] == "end_header") {
      ended = true;
    } else {
      throw FormatError::at_line(file, line_no,
                                 "unknown PLY header line starting '" + std::string(tok[0]) + "'");
    }
  }
  if (!ended) {
    throw FormatError::at_line(file, line_no, "file ends inside the header (no 'end_header')");
  }
  if (!have_format) {
    throw FormatError(file, "PLY header has no 'format' line");
  }

  // --- which properties carry the geometry ---
  const Element* vertex_element = nullptr;
  const Element* face_element = nullptr;
  for (const Element& e : elements) {
    if (e.name == "vertex") {
      vertex_element = &e;
    } else if (e.name == "face") {
      face_element = &e;
    }
  }
  if (!vertex_element) {
    throw FormatError(file, "PLY header declares no 'vertex' element");
  }
  int xyz_slot[3] = {-1, -1, -1};
  for (std::size_t i = 0; i < vertex_element->properties.size(); ++i) {
    const Property& p = vertex_element->properties[i];
    for (int k = 0; k < 3; ++k) {
      if (!p.is_list && p.name == std::string(1, static_cast<char>('x' + k))) {
        xyz_slot[k] = static_cast<int>(i);
      }
    }
  }
  for (int k = 0; k < 3; ++k) {
    if (xyz_slot[k] < 0) {
      throw FormatError(file, std::string("PLY vertex element has no scalar property '") +
                                  static_cast<char>('x' + k) + "'");
    }
  }
  int index_slot = -1;
  if (face_element) {
    for (std::size_t i = 0; i < face_element->properties.size(); ++i) {
      const Property& p = face_element->properties[i];
      if (p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index")) {
        index_slot = static_cast<int>(i);
      }
    }
    if (index_slot < 0) {
      throw FormatError(file, "PLY face element has no 'vertex_indices' list property");
    }
    if (!is_integer(face_element->properties[static_cast<std::size_t>(index_slot)].type)) {
      throw FormatError::at_line(
          file, face_element->properties[static_cast<std::size_t>(index_slot)].line,
          "face vertex indices must have an integer type");
    }
  }
  if (vertex_element->count > std::numeric_limits<int>::max()) {
    throw FormatError(file, "too many vertices (" + std::to_string(vertex_element->count) + ")");
  }

  // Items with properties consume bytes as they are read, so a truncated body ends the loop;
  // an element without properties consumes nothing and could declare 2^40 items of nothing.
  const std::uint64_t body_bytes = bytes.size() - pos;
  for (const Element& e : elements) {
    if (e.properties.empty()) {
      require_file_holds(file, "'" + e.name + "' elements (without properties)",
                         static_cast<std::uint64_t>(e.count), 1, body_bytes);
    }
  }

  // --- body ---
  ParsedMesh parsed;
  parsed.encoding = layout == Layout::ascii ? MeshEncoding::ascii : MeshEncoding::binary;
  BodyReader reader(bytes.substr(pos), static_cast<std::int64_t>(pos), line_no + 1, layout, file);
  MeshBuilder builder;
  std::vector<int> polygon;
  const std::int64_t nv = vertex_element->count;
  for (const Element& e : elements) {
    const bool is_vertex = &e == vertex_element;
    const bool is_face = &e == face_element;
    for (std::int64_t i = 0; i < e.count; ++i) {
      double xyz[3] = {0.0, 0.0, 0.0};
      for (std::size_t j = 0; j < e.properties.size(); ++j) {
        const Property& p = e.properties[j];
        const auto what = [&e, &p, i] {
          return e.name + " " + std::to_string(i) + " property '" + p.name + "'";
        };
        if (!p.is_list) {
          const double value = reader.next(p.type, what);
          if (is_vertex) {
            for (int k = 0; k < 3; ++k) {
              if (static_cast<int>(j) == xyz_slot[k]) {
                if (!std::isfinite(value)) {
                  fail(file, reader.place(), what() + " is not finite");
                }
                xyz[k] = value;
              }
            }
          }
          continue;
        }
        const double count = reader.next(p.count_type, [&what] { return what() + " count"; });
        if (count < 0) {
          fail(file, reader.place(), what() + " has a negative count");
        }
        const bool keep = is_face && static_cast<int>(j) == index_slot;
        if (keep && count < 3) {
          fail(file, reader.place(),
               "face " + std::to_string(i) + " has " +
                   std::to_string(static_cast<long long>(count)) +
                   " vertices, expected at least 3");
        }
        polygon.clear();
        for (std::int64_t k = 0; k < static_cast<std::int64_t>(count); ++k) {
          const double value =
              reader.next(p.type, [&what, k] { return what() + " item " + std::to_string(k); });
          if (keep) {
            if (value < 0 || value >= static_cast<double>(nv)) {
              fail(file, reader.place(),
                   "face " + std::to_string(i) + " refers to vertex " +
                       std::to_string(static_cast<long long>(value)) + ", expected 0.." +
                       std::to_string(nv - 1));
            }
            polygon.push_back(static_cast<int>(value));
          }
        }
        if (keep && builder.add_polygon(polygon)) {
          ++parsed.num_polygons_triangulated;
        }
      }
      if (is_vertex) {
        builder.add_vertex(xyz[0], xyz[1], xyz[2]);
      }
    }
  }
  parsed.mesh = builder.build();
  return parsed;
}

namespace {

void append_binary(std::string& out, const void* value, std::size_t n) {
  // Binary PLY is written little-endian; swap on a big-endian host.
  unsigned char b[8];
  std::memcpy(b, value, n);
  if (!host_is_little_endian()) {
    for (std::size_t i = 0; i < n / 2; ++i) {
      std::swap(b[i], b[n - 1 - i]);
    }
  }
  out.append(reinterpret_cast<const char*>(b), n);
}

} // namespace

std::string write_ply(const SurfaceMesh& mesh, const WriteMeshOptions& options) {
  const bool binary = options.encoding == MeshEncoding::binary;
  std::string out = "ply\n";
  out += binary ? "format binary_little_endian 1.0\n" : "format ascii 1.0\n";
  out += "comment Artimate mesh";
  if (!mesh.name.empty()) {
    out += " " + printable_name(mesh.name);
  }
  out += ", unit " + to_string(options.unit) + "\n";
  out += "element vertex " + std::to_string(mesh.num_vertices()) + "\n";
  out += "property double x\nproperty double y\nproperty double z\n";
  out += "element face " + std::to_string(mesh.num_faces()) + "\n";
  out += "property list uchar int vertex_indices\nend_header\n";
  for (Eigen::Index v = 0; v < mesh.num_vertices(); ++v) {
    for (int k = 0; k < 3; ++k) {
      const double x = mesh.vertices(v, k);
      if (binary) {
        append_binary(out, &x, 8);
      } else {
        if (k > 0) {
          out += ' ';
        }
        append_number(out, x, options.significant_digits);
      }
    }
    if (!binary) {
      out += '\n';
    }
  }
  for (Eigen::Index f = 0; f < mesh.num_faces(); ++f) {
    if (binary) {
      out += static_cast<char>(3);
      for (int k = 0; k < 3; ++k) {
        const std::int32_t i = mesh.faces(f, k);
        append_binary(out, &i, 4);
      }
    } else {
      out += "3 " + std::to_string(mesh.faces(f, 0)) + " " + std::to_string(mesh.faces(f, 1)) +
             " " + std::to_string(mesh.faces(f, 2)) + "\n";
    }
  }
  return out;
}

} // namespace artimate::mesh::detail
