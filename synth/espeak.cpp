#include "synth/espeak.h"

#include "core/error.h"
#include "core/text.h"

#include <espeak-ng/speak_lib.h>

#include <fcntl.h>
#include <signal.h>
#include <strings.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>

namespace artimate::synth {

namespace {

// Why a child process per call: libespeak-ng keeps synthesiser state that no API resets
// (e.g. the pitch-flutter phase, a function-local static in its wave generator), so in one
// process the same text gives slightly different audio and timings on every call. A forked
// child that initialises espeak-ng, speaks once and exits makes speak() depend only on its
// arguments. It also keeps espeak-ng's stderr diagnostics and any exit() out of the caller.
// The parent never touches espeak-ng's state; fork() is cheap (copy-on-write) next to the
// ~10 ms espeak-ng needs to load its data.

struct PhoneEvent {
  std::string name;
  std::int32_t ms = 0;
};
struct WordEvent {
  std::int32_t char_position = 0;  // 1-based character index into the text
  std::int32_t char_length = 0;
  std::int32_t ms = 0;
};

struct Collector {
  std::vector<short> samples;
  std::vector<PhoneEvent> phones;
  std::vector<WordEvent> words;
};

// The synth callback has no user pointer of its own; the child has one collector.
Collector* g_collector = nullptr;

int on_synth(short* wav, int count, espeak_EVENT* events) {
  Collector* c = g_collector;
  if (c == nullptr) {
    return 1;  // abort: nobody is listening
  }
  if (wav != nullptr && count > 0) {
    c->samples.insert(c->samples.end(), wav, wav + count);
  }
  for (espeak_EVENT* e = events; e != nullptr && e->type != espeakEVENT_LIST_TERMINATED; ++e) {
    if (e->type == espeakEVENT_PHONEME) {
      // id.string is NUL-terminated unless the name fills all 8 bytes.
      const char* s = e->id.string;
      c->phones.push_back({std::string(s, strnlen(s, sizeof(e->id.string))), e->audio_position});
    } else if (e->type == espeakEVENT_WORD && e->length > 0) {  // clause ends send length 0
      c->words.push_back({e->text_position, e->length, e->audio_position});
    }
  }
  return 0;
}

// Outcome codes sent from the child.
enum Status : std::int32_t { kOk = 0, kInput = 1, kIo = 2, kSolver = 3 };

struct ChildResult {
  Status status = kSolver;
  std::string message;
  std::int32_t rate = 0;
  Collector data;
};

// --- a minimal binary encoding for the pipe (same machine, so native byte order) ---------

template <typename T> void put(std::string& out, T v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}
void put_string(std::string& out, const std::string& s) {
  put<std::uint32_t>(out, std::uint32_t(s.size()));
  out += s;
}

class Reader {
public:
  explicit Reader(const std::string& b) : b_(b) {}
  template <typename T> T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, b_.data() + at_, sizeof v);
    at_ += sizeof v;
    return v;
  }
  std::string get_string() {
    const auto n = get<std::uint32_t>();
    need(n);
    std::string s = b_.substr(at_, n);
    at_ += n;
    return s;
  }
  void get_bytes(void* dst, std::size_t n) {
    need(n);
    std::memcpy(dst, b_.data() + at_, n);
    at_ += n;
  }

private:
  void need(std::size_t n) const {
    if (b_.size() - at_ < n) {
      throw SolverError("espeak-ng: the synthesis process returned truncated data");
    }
  }
  const std::string& b_;
  std::size_t at_ = 0;
};

std::string encode(const ChildResult& r) {
  std::string out;
  put<std::int32_t>(out, r.status);
  put_string(out, r.message);
  put<std::int32_t>(out, r.rate);
  put<std::uint64_t>(out, r.data.samples.size());
  out.append(reinterpret_cast<const char*>(r.data.samples.data()),
             r.data.samples.size() * sizeof(short));
  put<std::uint32_t>(out, std::uint32_t(r.data.phones.size()));
  for (const auto& p : r.data.phones) {
    put<std::int32_t>(out, p.ms);
    put_string(out, p.name);
  }
  put<std::uint32_t>(out, std::uint32_t(r.data.words.size()));
  for (const auto& w : r.data.words) {
    put<std::int32_t>(out, w.char_position);
    put<std::int32_t>(out, w.char_length);
    put<std::int32_t>(out, w.ms);
  }
  return out;
}

