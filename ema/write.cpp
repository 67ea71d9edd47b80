// The writing dispatcher: format from the extension, bytes from the per-format writer,
// then one atomic write.
#include "ema/write.h"

#include "core/error.h"
#include "core/file_io.h"

#include <string>

namespace artimate::ema {

namespace {

const char* kWritable =
    "Artimate writes ag501 (.pos), est (.ema, .est, .trk) and csv/tsv tables (.csv, .tsv)";

} // namespace

Format format_from_extension(const std::filesystem::path& file) {
  const std::string ext = lower_extension(file);
  if (ext == "pos") {
    return Format::ag501_pos;
  }
  if (ext == "ema" || ext == "est" || ext == "trk") {
    return Format::est_track;
  }
  if (ext == "csv" || ext == "tsv") {
    return Format::table;
  }
  throw InputError(file.string() + ": cannot tell the EMA format from the extension '" +
                   (ext.empty() ? std::string() : "." + ext) +
                   "'; use .pos (AG501), .ema/.est/.trk (EST track), .csv or .tsv (table), "
                   "or choose the format explicitly");
}

void write_recording(const Recording& recording, const std::filesystem::path& file,
                     const WriteOptions& options) {
  const Format format = options.format ? *options.format : format_from_extension(file);
  // All bytes are produced before the file is touched, so a failing writer leaves nothing.
  std::string bytes;
  switch (format) {
  case Format::ag501_pos:
    bytes = write_ag501(recording);
    break;
  case Format::est_track:
    bytes = write_est(recording, options.est);
    break;
  case Format::table: {
    TableWriteOptions table;
    table.separator = lower_extension(file) == "tsv" ? '\t' : ',';
    bytes = write_table(recording, table);
    break;
  }
  case Format::ag500_pos:
  case Format::ndi_tsv:
  case Format::mview_mat:
    throw InputError(file.string() + ": cannot write " + to_string(format) +
                     " files (Artimate reads AG500, NDI Wave and MVIEW files but does not write "
                     "them); " + kWritable);
  }
  write_file_atomic(file, bytes);
}

} // namespace artimate::ema
