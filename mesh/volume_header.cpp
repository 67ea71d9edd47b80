// The size fields of NIfTI, MetaImage and NRRD headers, checked before VTK reads the voxels
// (see mesh/volume_header.h).
#include "mesh/volume_header.h"

#include "core/error.h"
#include "core/limits.h"
#include "core/text.h"

#include <zlib.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>

namespace artimate::mesh {

namespace {

namespace fs = std::filesystem;

constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::uint64_t checked_product(const std::vector<std::int64_t>& sizes, std::size_t count,
                              const fs::path& file) {
  std::uint64_t n = 1;
  for (std::size_t i = 0; i < sizes.size() && i < count; ++i) {
    const auto s = static_cast<std::uint64_t>(sizes[i]);
    if (s != 0 && n > kMax / s) {
      throw FormatError(file, "the declared dimensions overflow 64 bits");
    }
    n *= s;
  }
  return n;
}

void finish_counts(VolumeHeader& h, const fs::path& file) {
  for (const std::int64_t s : h.sizes) {
    if (s < 0) {
      throw FormatError(file, "negative dimension " + std::to_string(s) + " in the header");
    }
  }
  h.num_values = checked_product(h.sizes, h.sizes.size(), file);
  h.num_voxels = checked_product(h.sizes, 3, file);
}

std::string dims_text(const VolumeHeader& h) {
  std::string s;
  for (std::size_t i = 0; i < h.sizes.size(); ++i) {
    s += (i ? " x " : "") + std::to_string(h.sizes[i]);
  }
  return s;
}

// ---- NIfTI-1 / NIfTI-2 / Analyze 7.5 -------------------------------------------------------

template <class T>
T load(std::string_view b, std::size_t at, bool swap) {
  unsigned char raw[sizeof(T)];
  std::memcpy(raw, b.data() + at, sizeof(T));
  if (swap) {
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) {
      std::swap(raw[i], raw[sizeof(T) - 1 - i]);
    }
  }
  T v;
  std::memcpy(&v, raw, sizeof(T));
  return v;
}

std::uint64_t nifti_bytes_per_value(int datatype, int bitpix) {
  switch (datatype) {
  case 2: case 256: return 1;              // uint8, int8
  case 4: case 512: return 2;              // int16, uint16
  case 8: case 16: case 768: case 2304: return 4; // int32, float32, uint32, rgba32
  case 32: case 64: case 1024: case 1280: return 8; // complex64, float64, int64, uint64
  case 128: return 3;                      // rgb24
  case 1536: case 1792: return 16;         // float128, complex128
  case 2048: return 32;                    // complex256
  default: return bitpix >= 8 ? std::uint64_t(bitpix / 8) : 1;
  }
}

VolumeHeader parse_nifti(std::string_view b, const fs::path& file) {
  if (b.size() < 348) {
    throw FormatError(file, "not a NIfTI-1/2 or Analyze 7.5 file (" + std::to_string(b.size()) +
                                " bytes, a header has 348 or 540)");
  }
  const std::int32_t raw = load<std::int32_t>(b, 0, false);
  const std::int32_t swapped = load<std::int32_t>(b, 0, true);
  const bool v2 = raw == 540 || swapped == 540;
  const bool swap = v2 ? swapped == 540 : swapped == 348;
  if (!v2 && raw != 348 && swapped != 348) {
    throw FormatError(file, "not a NIfTI-1/2 or Analyze 7.5 file (sizeof_hdr is " +
                                std::to_string(raw) + ", expected 348 or 540)");
  }
  VolumeHeader h;
  int ndim = 0;
  int datatype = 0;
  int bitpix = 0;
  double offset = 0.0;
  bool single_file = false;
  if (v2) {
    if (b.size() < 540) {
      throw FormatError(file, "NIfTI-2 header cut off at " + std::to_string(b.size()) + " bytes");
    }
    datatype = load<std::int16_t>(b, 12, swap);
    bitpix = load<std::int16_t>(b, 14, swap);
    const auto d0 = load<std::int64_t>(b, 16, swap);
    ndim = d0 < 1 || d0 > 7 ? -1 : int(d0);
    for (int i = 1; i <= ndim; ++i) {
      h.sizes.push_back(load<std::int64_t>(b, 16 + 8 * std::size_t(i), swap));
    }
    offset = double(load<std::int64_t>(b, 168, swap));
    single_file = b.substr(4, 3) == "n+2";
  } else {
    const int d0 = load<std::int16_t>(b, 40, swap);
    ndim = d0 < 1 || d0 > 7 ? -1 : d0;
    for (int i = 1; i <= ndim; ++i) {
      h.sizes.push_back(load<std::int16_t>(b, 40 + 2 * std::size_t(i), swap));
    }
    datatype = load<std::int16_t>(b, 70, swap);
    bitpix = load<std::int16_t>(b, 72, swap);
    offset = double(load<float>(b, 108, swap));
    single_file = b.substr(344, 3) == "n+1";
  }
  if (ndim < 0) {
    throw FormatError(file, "dim[0] of the NIfTI header is not 1..7");
  }
  finish_counts(h, file);
  h.bytes_per_value = nifti_bytes_per_value(datatype, bitpix);
  h.min_file_bytes_per_value = double(h.bytes_per_value);
  if (single_file) {
    if (!std::isfinite(offset) || offset < 0.0 || offset > 1e18) {
      throw FormatError(file, "vox_offset of the NIfTI header is not a byte offset");
    }
    h.data_offset = static_cast<std::uint64_t>(offset);
  } else {
    // .hdr/.img pair (NIfTI "ni1"/"ni2" or Analyze): the voxels are in the .img beside it.
    std::string name = file.filename().string();
    std::string lower = ascii_lower(name);
    for (const char* ext : {".hdr.gz", ".hdr"}) {
      if (ends_with(lower, ext)) {
        name = name.substr(0, name.size() - std::strlen(ext)) + (std::strlen(ext) == 7 ? ".img.gz" : ".img");
        h.data_file = file.parent_path() / name;
        break;
      }
    }
    if (!std::isfinite(offset) || offset < 0.0 || offset > 1e18) {
      offset = 0.0;
    }
    h.data_offset = static_cast<std::uint64_t>(offset);
  }
  return h;
}

// ---- MetaImage -------------------------------------------------------------------------------

std::uint64_t met_bytes(std::string type) {
  type = ascii_lower(type);
  if (ends_with(type, "_array")) {
    type = type.substr(0, type.size() - 6);
  }
  if (type == "met_char" || type == "met_uchar" || type == "met_ascii_char") {
    return 1;
  }
  if (type == "met_short" || type == "met_ushort") {
    return 2;
  }
  if (type == "met_int" || type == "met_uint" || type == "met_long" || type == "met_ulong" ||
      type == "met_float") {
    return 4; // MET_LONG is 4 bytes in MetaIO's type table
  }
  if (type == "met_long_long" || type == "met_ulong_long" || type == "met_double") {
    return 8;
  }
  return 1;
}

std::int64_t header_int(std::string_view text, const fs::path& file, std::int64_t line,
                        const std::string& key) {
  const auto v = parse_int(text);
  if (!v) {
    throw FormatError::at_line(file, line, key + " '" + std::string(text) + "' is not an integer");
  }
  return *v;
}

bool is_true(std::string_view v) {
  const std::string s = ascii_lower(trim(v));
  return s == "true" || s == "1" || s == "yes";
}

VolumeHeader parse_metaimage(std::string_view b, const fs::path& file) {
  VolumeHeader h;
  std::int64_t channels = 1;
  std::int64_t header_size = 0;
  bool have_dims = false;
  bool compressed = false;
  bool binary = true;
  std::optional<std::string> data_file;
  std::size_t pos = 0;
  std::int64_t line = 0;
  while (pos < b.size()) {
    const std::size_t end = std::min(b.find('\n', pos), b.size());
    const std::string_view text = b.substr(pos, end - pos);
    pos = end < b.size() ? end + 1 : end;
    ++line;
    const auto eq = text.find('=');
    if (eq == std::string_view::npos) {
      continue;
    }
    const std::string key(trim(text.substr(0, eq)));
    const std::string_view value = trim(text.substr(eq + 1));
    if (key == "DimSize") {
      h.sizes.clear();
      for (const std::string_view f : split_whitespace(value)) {
        h.sizes.push_back(header_int(f, file, line, key));
      }
      have_dims = true;
    } else if (key == "ElementType") {
      h.bytes_per_value = met_bytes(std::string(value));
    } else if (key == "ElementNumberOfChannels") {
      channels = header_int(value, file, line, key);
    } else if (key == "HeaderSize") {
      header_size = header_int(value, file, line, key);
    } else if (key == "CompressedData") {
      compressed = is_true(value);
    } else if (key == "BinaryData") {
      binary = is_true(value);
    } else if (key == "ElementDataFile") {
      data_file = std::string(value);
      break; // the data (LOCAL) starts on the next line
    }
  }
  if (!have_dims) {
    throw FormatError(file, "not a MetaImage file (no DimSize in the header)");
  }
  if (channels < 1) {
    throw FormatError(file, "ElementNumberOfChannels " + std::to_string(channels) + " is not ≥ 1");
  }
  h.sizes.push_back(channels);
  finish_counts(h, file);
  h.min_file_bytes_per_value = compressed ? 0.0 : binary ? double(h.bytes_per_value) : 1.0;
  if (!data_file || *data_file == "LOCAL" || *data_file == "local") {
    h.data_offset = pos;
  } else if (data_file->find('%') != std::string::npos || data_file->rfind("LIST", 0) == 0 ||
             data_file->find(' ') != std::string::npos) {
    h.min_file_bytes_per_value = 0.0; // a file per slice: sized by VTK
  } else {
    h.data_file = file.parent_path() / *data_file;
  }
  if (header_size > 0 && h.data_file) {
    h.data_offset = static_cast<std::uint64_t>(header_size);
  }
  return h;
}

// ---- NRRD ------------------------------------------------------------------------------------

std::uint64_t nrrd_bytes(std::string t) {
  t = ascii_lower(t);
  const auto has = [&t](const char* w) { return t.find(w) != std::string::npos; };
  if (has("64") || has("long") || t == "double") {
    return 8;
  }
  if (has("32")) {
    return 4;
  }
  if (has("16") || has("short")) {
    return 2;
  }
  if (has("8") || has("char")) {
    return 1;
  }
  if (t == "float" || has("int")) {
    return 4;
  }
  return 1; // "block" and unknown types: VTK decides
}

VolumeHeader parse_nrrd(std::string_view b, const fs::path& file) {
  if (b.substr(0, 4) != "NRRD") {
    throw FormatError::at_line(file, 1, "not a NRRD file (no 'NRRD000n' magic)");
  }
  VolumeHeader h;
  bool have_sizes = false;
  std::string encoding = "raw";
  std::optional<std::string> data_file;
  std::int64_t byte_skip = 0;
  std::size_t pos = std::min(b.find('\n'), b.size());
  pos = pos < b.size() ? pos + 1 : pos;
  std::int64_t line = 1;
  while (pos < b.size()) {
    const std::size_t end = std::min(b.find('\n', pos), b.size());
    std::string_view text = b.substr(pos, end - pos);
    pos = end < b.size() ? end + 1 : end;
    ++line;
    if (!text.empty() && text.back() == '\r') {
      text.remove_suffix(1);
    }
    if (text.empty()) {
      break; // the data follows the blank line
    }
    if (text[0] == '#' || text.find(":=") != std::string_view::npos) {
      continue;
    }
    const auto colon = text.find(": ");
    if (colon == std::string_view::npos) {
      continue;
    }
    const std::string key = ascii_lower(trim(text.substr(0, colon)));
    const std::string_view value = trim(text.substr(colon + 2));
    if (key == "sizes") {
      h.sizes.clear();
      for (const std::string_view f : split_whitespace(value)) {
        h.sizes.push_back(header_int(f, file, line, key));
      }
      have_sizes = true;
    } else if (key == "type") {
      h.bytes_per_value = nrrd_bytes(std::string(value));
    } else if (key == "encoding") {
      encoding = ascii_lower(value);
    } else if (key == "data file" || key == "datafile") {
      data_file = std::string(value);
    } else if (key == "byte skip" || key == "byteskip") {
      byte_skip = header_int(value, file, line, key);
    }
  }
  if (!have_sizes) {
    throw FormatError(file, "not a NRRD file (no 'sizes' field in the header)");
  }
  finish_counts(h, file);
  if (encoding == "raw") {
    h.min_file_bytes_per_value = double(h.bytes_per_value);
  } else if (encoding == "hex") {
    h.min_file_bytes_per_value = 2.0 * double(h.bytes_per_value);
  } else if (encoding == "txt" || encoding == "text" || encoding == "ascii") {
    h.min_file_bytes_per_value = 1.0;
  } else {
    h.min_file_bytes_per_value = 0.0; // gzip, bzip2: no bound from the file's size
  }
  if (!data_file) {
    h.data_offset = pos;
  } else if (data_file->find('%') != std::string::npos || data_file->find(' ') != std::string::npos ||
             data_file->rfind("LIST", 0) == 0) {
    h.min_file_bytes_per_value = 0.0;
  } else {
    h.data_file = file.parent_path() / *data_file;
    h.data_offset = byte_skip > 0 ? static_cast<std::uint64_t>(byte_skip) : 0;
  }
  if (!h.data_file && byte_skip > 0) {
    h.data_offset += static_cast<std::uint64_t>(byte_skip);
  }
  return h;
}

std::string read_prefix(const fs::path& file, std::size_t max_bytes) {
  std::string out;
  const std::string lower = ascii_lower(file.filename().string());
  if (ends_with(lower, ".gz")) {
    gzFile gz = gzopen(file.string().c_str(), "rb");
    if (gz == nullptr) {
      throw IoError(file.string() + ": cannot be opened");
    }
    out.resize(max_bytes);
    const int n = gzread(gz, out.data(), static_cast<unsigned>(max_bytes));
    gzclose(gz);
    out.resize(n > 0 ? std::size_t(n) : 0);
    return out;
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    throw IoError(file.string() + ": cannot be opened");
  }
  out.resize(max_bytes);
  in.read(out.data(), static_cast<std::streamsize>(max_bytes));
  out.resize(static_cast<std::size_t>(in.gcount()));
  return out;
}

} // namespace

