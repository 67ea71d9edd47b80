#pragma once
/// \file
/// \brief `render` and `view`: a bundle's animation posed frame by frame (LBS, as exported),
/// measured with compare/shape.h and drawn with viz/render.h — PNG renders of chosen frames,
/// a contact sheet, a per-frame shape CSV, and the scenes the interactive viewer shows.
///
/// Everything comes from the bundle (pipeline/bundle.h): its model posed with rig::Poser as a
/// player shows it (LBS and the morph targets), its tongue and TongueFrame (the same
/// midsagittal plane and long axis as compile's vtk/), the segmentation (the caption's label)
/// and the coils and targets (the spheres). Frame f is at time start_time_s + f / rate on the
/// recording's clock (the clock of segmentation.lab and validation/*.pos).

#include "compare/shape.h"
#include "core/progress.h"
#include "pipeline/bundle.h"
#include "pipeline/frames.h"
#include "rig/poser.h"
#include "rig/skinning.h"
#include "viz/render.h"
#include "viz/viewer.h"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace artimate::pipeline {

/// \brief What the scenes of a bundle show.
struct SceneOptions {
  std::string measure;       ///< colour the tongue by this compare/shape.h measure; empty = none
  bool show_coils = false;   ///< measured coils (validation/coils.pos) as spheres
  bool show_targets = false; ///< IK targets (validation/targets.pos) as spheres
  /// Colour range: values at ±range (diverging measures) or [0, range] (displacement_mm);
  /// nullopt = from the data (BundleScenes::auto_range()).
  std::optional<double> range;
  std::string tier;          ///< segmentation tier for the caption's label; empty = the first
  std::vector<std::string> hidden_parts; ///< parts not drawn (e.g. "mandible"); must exist
};

/// \brief A loaded bundle, ready to pose, measure and draw any frame (skinners and the shape
/// reference are built once). The object the renderer and the viewer share.
class BundleScenes {
public:
  /// \throws InputError if options.measure is unknown, or a measure is asked for and the
  ///   bundle has no tongue; and as rig::Poser and compare::ShapeReference
  BundleScenes(Bundle bundle, const SceneOptions& options);

  const Bundle& bundle() const { return *bundle_; }
  const SceneOptions& options() const { return options_; }
  std::int64_t num_frames() const;
  double frame_rate_hz() const;
  /// Time of a frame on the recording's clock, seconds.
  double time_s(std::int64_t frame) const;
  /// The caption's segment label at a frame ("" when there is none).
  std::string segment_label(std::int64_t frame) const;
  /// The segments of the caption tier (for the viewer's segment loop); empty without one.
  std::vector<viz::PlotSegment> segments() const;
  /// Whether coils / targets are available (validation/*.pos were read).
  bool has_coils() const { return bundle_->coils.num_points() > 0; }
  bool has_targets() const { return bundle_->targets.num_points() > 0; }

  /// \brief Every part posed at `frame` (#V×3 each, metres, model frame; static parts at rest).
  /// \throws InputError for a frame out of range (naming the frame count)
  std::vector<Eigen::MatrixX3d> posed(std::int64_t frame);
  /// \brief The tongue's shape measures at `frame`. \throws InputError without a tongue part
  compare::ShapeFrame shape(std::int64_t frame);
  /// \brief Colour range over `frames` for `measure` (±max|v|, [0, max] for displacement_mm;
  /// the 98th percentile of |v| for mean_curvature, whose spikes would wash out the map);
  /// at least 1e-6.
  double auto_range(const std::string& measure, const std::vector<std::int64_t>& frames);
  /// \brief The scene of a frame: all parts (house style of viz::scene_part()), the tongue
  /// coloured by `measure` over ±range (or none when empty), coils and targets when asked
  /// and available, and the caption "t = 0.512 s  frame 128  /a/".
  viz::Scene scene(std::int64_t frame, const std::string& measure, double range,
                   bool show_coils, bool show_targets);

private:
  void require_frame(std::int64_t frame) const;
  std::unique_ptr<Bundle> bundle_; // on the heap: the poser refers to its model
  SceneOptions options_;
  int tongue_ = -1; // index of the tongue part, −1 if none
  std::unique_ptr<rig::Poser> poser_;
  std::unique_ptr<compare::ShapeReference> shape_ref_;
  std::int64_t cached_frame_ = -1; // shape() of the last frame asked (scene, then CSV row)
  compare::ShapeFrame cached_shape_;
};

struct RenderJobOptions {
  FrameSelection frames;            ///< frames to render
  std::vector<viz::View> views{viz::View::oblique}; ///< one PNG per frame and view
  viz::RenderOptions render;        ///< size and camera (its `view` is overridden per view)
  SceneOptions scene;               ///< measure, coils, targets, range, tier, plane
  bool contact_sheet = false;       ///< also tile all frames of each view into one PNG
  int contact_columns = 0;          ///< 0: ⌈√n⌉
  bool write_csv = true;            ///< shape.csv with one summary row per rendered frame
  bool replace = false;             ///< overwrite existing output files
};

struct RenderJobResult {
  std::vector<std::filesystem::path> files; ///< written, in order
  std::string summary;                      ///< lines for the CLI
  double range = 0.0;                       ///< colour range used (0 without a measure)
};

/// \brief Renders frames of the bundle in `bundle_dir` into `out_dir` (created if missing):
/// `frame_<NNNNNN>_<view>.png` per frame and view, `contact_sheet_<view>.png` when asked, and
/// `shape.csv` (compare::shape_summary_csv() rows with the frames' times) when the bundle has
/// a tongue. All targets are checked before anything is written.
/// \throws IoError for an unreadable bundle (load_bundle()), an output that exists without
///   `replace`, or no X display (run under `xvfb-run -a`); FormatError from the bundle;
///   InputError for a frame out of range, an unknown measure, bad render options
RenderJobResult render_bundle(const std::filesystem::path& bundle_dir,
                              const std::filesystem::path& out_dir, const RenderJobOptions& options,
                              const ProgressCallback& progress = {});

/// \brief `view`: options of the interactive viewer on a bundle.
struct ViewJobOptions {
  SceneOptions scene;
  viz::ViewerOptions viewer; ///< start frame, speed, loop, window size, screenshot folder
  /// Render this frame to `screenshot` without interaction (offscreen) and return.
  std::optional<std::int64_t> screenshot_frame;
  std::filesystem::path screenshot; ///< PNG for --screenshot
  bool replace = false;             ///< overwrite the screenshot
};

/// \brief Opens the viewer on the bundle in `bundle_dir` (blocks until the window is closed),
/// or with `screenshot_frame` writes that frame's PNG as the viewer would show it.
/// \returns what the viewer reports (audio state, screenshots taken)
/// \throws IoError without an X display (naming `artimate render` and `xvfb-run -a`), for an
///   unreadable bundle or an existing screenshot without `replace`; InputError for a frame
///   out of range or an unknown measure
viz::ViewerReport view_bundle(const std::filesystem::path& bundle_dir, const ViewJobOptions& options);

} // namespace artimate::pipeline
