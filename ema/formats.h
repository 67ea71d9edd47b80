#pragma once
/// \file
/// \brief Per-format EMA readers and writers. Each reader parses bytes already in memory
/// (so fuzzers and tests can call it without files) and names `file` in its errors; each
/// writer returns the bytes to write. Use `ema/read.h` / `ema/write.h` for files.

#include "ema/recording.h"

#include <filesystem>
#include <string>
#include <string_view>

namespace artimate::ema {

/// \brief The EMA file formats Artimate reads (and, where noted, writes).
enum class Format {
  ag500_pos, ///< Carstens AG500 headerless .pos (read)
  ag501_pos, ///< Carstens AG501 .pos with AG50xDATA_V00n header (read, write)
  est_track, ///< Edinburgh Speech Tools track, ASCII or binary (read, write)
  ndi_tsv,   ///< NDI Wave export, tab-separated (read)
  table,     ///< plain CSV/TSV: time, then <coil>_x,<coil>_y,<coil>_z[...] (read, write)
  mview_mat, ///< MVIEW .mat struct array, MATLAB v5 / v7.3 through libmatio (read; ema/mview.h)
};

/// "ag500", "ag501", "est", "ndi", "csv", "mview".
std::string to_string(Format format);
/// Parses the names above (also "tsv" → table, "pos" → ag501, "mat" → mview).
/// \throws InputError listing the accepted names.
Format parse_format(std::string_view name);

// ---- AG500 (ema/pos_ag500.cpp) -------------------------------------------------------
struct Ag500Options {
  int num_channels = 12;          ///< channels per frame in the file
  double sample_rate_hz = 200.0;  ///< the AG500 samples at 200 Hz
};
/// \brief Reads a headerless AG500 .pos: per frame, channels × 7 float32 LE.
/// Detects the field layout: (x, y, z, phi, theta, rms, extra) in mm and degrees, or
/// (x, y, z, ox, oy, oz, rms) with a unit orientation vector; metadata "layout" says which
/// ("angles" or "unit-vector").
/// \throws FormatError (byte offset) when the size is not a multiple of one frame, or empty.
Recording read_ag500(std::string_view bytes, const std::filesystem::path& file,
                     const Ag500Options& options = {});

// ---- AG501 (ema/pos_ag501.cpp) -------------------------------------------------------
/// \brief Reads an AG501 .pos (versions V001–V003): text header, data from the header length.
/// Header keys other than the two required are kept in metadata as "header.<key>".
Recording read_ag501(std::string_view bytes, const std::filesystem::path& file);
/// \brief AG501 V003 bytes: positions in mm, phi/theta in degrees, rms, extra.
std::string write_ag501(const Recording& recording);

// ---- EST track (ema/est_track.cpp) ---------------------------------------------------
/// Reads ASCII or binary EST track files, either byte order.
Recording read_est(std::string_view bytes, const std::filesystem::path& file);
struct EstWriteOptions {
  bool binary = true;          ///< DataType binary (float32) or ascii
  bool little_endian = true;   ///< ByteOrder 01 (little) or 10 (big), binary only
};
/// Channels written as <coil>_x, <coil>_y, <coil>_z in mm (mngu0 convention: `<coil>_px`...).
std::string write_est(const Recording& recording, const EstWriteOptions& options = {});

// ---- NDI Wave TSV (ema/ndi_tsv.cpp) --------------------------------------------------
Recording read_ndi_tsv(std::string_view bytes, const std::filesystem::path& file);

// ---- CSV/TSV table (ema/table.cpp) ---------------------------------------------------
Recording read_table(std::string_view bytes, const std::filesystem::path& file);
struct TableWriteOptions {
  char separator = ',';        ///< ',' for CSV, '\t' for TSV
};
std::string write_table(const Recording& recording, const TableWriteOptions& options = {});

} // namespace artimate::ema
