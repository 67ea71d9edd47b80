#include "viz/viewer.h"

#include "core/error.h"
#include "viz/render_detail.h"

#include <vtkActor.h>
#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkNew.h>
#include <vtkObjectFactory.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkTextActor.h>

#include <dlfcn.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <thread>

namespace artimate::viz {

namespace {

using Clock = std::chrono::steady_clock;

// ---- Audio through ALSA, loaded at run time ---------------------------------------------
// Loading libasound with dlopen keeps it an optional run-time dependency: machines without
// it (or without a sound card, like CI) still build and run the viewer, silently.

extern "C" void alsa_quiet_handler(const char*, int, const char*, int, const char*, ...) {}

class AlsaPlayer {
public:
  // Returns null and sets `note` when no device can be opened.
  static std::unique_ptr<AlsaPlayer> open(int rate, int channels, std::string& note) {
    void* lib = dlopen("libasound.so.2", RTLD_NOW | RTLD_LOCAL);
    if (lib == nullptr) {
      note = "no audio device (libasound.so.2 not found): playing without sound";
      return nullptr;
    }
    std::unique_ptr<AlsaPlayer> p(new AlsaPlayer());
    p->lib_ = lib;
    bool ok = true;
    auto sym = [&](const char* name) {
      void* s = dlsym(lib, name);
      ok = ok && s != nullptr;
      return s;
    };
    p->open_ = reinterpret_cast<int (*)(void**, const char*, int, int)>(sym("snd_pcm_open"));
    p->set_params_ = reinterpret_cast<int (*)(void*, int, int, unsigned, unsigned, int, unsigned)>(
        sym("snd_pcm_set_params"));
    p->writei_ = reinterpret_cast<long (*)(void*, const void*, unsigned long)>(sym("snd_pcm_writei"));
    p->drop_ = reinterpret_cast<int (*)(void*)>(sym("snd_pcm_drop"));
    p->prepare_ = reinterpret_cast<int (*)(void*)>(sym("snd_pcm_prepare"));
    p->close_ = reinterpret_cast<int (*)(void*)>(sym("snd_pcm_close"));
    p->recover_ = reinterpret_cast<int (*)(void*, int, int)>(sym("snd_pcm_recover"));
    p->strerror_ = reinterpret_cast<const char* (*)(int)>(sym("snd_strerror"));
    auto* set_handler = reinterpret_cast<int (*)(void*)>(sym("snd_lib_error_set_handler"));
    if (!ok) {
      note = "no audio device (libasound.so.2 lacks the PCM API): playing without sound";
      return nullptr;
    }
    set_handler(reinterpret_cast<void*>(&alsa_quiet_handler)); // ALSA must not print
    constexpr int kStreamPlayback = 0, kFormatFloatLe = 14, kAccessRwInterleaved = 3;
    int err = p->open_(&p->pcm_, "default", kStreamPlayback, 0);
    if (err < 0) {
      note = std::string("no audio device (ALSA: ") + p->strerror_(err) +
             "): playing without sound";
      p->pcm_ = nullptr;
      return nullptr;
    }
    err = p->set_params_(p->pcm_, kFormatFloatLe, kAccessRwInterleaved, unsigned(channels),
                         unsigned(rate), 1, 100000);
    if (err < 0) {
      note = std::string("audio device rejected ") + std::to_string(rate) + " Hz (ALSA: " +
             p->strerror_(err) + "): playing without sound";
      return nullptr;
    }
    p->channels_ = channels;
    note = "audio: playing through the default ALSA device";
    return p;
  }

  ~AlsaPlayer() {
    stop();
    if (pcm_ != nullptr) {
      close_(pcm_);
    }
    if (lib_ != nullptr) {
      dlclose(lib_);
    }
  }

  // Plays samples from frame `first` (per-channel frames) on a thread until stopped.
  void start(const std::vector<float>& samples, std::int64_t first) {
    stop();
    const std::int64_t total = std::int64_t(samples.size()) / channels_;
    if (first >= total) {
      return;
    }
    first = std::max<std::int64_t>(first, 0);
    stopping_ = false;
    prepare_(pcm_);
    thread_ = std::thread([this, &samples, first, total] {
      constexpr std::int64_t kChunk = 1024;
      for (std::int64_t at = first; at < total && !stopping_;) {
        const std::int64_t n = std::min(kChunk, total - at);
        long done = writei_(pcm_, samples.data() + at * channels_, static_cast<unsigned long>(n));
        if (done < 0) {
          if (recover_(pcm_, static_cast<int>(done), 1) < 0) {
            break;
          }
          continue;
        }
        at += done;
      }
    });
  }

