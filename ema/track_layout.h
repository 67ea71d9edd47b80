#pragma once
/// \file
/// \brief Helpers shared by the column-oriented readers (EST track, NDI Wave TSV, CSV/TSV
/// table): grouping named columns into coils, unit suffixes in column names, and fitting a
/// uniform frame grid to a column of time stamps.
///
/// These are building blocks for `ema/formats.h` readers, not a user-facing API; errors are
/// reported through a callback so that each reader can name its own place (line or byte).

#include "ema/recording.h"

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace artimate::ema {

/// \brief What one column carries for its coil.
enum class CoilField { px, py, pz, ox, oy, oz, rms, phi, theta, extra };

/// \brief Splits "<coil>_<suffix>" into the coil name and the field.
///
/// Suffixes, matched case-insensitively: `_x _y _z` and `_px _py _pz` (position),
/// `_ox _oy _oz` (orientation unit vector), `_rms` (Carstens RMS), and the Carstens fields
/// `_phi _theta` (orientation angles, degrees) and `_extra` that m2ci-msp's artk writes
/// (`Ch1_X, Ch1_Y, Ch1_Z, Ch1_phi, Ch1_theta, Ch1_RMS, Ch1_Extra`).
/// \return nullopt when the name has none of these suffixes or the coil part is empty.
std::optional<std::pair<std::string, CoilField>> split_coil_column(std::string_view name);

/// \brief The columns of one coil; -1 where absent.
struct CoilColumns {
  std::string name;                            ///< coil name, the column name without suffix
  std::array<int, 3> position{{-1, -1, -1}};   ///< x, y, z columns
  std::array<int, 3> orientation{{-1, -1, -1}};///< ox, oy, oz columns
  int rms = -1;                                ///< RMS column
  std::array<int, 2> angles{{-1, -1}};         ///< phi, theta columns (degrees)
  int extra = -1;                              ///< Carstens extra column
};

/// \brief Columns grouped into coils.
struct CoilLayout {
  std::vector<CoilColumns> coils;        ///< in order of first appearance
  std::array<bool, 3> axes{{false, false, false}}; ///< position axes present (same for all coils)
  int dimensions = 3;                    ///< 3, or 2 when one position axis is absent
  bool has_orientation = false;          ///< some coil has _ox/_oy/_oz
  bool has_rms = false;                  ///< some coil has _rms
  bool has_angles = false;               ///< some coil has _phi and _theta (orientation)
  bool has_extra = false;                ///< some coil has _extra
  bool has_p_suffix = false;             ///< positions were named _px/_py/_pz (mngu0 style)
};

/// Called with a column index (or -1 for "the header as a whole") and a message; must throw.
using ColumnFailure = std::function<void(int column, const std::string& message)>;

/// \brief Groups column names into coils.
///
/// Empty names are skipped (dropped channels). Every other name must split with
/// `split_coil_column`; each coil needs at least two position axes, and all coils the same
/// ones; orientation, when present for a coil, needs all three components (or both angles).
/// \param allow_carstens accept `_phi`, `_theta` and `_extra` (readers that convert them);
///        otherwise they are unknown names
/// \param fail reports unknown names, duplicates, incomplete coils and "no coils at all"
CoilLayout group_coil_columns(const std::vector<std::string>& names, const ColumnFailure& fail,
                              bool allow_carstens = false);

/// \brief Splits a trailing unit in brackets off a column name: "TT_x[mm]" → ("TT_x", "mm"),
/// "time [s]" → ("time", "s"); a name without brackets gives an empty unit.
/// \return nullopt for a malformed bracket (no closing bracket, or text after it).
std::optional<std::pair<std::string, std::string>> split_unit(std::string_view name);

/// \brief A uniform frame grid fitted to per-row time stamps.
struct TimeGrid {
  double sample_rate_hz = 0.0;            ///< frames per second
  double time_origin_s = 0.0;             ///< time of frame 0: the first row's time
  std::vector<std::int64_t> frame_of_row; ///< frame index of each row, increasing
  std::int64_t num_frames = 0;            ///< last row's frame + 1
  std::int64_t inserted_frames = 0;       ///< frames no row maps to (dropped samples)
};

struct TimeGridOptions {
  /// EqualSpace tracks: rate from the first step alone, row i is frame i.
  bool first_step_only = false;
  /// Otherwise: a step of about k typical (median) steps leaves k - 1 empty frames; the rate
  /// is the least-squares slope of frame index against time over all rows.
  bool fill_gaps = true;
};

/// Called with a row index and a message; must throw.
using RowFailure = std::function<void(std::size_t row, const std::string& message)>;

/// \brief Fits a uniform grid to time stamps (seconds).
///
/// The rate is snapped to the shortest decimal (up to 3 decimals, in Hz) consistent with the
/// time stamps' storage resolution, so that 200 Hz stored as float32 times reads as 200, not
/// 199.99999.
/// \param times one time per row, seconds
/// \param resolution per row, how coarsely the time was stored (half a unit in the last
///        place), seconds; empty means "exact to double precision"
/// \param fail reports fewer than 2 rows, non-finite or non-increasing times, absurd gaps
TimeGrid fit_time_grid(const std::vector<double>& times, const std::vector<double>& resolution,
                       const TimeGridOptions& options, const RowFailure& fail);

/// \brief Storage resolution of decimal time stamps written with a fixed number of decimals
/// ("%f"): half a unit in the last place when every field has the same number of decimals,
/// else 0 (shortest round-trip text, exact).
double fixed_decimal_resolution(const std::vector<std::string_view>& fields);

/// Half a float32 ulp at |t| (upper bound): |t| · 2^-24.
double float32_resolution(double t);

/// \brief Preconditions of the column writers (EST, table): at least one channel, at least
/// 2 frames (the readers derive the rate from the time column), channel names non-empty,
/// unique, without leading or trailing spaces, control characters (tabs included) or the
/// characters in `forbidden`. Inner spaces are allowed ("Sensor 1").
/// \param writer the function name, for the message
/// \throws InputError naming the offending channel
void check_column_writable(const Recording& recording, std::string_view writer,
                           std::string_view forbidden);

/// Shortest text that reads back as the same double.
std::string format_double(double v);

} // namespace artimate::ema
