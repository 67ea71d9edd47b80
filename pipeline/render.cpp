#include "pipeline/render.h"

#include "core/error.h"
#include "core/file_io.h"
#include "core/text.h"
#include "synth/audio.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

namespace artimate::pipeline {

namespace {

namespace fs = std::filesystem;

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string frame_range_text(std::int64_t num_frames) {
  return "[0, " + std::to_string(num_frames - 1) + "] (the bundle has " +
         std::to_string(num_frames) + " frames)";
}

std::string frame_file(std::int64_t frame, viz::View view) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "frame_%06lld_", static_cast<long long>(frame));
  return std::string(buf) + std::string(viz::to_string(view)) + ".png";
}

bool is_diverging(const std::string& measure) { return measure != compare::kDisplacementArray; }

// Markers of trajectories at time t (nearest frame), present samples only.
std::vector<viz::SceneMarker> markers_at(const PointTrajectories& t, double time) {
  std::vector<viz::SceneMarker> out;
  if (t.num_frames() < 1) {
    return out;
  }
  const double k = std::round((time - t.start_time_s()) * t.rate_hz());
  if (!(k >= 0.0) || k > double(t.num_frames() - 1)) {
    return out;
  }
  const auto f = static_cast<std::int64_t>(k);
  for (int c = 0; c < t.num_points(); ++c) {
    if (t.is_valid(f, c)) {
      out.push_back({t.position(f, c), t.names()[static_cast<std::size_t>(c)]});
    }
  }
  return out;
}

} // namespace

BundleScenes::BundleScenes(Bundle bundle, const SceneOptions& options)
    : bundle_(std::make_unique<Bundle>(std::move(bundle))), options_(options) {
  if (!options_.measure.empty()) {
    compare::shape_measure_unit(options_.measure); // throws for an unknown name
  }
  if (options_.range && !(*options_.range > 0.0 && std::isfinite(*options_.range))) {
    throw InputError("render: colour range " + fixed(*options_.range, 6) + " must be > 0");
  }
  const rig::SkinnedModel& model = bundle_->model;
  if (model.animation.frames.empty() || !(model.animation.frame_rate_hz > 0.0)) {
    throw InputError(bundle_->where() + ": the bundle's animation has no frames");
  }
  tongue_ = bundle_->tongue_part;
  // Posed as a player shows the exports: LBS with the morph targets.
  poser_ = std::make_unique<rig::Poser>(model);
  if (!options_.measure.empty() && tongue_ < 0) {
    throw InputError(bundle_->where() + ": the bundle has no tongue to colour by " + options_.measure);
  }
  if (tongue_ >= 0) {
    shape_ref_ = std::make_unique<compare::ShapeReference>(bundle_->tongue(),
                                                           bundle_->tongue_frame.shape_options());
  }
  for (const std::string& name : options_.hidden_parts) {
    if (std::none_of(model.parts.begin(), model.parts.end(),
                     [&](const mesh::SurfaceMesh& p) { return p.name == name; })) {
      std::string names;
      for (const auto& p : model.parts) {
        names += (names.empty() ? "" : ", ") + p.name;
      }
      throw InputError(bundle_->where() + ": no part named '" + name + "' to hide (parts: " + names + ")");
    }
  }
  if (!options_.tier.empty()) {
    if (!bundle_->segmentation) {
      throw InputError(bundle_->where() + ": tier '" + options_.tier +
                       "' asked for, but the bundle has no segmentation.lab");
    }
    bundle_->segmentation->tier(options_.tier); // throws listing the tiers
  }
}

std::int64_t BundleScenes::num_frames() const { return bundle_->num_frames(); }

double BundleScenes::frame_rate_hz() const { return bundle_->frame_rate_hz(); }

double BundleScenes::time_s(std::int64_t frame) const { return bundle_->time_s(frame); }

void BundleScenes::require_frame(std::int64_t frame) const {
  if (frame < 0 || frame >= num_frames()) {
    throw InputError(bundle_->where() + ": frame " + std::to_string(frame) + " out of range " +
                     frame_range_text(num_frames()));
  }
}

