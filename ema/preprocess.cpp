#include "ema/preprocess.h"

#include "core/error.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace artimate::ema {

PreprocessResult preprocess(Recording recording, const PreprocessOptions& options,
                            const ProgressCallback& progress) {
  // Cheap checks first, so a bad option fails before any work.
  if (!options.reference_coils.empty()) {
    if (options.reference_coils.size() < 3) {
      throw InputError("head correction needs at least 3 reference coils, got " +
                       std::to_string(options.reference_coils.size()));
    }
    for (const std::string& c : options.reference_coils) {
      recording.channel_index(c); // throws listing the channels
    }
  }
  if (options.smooth_hz < 0.0 || !std::isfinite(options.smooth_hz)) {
    throw InputError("smoothing cutoff " + std::to_string(options.smooth_hz) +
                     " Hz (expected 0 for off, or a cutoff in Hz)");
  }
  if (options.resample_hz < 0.0 || !std::isfinite(options.resample_hz)) {
    throw InputError("resampling rate " + std::to_string(options.resample_hz) +
                     " Hz (expected 0 to keep the rate, or a rate in Hz)");
  }

  PreprocessResult out;
  PreprocessReport& r = out.report;
  r.num_frames_in = recording.num_frames();
  r.rate_hz_in = recording.sample_rate_hz();
  r.channel_names = recording.channel_names();

  report(progress, "bad samples", 0.0);
  if (options.bad_samples) {
    BadSampleReport marked = mark_bad_samples(std::move(recording), *options.bad_samples);
    r.bad_samples = PreprocessReport::BadSamples{marked.total.invalid, marked.rms_checked};
    recording = std::move(marked.recording);
  }
  std::optional<Recording> measured;
  if (options.keep_measured) {
    measured = recording; // as measured: bad samples marked, nothing repaired
  }

  report(progress, "repairing gaps", 0.2);
  if (options.repair) {
    RepairResult repaired = repair_gaps(std::move(recording), *options.repair);
    PreprocessReport::Repair rep;
    rep.interpolate = options.repair->interpolate;
    rep.max_gap_s = options.repair->max_gap_s;
    rep.max_gap_frames = repaired.max_gap_frames;
    rep.total = repaired.total;
    for (const Gap& g : repaired.gaps) {
      if (!g.is_repaired()) {
        rep.unrepaired.push_back(g);
      }
    }
    r.repair = std::move(rep);
    recording = std::move(repaired.recording);
  }

  if (!options.reference_coils.empty()) {
    report(progress, "head correction", 0.4);
    HeadCorrection corrected = head_correct(std::move(recording), options.reference_coils, options.head);
    PreprocessReport::HeadCorrection hc;
    hc.reference_coils = options.reference_coils;
    hc.reference = options.head.reference;
    hc.reference_frame = options.head.reference_frame;
    hc.max_residual_m = corrected.max_residual_m;
    for (const double rms : corrected.residual_rms_m) {
      if (std::isfinite(rms)) {
        hc.max_rms_residual_m = std::max(hc.max_rms_residual_m, rms);
      }
    }
    hc.frames_too_few_reference = corrected.num_too_few_reference;
    hc.frames_degenerate = corrected.num_degenerate;
    r.head_correction = std::move(hc);
    recording = std::move(corrected.recording);
    if (measured) {
      measured = head_correct(std::move(*measured), options.reference_coils, options.head).recording;
    }
  }

  if (options.smooth_hz > 0.0) {
    report(progress, "smoothing", 0.6);
    SmoothResult s = smooth(std::move(recording), options.smooth_hz, options.smooth);
    r.smoothing = PreprocessReport::Smoothing{options.smooth_hz, s.filter.order, s.num_runs,
                                              static_cast<std::int64_t>(s.short_runs.size()),
                                              s.num_invalidated};
    recording = std::move(s.recording);
  }

  if (options.resample_hz > 0.0 && options.resample_hz != recording.sample_rate_hz()) {
    report(progress, "resampling", 0.8);
    const double from = recording.sample_rate_hz();
    ResampleResult rs = resample(std::move(recording), options.resample_hz, options.resample);
    recording = std::move(rs.recording);
    r.resampling = PreprocessReport::Resampling{from, options.resample_hz, rs.anti_alias_cutoff_hz,
                                                recording.num_frames()};
    if (measured) {
      measured = resample(std::move(*measured), options.resample_hz, options.resample).recording;
    }
  }
  report(progress, "preprocessed", 1.0);
  out.recording = std::move(recording);
  out.measured = std::move(measured);
  return out;
}

} // namespace artimate::ema