ChildResult decode(const std::string& bytes) {
  Reader in(bytes);
  ChildResult r;
  r.status = Status(in.get<std::int32_t>());
  r.message = in.get_string();
  r.rate = in.get<std::int32_t>();
  const auto n = in.get<std::uint64_t>();
  if (n > bytes.size()) {
    throw SolverError("espeak-ng: the synthesis process returned a corrupt sample count");
  }
  r.data.samples.resize(std::size_t(n));
  in.get_bytes(r.data.samples.data(), std::size_t(n) * sizeof(short));
  const auto np = in.get<std::uint32_t>();
  for (std::uint32_t i = 0; i < np; ++i) {
    PhoneEvent p;
    p.ms = in.get<std::int32_t>();
    p.name = in.get_string();
    r.data.phones.push_back(std::move(p));
  }
  const auto nw = in.get<std::uint32_t>();
  for (std::uint32_t i = 0; i < nw; ++i) {
    WordEvent w;
    w.char_position = in.get<std::int32_t>();
    w.char_length = in.get<std::int32_t>();
    w.ms = in.get<std::int32_t>();
    r.data.words.push_back(w);
  }
  return r;
}

// --- the child's work ----------------------------------------------------------------------

bool set_parameter(espeak_PARAMETER p, int value) {
  return espeak_SetParameter(p, value, 0) == EE_OK;
}

ChildResult synthesise(const std::string& text, const SpeakOptions& options) {
  ChildResult r;
  // DONT_EXIT: without it espeak-ng calls exit() when its data folder is missing.
  r.rate = espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, nullptr,
                             espeakINITIALIZE_PHONEME_EVENTS | espeakINITIALIZE_DONT_EXIT);
  if (r.rate <= 0) {
    r.status = kIo;
    r.message = "espeak-ng: initialisation failed (are the espeak-ng-data files installed, "
                "or ESPEAK_DATA_PATH set?)";
    return r;
  }
  espeak_SetSynthCallback(on_synth);
  espeak_ERROR v = espeak_SetVoiceByName(options.voice.c_str());
  if (v == EE_NOT_FOUND) {
    // Language tags such as "en-gb" are not file names; select by language as the espeak-ng
    // command line does, but only accept a voice whose first language is the one asked for
    // (selection by properties otherwise falls back to any prefix match, e.g. "no-x" → nb).
    espeak_VOICE spec;
    std::memset(&spec, 0, sizeof spec);
    spec.languages = options.voice.c_str();
    if (espeak_SetVoiceByProperties(&spec) == EE_OK) {
      const espeak_VOICE* current = espeak_GetCurrentVoice();
      const char* langs = current != nullptr ? current->languages : nullptr;
      if (langs != nullptr && langs[0] != 0 && strcasecmp(langs + 1, options.voice.c_str()) == 0) {
        v = EE_OK;
      }
    }
  }
  if (v == EE_NOT_FOUND) {
    r.status = kInput;
    r.message = "speak: espeak-ng has no voice '" + options.voice +
                "' (e.g. \"en\", \"en-us\", \"en-gb\"; `espeak-ng --voices` lists them)";
    return r;
  }
  if (v != EE_OK) {
    r.status = kSolver;
    r.message = "espeak-ng: cannot load voice '" + options.voice + "'";
    return r;
  }
  if (!set_parameter(espeakRATE, options.rate_wpm) || !set_parameter(espeakVOLUME, 100) ||
      !set_parameter(espeakPITCH, options.pitch) ||
      !set_parameter(espeakRANGE, options.pitch_range) ||
      !set_parameter(espeakWORDGAP, options.word_gap_10ms)) {
    r.status = kSolver;
    r.message = "espeak-ng: cannot set the rate, volume, pitch, range or word gap";
    return r;
  }
  // espeak-ng 1.51 reports EE_INTERNAL_ERROR for these two although it applies them, so
  // their status is not checked (both are the defaults anyway).
  espeak_SetParameter(espeakPUNCTUATION, espeakPUNCT_NONE, 0);
  espeak_SetParameter(espeakCAPITALS, 0, 0);

  g_collector = &r.data;
  const espeak_ERROR s = espeak_Synth(text.c_str(), text.size() + 1, 0, POS_CHARACTER, 0,
                                      espeakCHARS_UTF8, nullptr, nullptr);
  g_collector = nullptr;
  if (s != EE_OK) {
    r.status = kSolver;
    r.message = "espeak-ng: synthesis failed (error " + std::to_string(int(s)) + ")";
    return r;
  }
  r.status = kOk;
  return r;
}