namespace {
const ema::Tier* caption_tier(const std::optional<ema::Segmentation>& seg, const std::string& name) {
  if (!seg) {
    return nullptr;
  }
  if (!name.empty()) {
    return seg->find_tier(name);
  }
  for (const ema::Tier& t : seg->tiers) {
    if (t.is_interval) {
      return &t;
    }
  }
  return nullptr;
}
} // namespace

std::string BundleScenes::segment_label(std::int64_t frame) const {
  const ema::Tier* tier = caption_tier(bundle_->segmentation, options_.tier);
  if (tier == nullptr) {
    return {};
  }
  const ema::Segment* s = tier->segment_at(time_s(frame));
  return s != nullptr ? s->label : std::string();
}

std::vector<viz::PlotSegment> BundleScenes::segments() const {
  std::vector<viz::PlotSegment> out;
  if (const ema::Tier* tier = caption_tier(bundle_->segmentation, options_.tier)) {
    for (const ema::Segment& s : tier->items) {
      if (s.end_s > s.start_s) {
        out.push_back({s.start_s, s.end_s, s.label});
      }
    }
  }
  return out;
}

std::vector<Eigen::MatrixX3d> BundleScenes::posed(std::int64_t frame) {
  require_frame(frame);
  return poser_->pose_all(static_cast<std::size_t>(frame));
}

compare::ShapeFrame BundleScenes::shape(std::int64_t frame) {
  require_frame(frame);
  if (!shape_ref_) {
    throw InputError(bundle_->where() + ": the bundle has no tongue to measure");
  }
  if (frame == cached_frame_) {
    return cached_shape_;
  }
  Eigen::MatrixX3d v;
  poser_->pose(static_cast<std::size_t>(tongue_), static_cast<std::size_t>(frame), v);
  compare::ShapeFrame s = compare::shape_measures(*shape_ref_, v);
  s.summary.time_s = time_s(frame);
  cached_shape_ = s;
  cached_frame_ = frame;
  return s;
}

double BundleScenes::auto_range(const std::string& measure, const std::vector<std::int64_t>& frames) {
  compare::shape_measure_unit(measure);
  std::vector<double> values;
  double largest = 0.0;
  for (std::int64_t f : frames) {
    const compare::ShapeFrame s = shape(f);
    const Eigen::VectorXd& v = compare::shape_array(s, measure);
    largest = std::max(largest, v.cwiseAbs().maxCoeff());
    if (measure == compare::kMeanCurvatureArray) {
      for (Eigen::Index i = 0; i < v.size(); ++i) {
        values.push_back(std::abs(v[i]));
      }
    }
  }
  if (measure == compare::kMeanCurvatureArray && !values.empty()) {
    const std::size_t k = std::min(values.size() - 1, std::size_t(0.98 * double(values.size())));
    std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(k), values.end());
    largest = values[k];
  }
  return std::max(largest, 1e-6);
}

viz::Scene BundleScenes::scene(std::int64_t frame, const std::string& measure, double range,
                               bool show_coils, bool show_targets) {
  require_frame(frame);
  std::vector<Eigen::MatrixX3d> v = posed(frame);
  viz::Scene scene;
  for (std::size_t i = 0; i < bundle_->model.parts.size(); ++i) {
    viz::ScenePart part = viz::scene_part(bundle_->model.parts[i]);
    part.vertices = std::move(v[i]);
    part.is_visible = std::find(options_.hidden_parts.begin(), options_.hidden_parts.end(),
                                part.name) == options_.hidden_parts.end();
    scene.parts.push_back(std::move(part));
  }
  if (!measure.empty()) {
    const std::string unit = compare::shape_measure_unit(measure);
    if (tongue_ < 0) {
      throw InputError(bundle_->where() + ": the bundle has no tongue to colour by " + measure);
    }
    const compare::ShapeFrame s = shape(frame);
    scene.parts[static_cast<std::size_t>(tongue_)].scalars = compare::shape_array(s, measure);
    viz::ColourMap map;
    map.title = measure == compare::kAsymmetryArray      ? "asymmetry"
                : measure == compare::kGrooveDepthArray  ? "groove depth"
                : measure == compare::kDisplacementArray ? "displacement"
                                                         : "mean curvature";
    map.unit = unit;
    map.is_diverging = is_diverging(measure);
    map.min = map.is_diverging ? -range : 0.0;
    map.max = range;
    scene.colour_map = map;
  }
  const double t = time_s(frame);
  if (show_coils) {
    scene.coils = markers_at(bundle_->coils, t);
  }
  if (show_targets) {
    scene.targets = markers_at(bundle_->targets, t);
  }
  scene.caption = "t = " + fixed(t, 3) + " s  frame " + std::to_string(frame);
  if (const std::string label = segment_label(frame); !label.empty()) {
    scene.caption += "  /" + label + "/";
  }
  return scene;
}

