#pragma once
/// \file
/// \brief MVIEW `.mat` sessions (Haskins HPRC, USC-TIMIT, mngu0's MATLAB releases): a MATLAB
/// struct array with one element per sensor, fields NAME (char), SRATE (Hz) and SIGNAL
/// (N×3 positions in mm for the coils — TT, TB, TD, UL, LL, JAW, ...; N×1 samples for the
/// AUDIO channel, typically at 22,050 Hz), read through libmatio: MATLAB v5 and, when matio
/// was built with HDF5 (Debian's is), v7.3.
///
/// The coils become a Recording (metres; NaN rows are missing samples); the audio channel is
/// kept apart (MviewSession::audio), for the bundle's audio.wav. Coils with 2 columns are
/// 2-D (z = 0, metadata "dimensions" = 2); columns past the third are ignored and counted in
/// metadata "mview.ignored_columns". All coils must share one rate.

#include "ema/recording.h"

#include <filesystem>
#include <string_view>
#include <vector>

namespace artimate::ema {

/// \brief An MVIEW session: the coil recording and the audio channel, if any.
struct MviewSession {
  Recording recording;         ///< metadata "format" = "mview", "mview.variable", ...
  std::vector<float> audio;    ///< the AUDIO channel's samples as stored (empty: none)
  double audio_rate_hz = 0.0;  ///< its SRATE
};

/// \brief Whether `head` (a file's first bytes) opens a MATLAB MAT-file: v5 ("MATLAB 5.0
/// MAT-file" text header) or v7.3 (HDF5 with the same text in its 512-byte user block).
bool is_mat_file(std::string_view head);

/// \brief Whether libmatio was available at build time (otherwise read_mview throws).
bool has_mview_support();

/// \brief Reads an MVIEW .mat file: the first struct array variable with fields NAME, SRATE
/// and SIGNAL.
/// \throws IoError if the file cannot be opened; FormatError naming the file and the
///         variable, sensor index or field when it is not an MVIEW struct array (no such
///         variable, a NAME that is not text, a SRATE that is not a positive number, a
///         SIGNAL that is not a numeric N×k matrix, coils at different rates, no coil), or
///         when Artimate was built without libmatio
MviewSession read_mview(const std::filesystem::path& file);

/// \brief The same on bytes in memory (written to a temporary file for libmatio).
MviewSession read_mview_bytes(std::string_view bytes, const std::filesystem::path& file);

} // namespace artimate::ema