bool write_all(int fd, const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) {
      continue;
    }
    if (n <= 0) {
      return false;
    }
    done += std::size_t(n);
  }
  return true;
}

[[noreturn]] void child_main(int fd, const std::string& text, const SpeakOptions& options) {
  ::signal(SIGPIPE, SIG_IGN);
  const int null_fd = ::open("/dev/null", O_WRONLY);
  if (null_fd >= 0) {
    ::dup2(null_fd, STDOUT_FILENO);  // espeak-ng's own diagnostics go nowhere
    ::dup2(null_fd, STDERR_FILENO);
  }
  ChildResult r;
  try {
    r = synthesise(text, options);
  } catch (const std::exception& e) {
    r = ChildResult{};
    r.status = kSolver;
    r.message = std::string("espeak-ng: ") + e.what();
  }
  const bool ok = write_all(fd, encode(r));
  ::_exit(ok ? 0 : 3);  // no atexit handlers or static destructors of the parent's copy
}

ChildResult run_child(const std::string& text, const SpeakOptions& options) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    throw IoError(std::string("espeak-ng: cannot create a pipe: ") + std::strerror(errno));
  }
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int err = errno;
    ::close(fds[0]);
    ::close(fds[1]);
    throw IoError(std::string("espeak-ng: cannot start the synthesis process: ") +
                  std::strerror(err));
  }
  if (pid == 0) {
    ::close(fds[0]);
    child_main(fds[1], text, options);
  }
  ::close(fds[1]);
  std::string bytes;
  char buffer[1 << 16];
  int read_errno = 0;
  while (true) {
    const ssize_t n = ::read(fds[0], buffer, sizeof buffer);
    if (n > 0) {
      bytes.append(buffer, std::size_t(n));
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      read_errno = n < 0 ? errno : 0;
      break;
    }
  }
  ::close(fds[0]);
  int wstatus = 0;
  while (::waitpid(pid, &wstatus, 0) < 0 && errno == EINTR) {
  }
  if (WIFSIGNALED(wstatus)) {
    throw SolverError("espeak-ng: the synthesis process died of signal " +
                      std::to_string(WTERMSIG(wstatus)));
  }
  if (read_errno != 0 || !WIFEXITED(wstatus) || WEXITSTATUS(wstatus) != 0) {
    throw SolverError("espeak-ng: the synthesis process failed (exit status " +
                      std::to_string(WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : -1) + ")");
  }
  return decode(bytes);
}

void check_option(const char* what, int value, int lo, int hi) {
  if (value < lo || value > hi) {
    throw InputError("speak: " + std::string(what) + " is " + std::to_string(value) +
                     "; expected a value in [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "]");
  }
}

// Byte offset of the 1-based character index `chars` in UTF-8 text (clamped to the end).
std::size_t byte_of_char(std::string_view text, int chars) {
  std::size_t i = 0;
  int n = 1;
  while (i < text.size() && n < chars) {
    ++i;
    while (i < text.size() && (static_cast<unsigned char>(text[i]) & 0xC0) == 0x80) {
      ++i;  // continuation byte
    }
    ++n;
  }
  return i;
}

bool is_pause(const std::string& phone) { return !phone.empty() && phone.front() == '_'; }

} // namespace

std::string espeak_version() {
  // espeak_Info only reports the version; it does not initialise anything.
  const char* v = espeak_Info(nullptr);
  return v != nullptr ? std::string(v) : std::string();
}