RenderJobResult render_bundle(const fs::path& bundle_dir, const fs::path& out_dir,
                              const RenderJobOptions& options, const ProgressCallback& progress) {
  if (options.views.empty()) {
    throw InputError("render: no views given");
  }
  if (options.contact_columns < 0) {
    throw InputError("render: contact sheet columns " + std::to_string(options.contact_columns) +
                     " must be ≥ 0");
  }
  viz::require_valid_options(options.render);
  report(progress, "loading", 0.0);
  BundleScenes scenes(load_bundle(bundle_dir), options.scene);
  const std::vector<std::int64_t> frames = [&] {
    try {
      return options.frames.resolve(scenes.num_frames());
    } catch (const InputError& e) {
      throw InputError(bundle_dir.string() + ": " + e.what());
    }
  }();
  const bool csv = options.write_csv && scenes.bundle().tongue_part >= 0;
  // Every target is known before anything is drawn, so an existing file stops the job before
  // it writes anything.
  std::vector<fs::path> targets;
  for (std::int64_t f : frames) {
    for (viz::View v : options.views) {
      targets.push_back(out_dir / frame_file(f, v));
    }
  }
  if (options.contact_sheet) {
    for (viz::View v : options.views) {
      targets.push_back(out_dir / ("contact_sheet_" + std::string(viz::to_string(v)) + ".png"));
    }
  }
  if (csv) {
    targets.push_back(out_dir / "shape.csv");
  }
  if (!options.replace) {
    for (const fs::path& p : targets) {
      std::error_code ec;
      if (fs::exists(p, ec)) {
        throw OutputExistsError(p);
      }
    }
  }
  viz::require_display("render");
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec || !fs::is_directory(out_dir)) {
    throw IoError(out_dir.string() + ": cannot create the output folder: " + ec.message());
  }

  RenderJobResult result;
  const std::string& measure = options.scene.measure;
  if (!measure.empty()) {
    report(progress, "measuring", 0.05);
    result.range = options.scene.range ? *options.scene.range : scenes.auto_range(measure, frames);
  }
  std::map<viz::View, std::vector<viz::Image>> sheets;
  std::vector<compare::ShapeSummary> rows;
  const double total = double(frames.size() * options.views.size());
  std::size_t done = 0;
  for (std::int64_t f : frames) {
    const viz::Scene scene = scenes.scene(f, measure, result.range, options.scene.show_coils,
                                          options.scene.show_targets);
    for (viz::View v : options.views) {
      viz::RenderOptions ro = options.render;
      ro.view = v;
      viz::Image image = viz::render_image(scene, ro);
      const fs::path png = out_dir / frame_file(f, v);
      viz::write_png(png, image);
      result.files.push_back(png);
      if (options.contact_sheet) {
        sheets[v].push_back(std::move(image));
      }
      report(progress, "rendering", 0.1 + 0.85 * double(++done) / total);
    }
    if (csv) {
      rows.push_back(scenes.shape(f).summary);
    }
  }
  if (options.contact_sheet) {
    for (viz::View v : options.views) {
      viz::ContactSheetOptions co;
      co.columns = options.contact_columns;
      co.background = options.render.background;
      const fs::path png = out_dir / ("contact_sheet_" + std::string(viz::to_string(v)) + ".png");
      viz::write_png(png, viz::contact_sheet(sheets[v], co));
      result.files.push_back(png);
    }
  }
  if (csv) {
    const fs::path path = out_dir / "shape.csv";
    write_file_atomic(path, compare::shape_summary_csv(rows));
    result.files.push_back(path);
  }
  std::ostringstream s;
  s << "rendered " << frames.size() << " frame" << (frames.size() == 1 ? "" : "s")
    << " x " << options.views.size() << " view" << (options.views.size() == 1 ? "" : "s")
    << " of " << scenes.bundle().name << " into " << out_dir.string() << "\n";
  if (!measure.empty()) {
    s << "tongue coloured by " << measure << " over "
      << (is_diverging(measure) ? "±" + fixed(result.range, 3) : "[0, " + fixed(result.range, 3) + "]")
      << " " << compare::shape_measure_unit(measure) << "\n";
  }
  s << result.files.size() << " files written\n";
  result.summary = s.str();
  report(progress, "done", 1.0);
  return result;
}

