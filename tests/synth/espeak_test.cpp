#include "synth/espeak.h"

#include "core/error.h"
#include "synth/simulate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace artimate::synth {
namespace {

bool is_pause(const std::string& p) { return !p.empty() && p.front() == '_'; }

// Mean absolute amplitude of the audio inside [start, end) seconds.
double mean_level(const SpokenText& s, double start, double end) {
  const auto a = static_cast<std::size_t>(start * s.sample_rate_hz);
  const auto b = std::min(s.samples.size(), static_cast<std::size_t>(end * s.sample_rate_hz));
  double sum = 0.0;
  for (std::size_t i = a; i < b; ++i) {
    sum += std::abs(s.samples[i]);
  }
  return b > a ? sum / double(b - a) : 0.0;
}

void expect_contiguous_cover(const SpokenText& s) {
  ASSERT_FALSE(s.phones.empty());
  EXPECT_EQ(s.phones.front().start_s, 0.0);
  EXPECT_EQ(s.phones.back().end_s, s.duration_s());
  for (std::size_t i = 0; i < s.phones.size(); ++i) {
    EXPECT_GT(s.phones[i].end_s, s.phones[i].start_s) << i << " " << s.phones[i].label;
    if (i > 0) {
      EXPECT_EQ(s.phones[i].start_s, s.phones[i - 1].end_s) << i;
    }
    EXPECT_TRUE(synth::is_known_phone(s.phones[i].label)) << "'" << s.phones[i].label << "'";
  }
}

TEST(EspeakTest, known_sentence_gives_monotone_phones_covering_the_audio) {
  const SpokenText s = speak("Hello world.", {});
  EXPECT_EQ(s.sample_rate_hz, 22050);
  EXPECT_EQ(s.voice, "en-us");
  EXPECT_GT(s.duration_s(), 0.5);
  EXPECT_LT(s.duration_s(), 2.0);
  expect_contiguous_cover(s);
  // espeak-ng 1.51, en-us: h @ l oU w 3: l d, then pauses.
  std::vector<std::string> spoken;
  for (const auto& p : s.phones) {
    if (!is_pause(p.label)) {
      spoken.push_back(p.label);
    }
  }
  EXPECT_EQ(spoken, (std::vector<std::string>{"h", "@", "l", "oU", "w", "3:", "l", "d"}));
  EXPECT_TRUE(is_pause(s.phones.front().label));  // speech starts after a few ms
  EXPECT_TRUE(is_pause(s.phones.back().label));
  ASSERT_EQ(s.words.size(), 2u);
  EXPECT_EQ(s.words[0].text, "Hello");
  EXPECT_EQ(s.words[1].text, "world");
  EXPECT_LE(s.words[0].end_s, s.words[1].start_s);
  EXPECT_LE(s.words[1].end_s, s.duration_s());
}

TEST(EspeakTest, timing_lines_up_with_the_audio) {
  const SpokenText s = speak("Hello world.", {});
  double vowel = 0.0, pause = 0.0;
  for (const auto& p : s.phones) {
    if (p.label == "oU") {
      vowel = mean_level(s, p.start_s, p.end_s);
    }
  }
  const auto& last = s.phones.back();
  ASSERT_TRUE(is_pause(last.label));
  pause = mean_level(s, last.start_s + 0.02, last.end_s);
  // The vowel is loud; the final pause is (nearly) silent.
  EXPECT_GT(vowel, 0.02);
  EXPECT_LT(pause, 0.1 * vowel);
}

TEST(EspeakTest, is_deterministic_and_follows_the_rate) {
  const SpokenText a = speak("The juice of lemons makes fine punch.", {});
  const SpokenText b = speak("The juice of lemons makes fine punch.", {});
  EXPECT_EQ(a.samples, b.samples);
  ASSERT_EQ(a.phones.size(), b.phones.size());
  for (std::size_t i = 0; i < a.phones.size(); ++i) {
    EXPECT_EQ(a.phones[i].label, b.phones[i].label);
    EXPECT_EQ(a.phones[i].start_s, b.phones[i].start_s);
    EXPECT_EQ(a.phones[i].end_s, b.phones[i].end_s);
  }
  SpeakOptions fast;
  fast.rate_wpm = 350;
  SpeakOptions slow;
  slow.rate_wpm = 100;
  const SpokenText f = speak("The juice of lemons makes fine punch.", fast);
  const SpokenText l = speak("The juice of lemons makes fine punch.", slow);
  EXPECT_LT(f.duration_s(), a.duration_s());
  EXPECT_GT(l.duration_s(), a.duration_s());
  expect_contiguous_cover(f);
  expect_contiguous_cover(l);
  // Another voice speaks too.
  SpeakOptions gb;
  gb.voice = "en-gb";
  expect_contiguous_cover(speak("The juice of lemons makes fine punch.", gb));
  // Earlier calls leave no trace: the first result comes back bit for bit.
  EXPECT_EQ(speak("The juice of lemons makes fine punch.", {}).samples, a.samples);
}

TEST(EspeakTest, words_are_cut_from_utf8_text) {
  const SpokenText s = speak("naïve café, ok.", {});
  ASSERT_EQ(s.words.size(), 3u);
  EXPECT_EQ(s.words[0].text, "naïve");
  EXPECT_EQ(s.words[1].text, "café");
  EXPECT_EQ(s.words[2].text, "ok");
  // The comma's pause ends "café" before "ok" starts.
  EXPECT_LT(s.words[1].end_s, s.words[2].start_s);
  expect_contiguous_cover(s);
}

TEST(EspeakTest, phones_drive_simulation_with_the_audio_duration) {
  const SpokenText s = speak("The birch canoe slid on the smooth planks.", {});
  expect_contiguous_cover(s);
  synth::SimulateOptions o;
  o.sample_rate_hz = 200.0;
  const synth::CoilLayout layout = synth::standard_coil_layout();
  const ema::Recording r = synth::simulate(s.phones, layout, o);
  EXPECT_EQ(r.num_frames(), std::llround(s.duration_s() * 200.0));
  EXPECT_NEAR(r.duration_s(), s.duration_s(), 0.5 / 200.0);
  EXPECT_EQ(r.metadata().at("simulated"), "true");
  // The tongue tip moves during speech.
  const int tip = r.channel_index("TTipC");
  double lo = 1.0, hi = -1.0;
  for (std::int64_t f = 0; f < r.num_frames(); ++f) {
    lo = std::min(lo, r.position(f, tip).z());
    hi = std::max(hi, r.position(f, tip).z());
  }
  EXPECT_GT(hi - lo, 0.005);
}

TEST(EspeakTest, rejects_bad_input) {
  const std::string bad_utf8 = "caf\xC3";
  EXPECT_THROW(speak("", {}), InputError);
  EXPECT_THROW(speak(bad_utf8, {}), InputError);
  EXPECT_EQ(bad_utf8, "caf\xC3");
  EXPECT_THROW(speak(std::string("a\0b", 3), {}), InputError);
  SpeakOptions o;
  o.voice = "no-such-voice";
  try {
    speak("hello", o);
    ADD_FAILURE() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-voice"), std::string::npos);
  }
  o = {};
  o.rate_wpm = 10;
  EXPECT_THROW(speak("hello", o), InputError);
  o = {};
  o.pitch = 101;
  EXPECT_THROW(speak("hello", o), InputError);
  o = {};
  o.voice.clear();
  EXPECT_THROW(speak("hello", o), InputError);
  // A failed call leaves the synthesiser usable.
  expect_contiguous_cover(speak("hello", {}));
  EXPECT_FALSE(espeak_version().empty());
}

} // namespace
} // namespace artimate::synth
