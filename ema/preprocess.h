#pragma once
/// \file
/// \brief The EMA preprocessing chain, one for every caller (`artimate compile`, `artimate
/// ema convert`, the Python API): bad samples → gap repair → head correction → zero-phase
/// smoothing → resampling, each step optional, with one typed report.
///
/// The order is fixed: repair works in the device frame where gaps are real gaps; head
/// correction needs the reference coils at full rate; the low-pass precedes resampling so
/// the resampler's anti-alias filter is not the only smoothing. With `keep_measured`, a
/// second recording is carried alongside: the samples as measured (bad samples marked, no
/// repair, no smoothing) through the same head correction and resampling, so a caller can
/// compare a model with what the sensors really reported.

#include "core/progress.h"
#include "ema/filter.h"
#include "ema/head_correct.h"
#include "ema/recording.h"
#include "ema/repair.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace artimate::ema {

struct PreprocessOptions {
  /// Mark bad samples (non-finite positions, RMS over max_rms, bad NDI status); nullopt:
  /// leave the validity mask as read.
  std::optional<BadSampleOptions> bad_samples = BadSampleOptions{};
  /// Find gaps, and fill the short ones when `repair->interpolate`; nullopt: skip (gaps are
  /// neither reported nor set to NaN).
  std::optional<RepairOptions> repair = RepairOptions{};
  /// Head correction against these reference coils (at least 3); empty: none.
  std::vector<std::string> reference_coils;
  HeadCorrectOptions head;      ///< where the reference layout comes from
  double smooth_hz = 0.0;       ///< zero-phase Butterworth low-pass cutoff, Hz; 0 = off
  SmoothOptions smooth;         ///< its order and padding
  double resample_hz = 0.0;     ///< new frame rate, Hz; 0 or the recording's rate = keep
  ResampleOptions resample;     ///< anti-alias filter of the resampler
  bool keep_measured = false;   ///< also return PreprocessResult::measured
};

/// \brief What each step did; a step that did not run is nullopt.
struct PreprocessReport {
  std::int64_t num_frames_in = 0;
  double rate_hz_in = 0.0;
  std::vector<std::string> channel_names; ///< of the recording (Gap::channel indexes it)
  struct BadSamples {
    std::int64_t invalid = 0;  ///< samples invalid after marking (all channels)
    bool rms_checked = false;  ///< max_rms was applied to RMS values
  };
  std::optional<BadSamples> bad_samples;
  struct Repair {
    bool interpolate = false;          ///< short gaps were filled
    double max_gap_s = 0.0;
    std::int64_t max_gap_frames = 0;   ///< the longest fillable gap as used, frames
    RepairCounts total;                ///< gaps, repaired gaps, repaired/unrepaired samples
    std::vector<Gap> unrepaired;       ///< gaps left (too long, at an end), by channel then time
  };
  std::optional<Repair> repair;
  struct HeadCorrection {
    std::vector<std::string> reference_coils;
    HeadReference reference = HeadReference::mean;
    std::int64_t reference_frame = 0;  ///< with HeadReference::frame
    double max_residual_m = 0.0;       ///< largest reference-coil residual of a fitted frame
    double max_rms_residual_m = 0.0;   ///< largest per-frame RMS residual
    std::int64_t frames_too_few_reference = 0;
    std::int64_t frames_degenerate = 0;
    std::int64_t frames_without_fit() const { return frames_too_few_reference + frames_degenerate; }
  };
  std::optional<HeadCorrection> head_correction;
  struct Smoothing {
    double cutoff_hz = 0.0;
    int order = 0;                     ///< one pass; filtfilt doubles the attenuation
    std::int64_t runs = 0;             ///< valid runs filtered
    std::int64_t short_runs = 0;
    std::int64_t invalidated_samples = 0;
  };
  std::optional<Smoothing> smoothing;
  struct Resampling {
    double from_hz = 0.0, to_hz = 0.0;
    double anti_alias_cutoff_hz = 0.0; ///< 0: no anti-alias filter (rate went up)
    std::int64_t num_frames = 0;
  };
  std::optional<Resampling> resampling;
};

struct PreprocessResult {
  Recording recording;                ///< preprocessed
  std::optional<Recording> measured;  ///< with keep_measured: as measured, same frame and grid
  PreprocessReport report;            ///< callers word their own warnings from it
};

/// \brief Runs the chain on `recording` (positions in metres; taken by value).
/// \throws InputError as the steps do (unknown or too few reference coils naming the
///         channels, a cutoff at or above Nyquist, a bad rate), before anything else runs
///         where the check is cheap (reference coils, rates)
PreprocessResult preprocess(Recording recording, const PreprocessOptions& options = {},
                            const ProgressCallback& progress = {});

} // namespace artimate::ema