  void stop() {
    if (thread_.joinable()) {
      stopping_ = true;
      drop_(pcm_); // wakes a blocked writei
      thread_.join();
    }
  }

private:
  AlsaPlayer() = default;
  void* lib_ = nullptr;
  void* pcm_ = nullptr;
  int channels_ = 1;
  std::atomic<bool> stopping_{false};
  std::thread thread_;
  int (*open_)(void**, const char*, int, int) = nullptr;
  int (*set_params_)(void*, int, int, unsigned, unsigned, int, unsigned) = nullptr;
  long (*writei_)(void*, const void*, unsigned long) = nullptr;
  int (*drop_)(void*) = nullptr;
  int (*prepare_)(void*) = nullptr;
  int (*close_)(void*) = nullptr;
  int (*recover_)(void*, int, int) = nullptr;
  const char* (*strerror_)(int) = nullptr;
};

// ---- Keys ---------------------------------------------------------------------------------

// Trackball camera with our keys; VTK's own key bindings (w, s, e, q, 3, ...) are replaced so
// that they do not fight ours.
class KeyStyle : public vtkInteractorStyleTrackballCamera {
public:
  static KeyStyle* New();
  vtkTypeMacro(KeyStyle, vtkInteractorStyleTrackballCamera);
  std::function<void(const std::string&)> on_key;
  void OnKeyPress() override {
    if (on_key && Interactor->GetKeySym() != nullptr) {
      on_key(Interactor->GetKeySym());
    }
  }
  void OnChar() override {}
};
vtkStandardNewMacro(KeyStyle);

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string state_line(bool playing, double speed, bool loop, const std::optional<int>& segment,
                       const ViewerContent& content) {
  std::string s = playing ? "playing" : "paused";
  s += "  x" + fixed(speed, speed < 1.0 ? 3 : 1);
  if (loop) {
    s += "  loop";
    if (segment) {
      const PlotSegment& seg = content.segments[static_cast<std::size_t>(*segment)];
      s += " /" + seg.label + "/";
    }
  }
  return s;
}

double frame_time(const ViewerContent& c, std::int64_t f) {
  return c.time_s ? c.time_s(f) : double(f) / c.frame_rate_hz;
}

class Viewer {
public:
  Viewer(const ViewerContent& content, const ViewerOptions& options)
      : content_(content), options_(options) {
    state_ = options.initial;
    state_.frame = options.start_frame;
    view_ = options.view;
    speed_ = options.speed;
    loop_ = options.loop;
    segment_ = options.loop_segment;
    if (options.play_audio && !content.audio_samples.empty()) {
      player_ = AlsaPlayer::open(content.audio_rate_hz, content.audio_channels, report_.audio_note);
      report_.audio_available = player_ != nullptr;
    } else if (options.play_audio) {
      report_.audio_note = "no audio in this bundle";
    } else {
      report_.audio_note = "audio off";
    }
    message(report_.audio_note);
  }

  ViewerReport run() {
    window_->SetSize(options_.width, options_.height);
    window_->SetWindowName("Artimate viewer");
    RenderOptions ro = render_options();
    detail::configure_window(window_, renderer_, ro);
    interactor_->SetRenderWindow(window_);
    vtkNew<KeyStyle> style;
    style->on_key = [this](const std::string& key) { on_key(key); };
    interactor_->SetInteractorStyle(style);
    interactor_->Initialize();
    rebuild(true);
    vtkNew<vtkCallbackCommand> tick;
    tick->SetClientData(this);
    tick->SetCallback([](vtkObject*, unsigned long, void* self, void*) {
      static_cast<Viewer*>(self)->on_timer();
    });
    interactor_->AddObserver(vtkCommand::TimerEvent, tick);
    interactor_->CreateRepeatingTimer(15);
    opened_ = Clock::now();
    if (options_.start_playing) {
      play();
    }
    message("viewer: press h for the keys");
    interactor_->Start();
    stop_audio();
    report_.last_frame = state_.frame;
    report_.last_state = state_;
    return report_;
  }

private:
  void message(const std::string& text) {
    if (options_.on_message && !text.empty()) {
      options_.on_message(text);
    }
  }

