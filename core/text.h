#pragma once
/// \file
/// \brief Small text and binary helpers shared by the readers: line splitting, number
/// parsing that reports the place, UTF-8 checking, little/big-endian float32.

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace artimate {

/// Strips ASCII white space (space, tab, CR, LF, FF, VT) from both ends.
std::string_view trim(std::string_view s);

/// ASCII lower case of one character (other bytes unchanged).
inline char ascii_lower(char c) { return (c >= 'A' && c <= 'Z') ? char(c - 'A' + 'a') : c; }

/// ASCII lower case of a string (UTF-8 multibyte sequences unchanged).
std::string ascii_lower(std::string_view s);

/// \brief Text for quoting in an error message: at most `max_chars` bytes, control bytes
/// shown as '?', "..." appended when cut.
std::string excerpt(std::string_view s, std::size_t max_chars = 40);

/// `bytes` without a leading UTF-8 byte-order mark.
std::string_view strip_utf8_bom(std::string_view bytes);

/// \brief The field separator of a delimited-text header row: the first of ',', ';', tab
/// that occurs in it, ',' when none does.
char detect_csv_separator(std::string_view header);

/// True for a line that is empty or white space, or whose first non-blank byte is '#'.
bool is_blank_or_comment(std::string_view line);

/// Splits on a single separator character, keeping empty fields.
std::vector<std::string_view> split(std::string_view s, char sep);

/// Splits on runs of ASCII white space; no empty fields.
std::vector<std::string_view> split_whitespace(std::string_view s);

/// \brief Splits a text buffer into lines (LF or CRLF); the last line may lack a newline.
/// A trailing newline does not produce an empty last line.
std::vector<std::string_view> split_lines(std::string_view text);

/// Parses a whole field as a finite or non-finite double ("nan", "inf" accepted); nullopt
/// when the field is empty or has trailing garbage.
std::optional<double> parse_double(std::string_view field);

/// Parses a whole field as a signed integer; nullopt on failure.
std::optional<std::int64_t> parse_int(std::string_view field);

/// \brief Parses a double or throws FormatError at `file:line` naming `what` and the text.
double parse_double_or_throw(std::string_view field, const std::filesystem::path& file,
                             std::int64_t line, std::string_view what);

/// \brief Byte offset of the first invalid UTF-8 sequence, or nullopt if `s` is valid UTF-8.
std::optional<std::size_t> find_invalid_utf8(std::string_view s);

/// True if the machine is little-endian (checked at compile time where possible).
bool host_is_little_endian();

/// Reads a float32 stored in the given byte order from `p` (4 bytes, any alignment).
inline float load_f32(const char* p, bool little_endian) {
  unsigned char b[4];
  std::memcpy(b, p, 4);
  if (little_endian != host_is_little_endian()) {
    std::swap(b[0], b[3]);
    std::swap(b[1], b[2]);
  }
  float v;
  std::memcpy(&v, b, 4);
  return v;
}

/// Appends a float32 in the given byte order.
inline void store_f32(std::string& out, float v, bool little_endian) {
  unsigned char b[4];
  std::memcpy(b, &v, 4);
  if (little_endian != host_is_little_endian()) {
    std::swap(b[0], b[3]);
    std::swap(b[1], b[2]);
  }
  out.append(reinterpret_cast<const char*>(b), 4);
}

/// Shortest decimal text that reads back as the same float32 (round-trip exact).
std::string format_float(float v);

} // namespace artimate