SpokenText speak(std::string_view text, const SpeakOptions& options) {
  if (text.empty()) {
    throw InputError("speak: the text is empty");
  }
  if (text.find('\0') != std::string_view::npos) {
    throw InputError("speak: the text contains a NUL byte at offset " +
                     std::to_string(text.find('\0')));
  }
  if (const auto bad = find_invalid_utf8(text)) {
    throw InputError("speak: the text is not valid UTF-8 (byte offset " + std::to_string(*bad) +
                     ")");
  }
  if (options.voice.empty()) {
    throw InputError("speak: no voice given (e.g. \"en-us\")");
  }
  check_option("rate_wpm", options.rate_wpm, 80, 450);
  check_option("pitch", options.pitch, 0, 100);
  check_option("pitch_range", options.pitch_range, 0, 100);
  check_option("word_gap_10ms", options.word_gap_10ms, 0, 100);

  ChildResult result = run_child(std::string(text), options);
  switch (result.status) {
  case kOk: break;
  case kInput: throw InputError(result.message);
  case kIo: throw IoError(result.message);
  default: throw SolverError(result.message);
  }
  const int rate = result.rate;
  Collector& collector = result.data;

  SpokenText out;
  out.sample_rate_hz = rate;
  out.voice = options.voice;
  out.samples.resize(collector.samples.size());
  std::transform(collector.samples.begin(), collector.samples.end(), out.samples.begin(),
                 [](short s) { return float(s) / 32768.0f; });
  const double duration = out.duration_s();
  if (out.samples.empty()) {
    return out;
  }

  // Phones: each lasts until the next one starts; the last one until the end of the audio.
  // Event times are whole milliseconds, clamped into the audio.
  auto seconds = [&](int ms) { return std::clamp(double(ms) * 1e-3, 0.0, duration); };
  std::vector<std::pair<std::string, double>> starts;
  starts.reserve(collector.phones.size() + 1);
  for (const PhoneEvent& e : collector.phones) {
    if (starts.empty() && seconds(e.ms) > 0.0) {
      starts.emplace_back("_", 0.0);  // silence before the first phone
    }
    const double previous = starts.empty() ? 0.0 : starts.back().second;
    starts.emplace_back(e.name, std::max(seconds(e.ms), previous));  // keep times monotone
  }
  if (starts.empty()) {
    starts.emplace_back("_", 0.0);
  }
  std::vector<ema::Segment>& phones = out.phones;
  phones.reserve(starts.size());
  for (std::size_t i = 0; i < starts.size(); ++i) {
    const double start = i == 0 ? 0.0 : starts[i].second;
    const double end = i + 1 < starts.size() ? starts[i + 1].second : duration;
    if (end > start) {  // an event superseded by one at the same time has no length
      phones.push_back({start, end, starts[i].first});
    }
  }
  // A final sliver shorter than a millisecond (the event clock's resolution) joins its
  // predecessor.
  if (phones.size() >= 2 && phones.back().end_s - phones.back().start_s < 1e-3) {
    phones[phones.size() - 2].end_s = duration;
    phones.pop_back();
  }

  // Words: from their event to the next word or the next pause, whichever comes first.
  for (std::size_t i = 0; i < collector.words.size(); ++i) {
    const WordEvent& w = collector.words[i];
    const std::size_t b0 = byte_of_char(text, w.char_position);
    const std::size_t b1 = byte_of_char(text, w.char_position + w.char_length);
    WordSegment seg;
    seg.text = std::string(text.substr(b0, b1 - b0));
    seg.start_s = seconds(w.ms);
    seg.end_s = i + 1 < collector.words.size() ? seconds(collector.words[i + 1].ms) : duration;
    for (const auto& p : phones) {
      if (is_pause(p.label) && p.start_s > seg.start_s && p.start_s < seg.end_s) {
        seg.end_s = p.start_s;
        break;
      }
    }
    seg.end_s = std::max(seg.end_s, seg.start_s);
    out.words.push_back(std::move(seg));
  }
  return out;
}

} // namespace artimate::synth