  RenderOptions render_options() const {
    RenderOptions ro;
    ro.view = view_;
    ro.width = options_.width;
    ro.height = options_.height;
    ro.is_wireframe = wireframe_;
    ro.show_normals = normals_;
    return ro;
  }

  // Rebuilds the actors for the current state (camera kept unless `reset_camera`).
  void rebuild(bool reset_camera) {
    Scene scene = content_.scene(state_);
    scene.caption += (scene.caption.empty() ? "" : "\n") +
                     state_line(playing_, speed_, loop_, segment_, content_);
    if (part_visible_.size() != scene.parts.size()) {
      part_visible_.assign(scene.parts.size(), true);
      for (std::size_t i = 0; i < scene.parts.size(); ++i) {
        part_visible_[i] = scene.parts[i].is_visible;
      }
    }
    for (std::size_t i = 0; i < scene.parts.size(); ++i) {
      scene.parts[i].is_visible = part_visible_[i];
    }
    renderer_->RemoveAllViewProps();
    actors_ = detail::build_scene(renderer_, scene, render_options());
    if (reset_camera) {
      detail::place_camera(renderer_, scene, render_options());
    } else {
      renderer_->ResetCameraClippingRange();
    }
    window_->Render();
    ++report_.frames_shown;
  }

  std::pair<std::int64_t, std::int64_t> loop_range() const {
    std::int64_t lo = 0, hi = content_.num_frames - 1;
    if (segment_) {
      const PlotSegment& s = content_.segments[static_cast<std::size_t>(*segment_)];
      const double t0 = frame_time(content_, 0);
      lo = static_cast<std::int64_t>(std::ceil((s.start_s - t0) * content_.frame_rate_hz - 1e-9));
      hi = static_cast<std::int64_t>(std::ceil((s.end_s - t0) * content_.frame_rate_hz - 1e-9)) - 1;
      lo = std::clamp<std::int64_t>(lo, 0, content_.num_frames - 1);
      hi = std::clamp<std::int64_t>(hi, lo, content_.num_frames - 1);
    }
    return {lo, hi};
  }

  void play() {
    playing_ = true;
    const auto [lo, hi] = loop_range();
    if (state_.frame >= hi || state_.frame < lo) {
      state_.frame = lo;
    }
    play_wall_ = Clock::now();
    play_frame_ = state_.frame;
    start_audio();
    rebuild(false);
  }

  void pause() {
    playing_ = false;
    stop_audio();
    rebuild(false);
  }

  void start_audio() {
    stop_audio();
    if (player_ && std::abs(speed_ - 1.0) < 1e-9) {
      const double t = frame_time(content_, state_.frame) - content_.audio_start_s;
      player_->start(content_.audio_samples,
                     static_cast<std::int64_t>(std::llround(t * content_.audio_rate_hz)));
    }
  }

  void stop_audio() {
    if (player_) {
      player_->stop();
    }
  }

  void step(std::int64_t by) {
    if (playing_) {
      pause();
    }
    state_.frame = std::clamp<std::int64_t>(state_.frame + by, 0, content_.num_frames - 1);
    rebuild(false);
  }

  void on_timer() {
    if (options_.quit_after_s > 0.0 &&
        std::chrono::duration<double>(Clock::now() - opened_).count() >= options_.quit_after_s) {
      interactor_->TerminateApp();
      return;
    }
    if (replayed_ < options_.replay_keys.size()) {
      on_key(options_.replay_keys[replayed_++]);
      return;
    }
    if (!playing_) {
      return;
    }
    // Frames follow the wall clock (as the audio does), so slow frames are skipped rather
    // than letting the picture drift behind the sound.
    const double elapsed = std::chrono::duration<double>(Clock::now() - play_wall_).count();
    std::int64_t f = play_frame_ +
                     static_cast<std::int64_t>(std::floor(elapsed * content_.frame_rate_hz * speed_));
    const auto [lo, hi] = loop_range();
    if (f > hi) {
      if (loop_) {
        state_.frame = lo;
        play_wall_ = Clock::now();
        play_frame_ = lo;
        start_audio();
        rebuild(false);
      } else {
        state_.frame = hi;
        pause();
      }
      return;
    }
    if (f != state_.frame) {
      state_.frame = f;
      rebuild(false);
    }
  }

