// Format names, detection from content, and the reading dispatcher.
#include "ema/read.h"

#include "ema/mview.h"
#include "ema/pos_carstens.h"

#include "core/error.h"
#include "core/file_io.h"
#include "core/text.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace artimate::ema {

namespace {

constexpr std::string_view kAg501Magic = "AG50xDATA_V";
constexpr std::string_view kEstMagic = "EST_File Track";
constexpr std::string_view kNdiStart = "AudioTime";
constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";
// Only the first line matters for the text formats; a cap keeps binary files cheap.
constexpr std::size_t kMaxFirstLine = 1 << 16;
// How much of a file read_recording reads before it knows the format: the AG501 magic, and
// in practice the whole AG501 header (a few hundred bytes).
constexpr std::size_t kHeadBytes = 1 << 16;
// AG500 data are millimetres, degrees (or unit vectors), RMS and a small extra value. Floats
// decoded from text or other binary formats are typically astronomically large or tiny.
constexpr double kMaxPlausible = 1e6;
constexpr double kMinPlausible = 1e-12;

const char* kRecognised =
    "recognised formats: ag501 (.pos starting 'AG50xDATA_V00n'), est (starting "
    "'EST_File Track'), ndi (NDI Wave TSV, first line 'AudioTime...' with tabs), csv/tsv "
    "table (first line with <coil>_x columns separated by ',' or tabs), ag500 (headerless "
    ".pos, size a multiple of channels × 7 float32, 336 bytes for 12 channels), mview (MATLAB "
    "v5/v7.3 .mat starting 'MATLAB 5.0 MAT-file' or 'MATLAB 7.3 MAT-file')";

bool starts_with(std::string_view s, std::string_view prefix) {
  return s.size() >= prefix.size() && s.substr(0, prefix.size()) == prefix;
}

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  return out;
}

/// The first line if it looks like text (UTF-8, no control bytes but tab), else nullopt.
std::optional<std::string_view> text_first_line(std::string_view bytes) {
  if (starts_with(bytes, kUtf8Bom)) {
    bytes.remove_prefix(kUtf8Bom.size());
  }
  // Look no further than the cap: a binary file may have no newline for megabytes.
  const std::string_view window = bytes.substr(0, kMaxFirstLine + 1);
  std::size_t end = window.find('\n');
  if (end == std::string_view::npos) {
    end = window.size();
  }
  if (end > kMaxFirstLine) {
    return std::nullopt;
  }
  std::string_view line = bytes.substr(0, end);
  if (!line.empty() && line.back() == '\r') {
    line.remove_suffix(1);
  }
  if (line.empty() || find_invalid_utf8(line)) {
    return std::nullopt;
  }
  for (char ch : line) {
    const auto u = static_cast<unsigned char>(ch);
    if ((u < 0x20 && ch != '\t') || u == 0x7f) {
      return std::nullopt;
    }
  }
  return line;
}

/// Why `bytes` cannot be AG500 data, or an empty string if it can.
std::string ag500_mismatch(std::string_view bytes, int num_channels) {
  if (num_channels <= 0) {
    return "the AG500 channel count " + std::to_string(num_channels) + " is not positive";
  }
  const std::size_t frame = static_cast<std::size_t>(num_channels) * 7 * 4;
  if (bytes.empty()) {
    return "the file is empty";
  }
  if (bytes.size() % frame != 0) {
    return "its size " + std::to_string(bytes.size()) + " bytes is not a multiple of " +
           std::to_string(frame) + " bytes";
  }
  // Every float of the file, so kept to a few instructions each: the byte order is asked
  // once, not per value (load_f32 would), and the common plausible case takes one branch.
  const bool swap = !host_is_little_endian();
  for (std::size_t i = 0; i + 4 <= bytes.size(); i += 4) {
    float v;
    std::memcpy(&v, bytes.data() + i, 4);
    if (swap) {
      v = load_f32(bytes.data() + i, true);
    }
    const double a = std::abs(static_cast<double>(v));
    if ((a >= kMinPlausible && a <= kMaxPlausible) || std::isnan(v) || v == 0.0f) {
      continue; // infinities fail the range test
    }
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", static_cast<double>(v));
    return "the float32 at byte " + std::to_string(i) + " is " + buf +
           ", implausible for AG500 data";
  }
  return {};
}

std::optional<Format> format_of_extension(const std::filesystem::path& file) {
  const std::string ext = lower_extension(file);
  if (ext == "pos") {
    return Format::ag501_pos; // both Carstens formats use .pos
  }
  if (ext == "ema" || ext == "est" || ext == "trk") {
    return Format::est_track;
  }
  if (ext == "csv") {
    return Format::table;
  }
  // .tsv is both the NDI export and a tab-separated table: no preference.
  return std::nullopt;
}

std::string shown_start(std::string_view bytes) {
  std::string out;
  for (std::size_t i = 0; i < bytes.size() && i < 16; ++i) {
    const auto ch = static_cast<unsigned char>(bytes[i]);
    if (ch >= 0x20 && ch < 0x7f) {
      out += static_cast<char>(ch);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", ch);
      out += buf;
    }
  }
  return out;
}

