#pragma once
/// \file
/// \brief The interactive viewer (the 2012 paper's demo application): a VTK window playing a
/// posed animation with play/pause, stepping, speed, looping over a segment, toggles for the
/// parts, wireframe, normals, coils and targets, colouring by a measure, a screenshot key and
/// the recording's audio in sync when the machine has an audio device.
///
/// viz/ computes nothing: the caller supplies a callback building the Scene of a frame
/// (pipeline/render.h's BundleScenes does it for a bundle).
///
/// Keys (also viewer_keys_help()):
///   space play/pause · ←/→ (or p/n) step one frame · ↑/↓ speed ×2/÷2 · Home first frame ·
///   l loop on/off · g loop over the next segment (cycles, then off) · 1–9 show/hide part 1–9 ·
///   w wireframe · m normals · k coils · t targets · c next measure · v next view ·
///   r reset the camera · s screenshot · h help · q or Esc quit.
///
/// Audio plays through ALSA (libasound.so.2, loaded at run time) at speed 1 only; without a
/// device the viewer plays silently and says so through `on_message`.

#include "viz/plot.h"
#include "viz/render.h"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace artimate::viz {

/// \brief What the viewer shows at a moment: the frame and the toggles that change the scene.
struct ViewerState {
  std::int64_t frame = 0;
  std::string measure;       ///< "" = no colouring
  bool show_coils = false;
  bool show_targets = false;
};

/// \brief The animation to view.
struct ViewerContent {
  std::int64_t num_frames = 0; ///< ≥ 1
  double frame_rate_hz = 0.0;  ///< > 0
  /// Builds the scene for a state (called on every frame change; must not throw for frames in
  /// [0, num_frames)). Parts keep their order from call to call (the 1–9 keys index them).
  std::function<Scene(const ViewerState&)> scene;
  std::vector<std::string> measures;  ///< what 'c' cycles through (after "none")
  std::vector<PlotSegment> segments;  ///< on the frames' clock (time_s); for 'g' and captions
  /// Time of a frame, seconds (the clock of `segments` and the audio); default f / rate.
  std::function<double(std::int64_t)> time_s;
  bool has_coils = false;   ///< whether 'k' can show coils
  bool has_targets = false; ///< whether 't' can show targets
  /// Audio to play in sync: interleaved float samples in [−1, 1]; empty = none.
  std::vector<float> audio_samples;
  int audio_rate_hz = 0;
  int audio_channels = 1;
  double audio_start_s = 0.0; ///< time (frames' clock) of the first audio sample
};

struct ViewerOptions {
  int width = 1024;              ///< window size, pixels, [64, 8192]
  int height = 768;
  View view = View::oblique;     ///< initial camera
  std::int64_t start_frame = 0;  ///< in [0, num_frames)
  bool start_playing = false;
  double speed = 1.0;            ///< playback speed factor, (0, 64]
  bool loop = true;              ///< wrap around at the end (or the segment's end)
  std::optional<int> loop_segment; ///< loop over this segment (index into segments)
  ViewerState initial;           ///< measure, coils, targets (its frame is start_frame)
  bool play_audio = true;        ///< play ViewerContent's audio when there is a device
  std::filesystem::path screenshot_dir = "."; ///< where 's' writes viewer_<frame>.png
  double quit_after_s = 0.0;     ///< > 0: close the window after this wall time (demos, tests)
  /// Keys "pressed" one per timer tick once the window is open, as the key names above
  /// ("space", "Right", "c", ...): scripted demos and tests.
  std::vector<std::string> replay_keys;
  /// Notes for the user (audio state, screenshots written, key help); may be empty.
  std::function<void(const std::string&)> on_message;
};

/// \brief What happened while viewing.
struct ViewerReport {
  bool audio_available = false; ///< an audio device was opened
  std::string audio_note;       ///< e.g. "no audio device (ALSA: ...): playing without sound"
  std::vector<std::filesystem::path> screenshots; ///< written with 's'
  std::int64_t last_frame = 0;
  ViewerState last_state;        ///< frame, measure and marker toggles when the window closed
  std::int64_t frames_shown = 0; ///< scene updates drawn
};

/// The key help as lines of text.
std::string viewer_keys_help();

/// \brief Throws unless content and options can be viewed.
/// \throws InputError naming the field (frame count, rate, missing scene callback, start frame,
///   speed, loop segment, window size) and the value found
void require_valid_viewer(const ViewerContent& content, const ViewerOptions& options);

/// \brief Opens the window and runs until it is closed (or quit_after_s).
/// \throws InputError as require_valid_viewer(); IoError without an X display (use
///   `artimate render` or `--screenshot`, or run under `xvfb-run -a`)
ViewerReport run_viewer(const ViewerContent& content, const ViewerOptions& options);

/// \brief The image the viewer shows at `state` in its initial camera (offscreen, same scene
/// and size), for `--screenshot`. \throws as run_viewer(); InputError for a frame out of range
Image viewer_snapshot(const ViewerContent& content, const ViewerOptions& options,
                      const ViewerState& state);

} // namespace artimate::viz
