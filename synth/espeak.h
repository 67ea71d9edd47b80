#pragma once
/// \file
/// \brief Text → phones with timings + audio, through libespeak-ng (synchronous mode).
///
/// The phone names are espeak-ng's own phoneme mnemonics ("h", "@", "l", "oU", pauses "_:"
/// and "_"), which synth::phone_target() understands. Timings come from espeak's phoneme
/// events, whose audio positions are whole milliseconds; segments are contiguous and cover
/// [0, duration of the audio] exactly (a leading "_" is inserted when speech starts later).
///
/// libespeak-ng keeps synthesiser state between calls that no API resets (its pitch-flutter
/// phase), so the same text would sound slightly different on every call. speak() therefore
/// runs espeak-ng in a short-lived forked child process (POSIX) that initialises it, speaks
/// once and sends the result back through a pipe: the output depends only on the text and
/// the options (deterministic), calls are safe from several threads, and espeak-ng's own
/// stdout/stderr diagnostics go to /dev/null. Cost: espeak-ng loads its data on every call
/// (about 10–20 ms) on top of the synthesis itself.

#include "synth/simulate.h"

#include <string>
#include <string_view>
#include <vector>

namespace artimate::synth {

struct SpeakOptions {
  std::string voice = "en-us"; ///< espeak-ng voice name ("en", "en-us", "en-gb", ...)
  int rate_wpm = 175;          ///< speaking rate, words per minute, [80, 450]
  int pitch = 50;              ///< base pitch, [0, 100] (50 normal)
  int pitch_range = 50;        ///< pitch range, [0, 100] (0 monotone, 50 normal)
  int word_gap_10ms = 0;       ///< extra pause between words, units of 10 ms, [0, 100]
};

/// \brief One word of the input and when it is spoken, seconds.
struct WordSegment {
  std::string text;  ///< the word as written in the input (UTF-8)
  double start_s = 0.0;
  double end_s = 0.0;  ///< start of the next word or pause, or the end of the audio
};

/// \brief The result of speak().
struct SpokenText {
  std::vector<ema::Segment> phones;  ///< contiguous, covering [0, duration_s()]
  std::vector<WordSegment> words;         ///< in order, inside [0, duration_s()]
  std::vector<float> samples;             ///< mono audio, [-1, 1] (16-bit values / 32768)
  int sample_rate_hz = 0;                 ///< espeak-ng's output rate (22050 Hz)
  std::string voice;                      ///< the voice name that was used
  /// samples.size() / sample_rate_hz, seconds (0 when there is no audio).
  double duration_s() const {
    return sample_rate_hz > 0 ? double(samples.size()) / double(sample_rate_hz) : 0.0;
  }
};

/// \brief Speaks `text` with espeak-ng and returns its audio and its phone segmentation.
/// \param text UTF-8 text, not empty, no NUL bytes
/// \throws InputError for empty or invalid UTF-8 text, options out of range, or a voice
///         espeak-ng does not know
/// \throws IoError when espeak-ng cannot be initialised (data files missing)
/// \throws SolverError when synthesis fails inside espeak-ng
SpokenText speak(std::string_view text, const SpeakOptions& options = {});

/// \brief The version string of the linked libespeak-ng ("1.51").
std::string espeak_version();

} // namespace artimate::synth