VolumeHeader parse_volume_header(std::string_view bytes, const fs::path& file, VolumeFormat format) {
  switch (format) {
  case VolumeFormat::nifti: return parse_nifti(bytes, file);
  case VolumeFormat::metaimage: return parse_metaimage(bytes, file);
  case VolumeFormat::nrrd: return parse_nrrd(bytes, file);
  default: break;
  }
  throw InputError(file.string() + ": parse_volume_header reads NIfTI, MetaImage and NRRD only");
}

void require_volume_fits(const VolumeHeader& h, const fs::path& file,
                         std::optional<std::uint64_t> available) {
  const std::string what = "voxel values (" + dims_text(h) + ", " +
                           std::to_string(h.bytes_per_value) + " bytes each, plus 4 bytes " +
                           "per voxel read)";
  require_allocation(file, what, h.num_values, h.bytes_per_value + 4);
  if (available && h.min_file_bytes_per_value > 0.0) {
    const fs::path& data = h.data_file ? *h.data_file : file;
    require_file_holds(data, "voxel values (" + dims_text(h) + ")", h.num_values,
                       static_cast<std::uint64_t>(h.min_file_bytes_per_value), *available);
  }
}

void check_volume_file(const fs::path& path, VolumeFormat format) {
  if (format != VolumeFormat::nifti && format != VolumeFormat::metaimage &&
      format != VolumeFormat::nrrd) {
    return;
  }
  fs::path file = path;
  const std::string lower = ascii_lower(file.filename().string());
  if (format == VolumeFormat::nifti && (ends_with(lower, ".img") || ends_with(lower, ".img.gz"))) {
    std::string name = file.filename().string();
    const std::size_t cut = ends_with(lower, ".gz") ? 7 : 4;
    file = file.parent_path() / (name.substr(0, name.size() - cut) + (cut == 7 ? ".hdr.gz" : ".hdr"));
    std::error_code ec;
    if (!fs::exists(file, ec)) {
      return; // VTK reports the missing header
    }
  }
  const std::size_t limit = format == VolumeFormat::nifti ? 540 : std::size_t(1) << 20;
  const std::string head = read_prefix(file, limit);
  const VolumeHeader h = parse_volume_header(head, file, format);
  const fs::path data = h.data_file ? *h.data_file : file;
  std::optional<std::uint64_t> available;
  std::error_code ec;
  const std::string data_lower = ascii_lower(data.filename().string());
  if (!ends_with(data_lower, ".gz") && !ends_with(data_lower, ".bz2")) {
    const std::uintmax_t size = fs::file_size(data, ec);
    if (!ec) {
      available = size > h.data_offset ? std::uint64_t(size) - h.data_offset : 0;
    }
  }
  require_volume_fits(h, file, available);
}

} // namespace artimate::mesh