  void screenshot() {
    const Image image = detail::grab(window_);
    std::filesystem::path png =
        options_.screenshot_dir / ("viewer_" + std::to_string(state_.frame) + ".png");
    for (int k = 2; std::filesystem::exists(png); ++k) {
      png = options_.screenshot_dir /
            ("viewer_" + std::to_string(state_.frame) + "_" + std::to_string(k) + ".png");
    }
    try {
      write_png(png, image);
      report_.screenshots.push_back(png);
      message("screenshot: " + png.string());
    } catch (const std::exception& e) {
      message(std::string("screenshot failed: ") + e.what());
    }
  }

  void on_key(const std::string& key) {
    if (key == "space") {
      playing_ ? pause() : play();
    } else if (key == "Right" || key == "n") {
      step(1);
    } else if (key == "Left" || key == "p") {
      step(-1);
    } else if (key == "Home") {
      step(-content_.num_frames);
    } else if (key == "Up" || key == "Down") {
      speed_ = std::clamp(key == "Up" ? speed_ * 2.0 : speed_ / 2.0, 1.0 / 64.0, 64.0);
      if (playing_) {
        play(); // restart the clock (and the audio, only at ×1) from the current frame
      } else {
        rebuild(false);
      }
      if (player_ && std::abs(speed_ - 1.0) > 1e-9) {
        message("audio: muted at speed x" + fixed(speed_, 3));
      }
    } else if (key == "l") {
      loop_ = !loop_;
      rebuild(false);
    } else if (key == "g") {
      if (content_.segments.empty()) {
        message("no segmentation: nothing to loop over");
        return;
      }
      segment_ = !segment_ ? 0 : *segment_ + 1;
      if (*segment_ >= int(content_.segments.size())) {
        segment_.reset();
      }
      loop_ = true;
      if (segment_) {
        state_.frame = loop_range().first;
      }
      playing_ ? play() : rebuild(false);
    } else if (key.size() == 1 && key[0] >= '1' && key[0] <= '9') {
      const std::size_t i = std::size_t(key[0] - '1');
      if (i < part_visible_.size()) {
        part_visible_[i] = !part_visible_[i];
        rebuild(false);
      }
    } else if (key == "w") {
      wireframe_ = !wireframe_;
      rebuild(false);
    } else if (key == "m") {
      normals_ = !normals_;
      rebuild(false);
    } else if (key == "k") {
      if (!content_.has_coils) {
        message("no coils in this bundle");
      }
      state_.show_coils = content_.has_coils && !state_.show_coils;
      rebuild(false);
    } else if (key == "t") {
      if (!content_.has_targets) {
        message("no IK targets in this bundle");
      }
      state_.show_targets = content_.has_targets && !state_.show_targets;
      rebuild(false);
    } else if (key == "c") {
      auto it = std::find(content_.measures.begin(), content_.measures.end(), state_.measure);
      if (state_.measure.empty()) {
        state_.measure = content_.measures.empty() ? "" : content_.measures.front();
      } else if (it == content_.measures.end() || it + 1 == content_.measures.end()) {
        state_.measure.clear();
      } else {
        state_.measure = *(it + 1);
      }
      message("colour: " + (state_.measure.empty() ? std::string("none") : state_.measure));
      rebuild(false);
    } else if (key == "v") {
      view_ = view_ == View::sagittal     ? View::coronal
              : view_ == View::coronal    ? View::transverse
              : view_ == View::transverse ? View::oblique
                                          : View::sagittal;
      rebuild(true);
    } else if (key == "r") {
      rebuild(true);
    } else if (key == "s") {
      screenshot();
    } else if (key == "h") {
      message(viewer_keys_help());
    } else if (key == "q" || key == "Escape") {
      interactor_->TerminateApp();
    }
  }