viz::ViewerReport view_bundle(const fs::path& bundle_dir, const ViewJobOptions& options) {
  if (options.screenshot_frame && options.screenshot.empty()) {
    throw InputError("view: --frame needs --screenshot PNG");
  }
  if (options.screenshot_frame && !options.replace) {
    std::error_code ec;
    if (fs::exists(options.screenshot, ec)) {
      throw OutputExistsError(options.screenshot);
    }
  }
  auto scenes = std::make_shared<BundleScenes>(load_bundle(bundle_dir), options.scene);
  viz::ViewerContent content;
  content.num_frames = scenes->num_frames();
  content.frame_rate_hz = scenes->frame_rate_hz();
  content.time_s = [scenes](std::int64_t f) { return scenes->time_s(f); };
  content.segments = scenes->segments();
  content.has_coils = scenes->has_coils();
  content.has_targets = scenes->has_targets();
  if (scenes->bundle().tongue_part >= 0) {
    content.measures = compare::shape_measure_names();
  }
  // Colour ranges from up to 16 frames spread over the animation (all frames would delay the
  // window by seconds), fixed per measure so colours compare across frames.
  auto ranges = std::make_shared<std::map<std::string, double>>();
  const SceneOptions scene_options = options.scene;
  content.scene = [scenes, ranges, scene_options](const viz::ViewerState& state) {
    double range = 0.0;
    if (!state.measure.empty()) {
      if (scene_options.range) {
        range = *scene_options.range;
      } else if (auto it = ranges->find(state.measure); it != ranges->end()) {
        range = it->second;
      } else {
        std::vector<std::int64_t> sample;
        const std::int64_t n = scenes->num_frames();
        for (int k = 0; k < 16; ++k) {
          sample.push_back(std::min<std::int64_t>(n - 1, (n - 1) * k / 15));
        }
        sample.erase(std::unique(sample.begin(), sample.end()), sample.end());
        range = scenes->auto_range(state.measure, sample);
        (*ranges)[state.measure] = range;
      }
    }
    return scenes->scene(state.frame, state.measure, range, state.show_coils, state.show_targets);
  };
  viz::ViewerOptions vo = options.viewer;
  vo.initial.measure = options.scene.measure;
  vo.initial.show_coils = options.scene.show_coils;
  vo.initial.show_targets = options.scene.show_targets;

  if (options.screenshot_frame) {
    viz::ViewerState state = vo.initial;
    state.frame = *options.screenshot_frame;
    if (state.frame < 0 || state.frame >= content.num_frames) {
      throw InputError(bundle_dir.string() + ": frame " + std::to_string(state.frame) +
                       " out of range " + frame_range_text(content.num_frames));
    }
    const viz::Image image = viz::viewer_snapshot(content, vo, state);
    viz::write_png(options.screenshot, image);
    viz::ViewerReport report;
    report.screenshots.push_back(options.screenshot);
    report.last_frame = state.frame;
    report.frames_shown = 1;
    return report;
  }
  if (vo.play_audio && !scenes->bundle().audio.empty()) {
    const synth::Audio audio = synth::read_wav(scenes->bundle().audio);
    content.audio_samples = audio.samples;
    content.audio_rate_hz = audio.sample_rate_hz;
    content.audio_channels = audio.num_channels;
    content.audio_start_s = 0.0; // audio.wav shares the recording's clock from 0
  }
  return viz::run_viewer(content, vo);
}

} // namespace artimate::pipeline