/// \brief An AG501 file read in pieces, straight into the recording: the file is never in
/// memory whole, which saves a copy and, for a fresh buffer of the file's size, the kernel's
/// page faults (on a loaded VM, ~15 us per 4 KiB page: more than decoding the data).
/// \return nullopt when the file cannot be opened, is not a regular file or does not start
/// with the AG501 magic; read_file and read_recording_bytes then give the usual answer
std::optional<Recording> read_ag501_file(const std::filesystem::path& file) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    return std::nullopt;
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || st.st_size <= 0) {
    return std::nullopt;
  }
  const auto read_some = [&](char* into, std::size_t size) -> std::size_t {
    for (;;) {
      const ::ssize_t n = ::read(fd, into, size);
      if (n >= 0) {
        return static_cast<std::size_t>(n);
      }
      if (errno != EINTR) {
        throw IoError::from_errno(file, "read failed", errno);
      }
    }
  };
  const auto file_size = static_cast<std::uint64_t>(st.st_size);
  std::string head(static_cast<std::size_t>(std::min<std::uint64_t>(file_size, kHeadBytes)),
                   '\0');
  std::size_t got = 0;
  while (got < head.size()) {
    const std::size_t n = read_some(head.data() + got, head.size() - got);
    if (n == 0) {
      break;
    }
    got += n;
  }
  head.resize(got);
  if (!starts_with(head, kAg501Magic)) {
    return std::nullopt;
  }
  return detail::read_ag501_pieces(head, file_size, read_some, file);
}

Format detect(std::string_view bytes, const std::filesystem::path& file, int ag500_channels) {
  // Magic strings are unambiguous.
  if (starts_with(bytes, kAg501Magic)) {
    return Format::ag501_pos;
  }
  if (starts_with(bytes, kEstMagic)) {
    return Format::est_track;
  }
  if (is_mat_file(bytes)) {
    return Format::mview_mat;
  }
  std::vector<Format> candidates; // in order of preference
  const auto line = text_first_line(bytes);
  if (line && starts_with(*line, kNdiStart) && line->find('\t') != std::string_view::npos) {
    candidates.push_back(Format::ndi_tsv);
  }
  if (line && lower(*line).find("_x") != std::string::npos &&
      line->find_first_of(",\t") != std::string_view::npos) {
    candidates.push_back(Format::table);
  }
  const std::string not_ag500 = ag500_mismatch(bytes, ag500_channels);
  if (not_ag500.empty()) {
    candidates.push_back(Format::ag500_pos);
  }
  if (candidates.size() > 1) {
    // The extension only breaks ties between formats the content allows.
    if (auto by_ext = format_of_extension(file)) {
      const Format wanted = *by_ext == Format::ag501_pos ? Format::ag500_pos : *by_ext;
      if (std::find(candidates.begin(), candidates.end(), wanted) != candidates.end()) {
        return wanted;
      }
    }
  }
  if (!candidates.empty()) {
    return candidates.front();
  }
  throw FormatError(file, "unrecognised EMA file (" + std::to_string(bytes.size()) +
                              " bytes, starting '" + shown_start(bytes) +
                              "'): no format magic or column header found, and it is not "
                              "AG500 data because " +
                              not_ag500 + "; " + kRecognised);
}

} // namespace

std::string to_string(Format format) {
  switch (format) {
  case Format::ag500_pos:
    return "ag500";
  case Format::ag501_pos:
    return "ag501";
  case Format::est_track:
    return "est";
  case Format::ndi_tsv:
    return "ndi";
  case Format::table:
    return "csv";
  case Format::mview_mat:
    return "mview";
  }
  return "unknown";
}

Format parse_format(std::string_view name) {
  const std::string n = lower(trim(name));
  if (n == "ag500") {
    return Format::ag500_pos;
  }
  if (n == "ag501" || n == "pos") {
    return Format::ag501_pos;
  }
  if (n == "est") {
    return Format::est_track;
  }
  if (n == "ndi") {
    return Format::ndi_tsv;
  }
  if (n == "csv" || n == "tsv" || n == "table") {
    return Format::table;
  }
  if (n == "mview" || n == "mat") {
    return Format::mview_mat;
  }
  throw InputError("unknown EMA format '" + std::string(name) +
                   "'; accepted: ag500, ag501 (or pos), est, ndi, csv (or tsv, table), mview (or mat)");
}

Format detect_format(std::string_view bytes, const std::filesystem::path& file) {
  return detect(bytes, file, Ag500Options{}.num_channels);
}

Recording read_recording_bytes(std::string_view bytes, const std::filesystem::path& file,
                               const ReadOptions& options) {
  const Format format =
      options.format ? *options.format : detect(bytes, file, options.ag500.num_channels);
  Recording rec;
  switch (format) {
  case Format::ag500_pos:
    rec = read_ag500(bytes, file, options.ag500);
    break;
  case Format::ag501_pos:
    rec = read_ag501(bytes, file);
    break;
  case Format::est_track:
    rec = read_est(bytes, file);
    break;
  case Format::ndi_tsv:
    rec = read_ndi_tsv(bytes, file);
    break;
  case Format::table:
    rec = read_table(bytes, file);
    break;
  case Format::mview_mat:
    rec = std::move(read_mview_bytes(bytes, file).recording);
    break;
  }
  // Readers may name a variant (e.g. "tsv"); only fill the key where they did not.
  rec.metadata().emplace("format", to_string(format));
  return rec;
}

Recording read_recording(const std::filesystem::path& file, const ReadOptions& options) {
  if (!options.format || *options.format == Format::ag501_pos) {
    if (std::optional<Recording> rec = read_ag501_file(file)) {
      rec->metadata().emplace("format", to_string(Format::ag501_pos));
      return std::move(*rec);
    }
  }
  const std::string bytes = read_file(file);
  if (options.format == Format::mview_mat || (!options.format && is_mat_file(bytes))) {
    return std::move(read_mview(file).recording); // libmatio reads the file itself
  }
  return read_recording_bytes(bytes, file, options);
}

} // namespace artimate::ema