  const ViewerContent& content_;
  ViewerOptions options_;
  ViewerState state_;
  View view_ = View::oblique;
  double speed_ = 1.0;
  bool loop_ = true;
  std::optional<int> segment_;
  bool playing_ = false;
  bool wireframe_ = false;
  bool normals_ = false;
  std::vector<bool> part_visible_;
  Clock::time_point play_wall_{};
  Clock::time_point opened_{};
  std::int64_t play_frame_ = 0;
  std::size_t replayed_ = 0;
  std::unique_ptr<AlsaPlayer> player_;
  ViewerReport report_;
  vtkNew<vtkRenderer> renderer_;
  vtkNew<vtkRenderWindow> window_;
  vtkNew<vtkRenderWindowInteractor> interactor_;
  detail::SceneActors actors_;
};

} // namespace

std::string viewer_keys_help() {
  return "keys: space play/pause | Left/Right (p/n) step | Up/Down speed x2 / /2 | Home first "
         "frame | l loop on/off | g loop over the next segment | 1-9 show/hide part | "
         "w wireframe | m normals | k coils | t targets | c next measure | v next view | "
         "r reset camera | s screenshot | h help | q/Esc quit";
}

void require_valid_viewer(const ViewerContent& content, const ViewerOptions& options) {
  if (content.num_frames < 1) {
    throw InputError("viewer: nothing to show (" + std::to_string(content.num_frames) + " frames)");
  }
  if (!(content.frame_rate_hz > 0.0) || !std::isfinite(content.frame_rate_hz)) {
    throw InputError("viewer: frame rate " + fixed(content.frame_rate_hz, 3) + " Hz must be > 0");
  }
  if (!content.scene) {
    throw InputError("viewer: no scene callback");
  }
  if (options.start_frame < 0 || options.start_frame >= content.num_frames) {
    throw InputError("viewer: frame " + std::to_string(options.start_frame) +
                     " out of range [0, " + std::to_string(content.num_frames - 1) + "] (" +
                     std::to_string(content.num_frames) + " frames)");
  }
  if (!(options.speed > 0.0 && options.speed <= 64.0)) {
    throw InputError("viewer: speed " + fixed(options.speed, 3) + " out of range (0, 64]");
  }
  if (options.loop_segment &&
      (*options.loop_segment < 0 || *options.loop_segment >= int(content.segments.size()))) {
    throw InputError("viewer: loop segment " + std::to_string(*options.loop_segment) +
                     " out of range (" + std::to_string(content.segments.size()) + " segments)");
  }
  for (int v : {options.width, options.height}) {
    if (v < 64 || v > 8192) {
      throw InputError("viewer: window size " + std::to_string(options.width) + "x" +
                       std::to_string(options.height) + " px out of range [64, 8192]");
    }
  }
  if (!content.audio_samples.empty() &&
      (content.audio_rate_hz < 1 || content.audio_channels < 1 ||
       content.audio_samples.size() % std::size_t(content.audio_channels) != 0)) {
    throw InputError("viewer: audio of " + std::to_string(content.audio_samples.size()) +
                     " samples, " + std::to_string(content.audio_channels) + " channels at " +
                     std::to_string(content.audio_rate_hz) + " Hz is inconsistent");
  }
}

ViewerReport run_viewer(const ViewerContent& content, const ViewerOptions& options) {
  require_valid_viewer(content, options);
  if (!detail::has_display()) {
    throw DisplayError("view: no X display (DISPLAY is not set): the interactive viewer needs a window",
                       DisplayError::Need::window);
  }
  detail::QuietVtk quiet;
  Viewer viewer(content, options);
  return viewer.run();
}

Image viewer_snapshot(const ViewerContent& content, const ViewerOptions& options,
                      const ViewerState& state) {
  ViewerOptions at = options;
  at.start_frame = state.frame;
  require_valid_viewer(content, at);
  detail::require_display("view --screenshot");
  Scene scene = content.scene(state);
  scene.caption += (scene.caption.empty() ? "" : "\n") +
                   state_line(false, options.speed, options.loop, options.loop_segment, content);
  RenderOptions ro;
  ro.view = options.view;
  ro.width = options.width;
  ro.height = options.height;
  return render_image(scene, ro);
}

} // namespace artimate::viz
