// Render tests. They draw through VTK, so CTest runs this binary under `xvfb-run -a` (the
// VizRenderTest block in tests/CMakeLists.txt). PNGs are decoded with zlib alone
// (tests/viz/png_decode.h) and judged by pixel statistics in known regions.
#include "viz/render.h"
#include "viz/viewer.h"

#include "core/error.h"
#include "core/file_io.h"
#include "data/default_model.h"
#include "helpers.h"
#include "viz/pixels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>

namespace artimate::viz {
namespace {

using test::decode_png;
using test::PngImage;

const model::DefaultModel& default_model() {
  static const model::DefaultModel m = [] {
    model::ModelOptions o;
    o.tongue_vertices = 1500;
    o.rigid_vertices = 600;
    return model::make_default_model(o);
  }();
  return m;
}

// The tongue alone, coloured by a function of its vertex position (metres → value).
template <class F>
Scene tongue_scene(F value, double lo, double hi) {
  Scene scene;
  ScenePart tongue = scene_part(default_model().part("tongue"));
  tongue.scalars.resize(tongue.vertices.rows());
  for (Eigen::Index i = 0; i < tongue.vertices.rows(); ++i) {
    tongue.scalars[i] = value(Eigen::Vector3d(tongue.vertices.row(i).transpose()));
  }
  scene.parts.push_back(tongue);
  scene.colour_map = ColourMap{"test", "mm", lo, hi, true};
  return scene;
}

Scene full_scene() {
  Scene scene;
  for (const auto& part : default_model().parts) {
    scene.parts.push_back(scene_part(part));
  }
  return scene;
}

bool is_background(const std::array<unsigned char, 3>& p) {
  return p[0] > 250 && p[1] > 250 && p[2] > 250;
}

// Mean of (red − blue) over non-background pixels with x in [x0, x1), and their count.
std::pair<double, int> red_minus_blue(const PngImage& img, int x0, int x1) {
  double sum = 0.0;
  int n = 0;
  for (int y = 0; y < img.height; ++y) {
    for (int x = x0; x < x1; ++x) {
      const auto& p = img.at(x, y);
      if (!is_background(p)) {
        sum += double(p[0]) - double(p[2]);
        ++n;
      }
    }
  }
  return {n > 0 ? sum / n : 0.0, n};
}

// Horizontal extent of the non-background pixels.
std::pair<int, int> drawn_columns(const PngImage& img) {
  int lo = img.width, hi = -1;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      if (!is_background(img.at(x, y))) {
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
    }
  }
  return {lo, hi};
}

std::size_t drawn(const PngImage& img) {
  std::size_t n = 0;
  for (const auto& p : img.rgb) {
    n += is_background(p) ? 0 : 1;
  }
  return n;
}

RenderOptions small(View view) {
  RenderOptions o;
  o.view = view;
  o.width = 480;
  o.height = 360;
  o.show_scalar_bar = false;
  return o;
}

TEST(VizRenderTest, writes_non_empty_png_of_requested_size) {
  REQUIRE_DISPLAY();
  test::ScratchDir dir;
  Scene scene = full_scene();
  scene.parts[0].scalars = Eigen::VectorXd::Zero(scene.parts[0].vertices.rows());
  scene.colour_map = ColourMap{"asymmetry", "mm", -2.0, 2.0, true};
  scene.caption = "t = 0.500 s  /ʃ/";
  RenderOptions o;
  o.width = 640;
  o.height = 400;
  render_png(scene, dir / "frame.png", o);
  const PngImage img = decode_png(read_file(dir / "frame.png"));
  EXPECT_EQ(img.width, 640);
  EXPECT_EQ(img.height, 400);
  const std::size_t n = drawn(img);
  EXPECT_GT(n, img.rgb.size() / 10) << "almost nothing drawn";
  EXPECT_LT(n, img.rgb.size()) << "no background left";
}

TEST(VizRenderTest, tongue_colours_follow_the_measure) {
  REQUIRE_DISPLAY();
  // Scalar = lateral position y in mm: red on the speaker's left (+y), blue on the right.
  // Seen from the front (coronal), the speaker's left is on the image's right.
  const Scene scene = tongue_scene([](const Eigen::Vector3d& p) { return 1e3 * p.y(); }, -20, 20);
  const Image img = render_image(scene, small(View::coronal));
  PngImage png = decode_png(encode_png(img));
  const auto [lo, hi] = drawn_columns(png);
  ASSERT_LT(lo, hi);
  // Outer quarters (|y| ≳ 12 mm: at least 60 % of the map's half range), shaded by lighting.
  const int third = (hi - lo) / 4;
  const auto [left, n_left] = red_minus_blue(png, lo, lo + third);
  const auto [right, n_right] = red_minus_blue(png, hi - third, hi + 1);
  const auto [middle, n_middle] = red_minus_blue(png, (lo + hi) / 2 - 3, (lo + hi) / 2 + 4);
  EXPECT_GT(n_left, 500);
  EXPECT_GT(n_right, 500);
  EXPECT_GT(n_middle, 50);
  EXPECT_LT(left, -40.0) << "the image's left (speaker's right) should be blue";
  EXPECT_GT(right, 40.0) << "the image's right (speaker's left) should be red";
  EXPECT_NEAR(middle, 0.0, 15.0) << "the midline (0) should be white or grey";

  // Reversed measure, reversed colours.
  const Scene flipped =
      tongue_scene([](const Eigen::Vector3d& p) { return -1e3 * p.y(); }, -20, 20);
  const PngImage png2 = decode_png(encode_png(render_image(flipped, small(View::coronal))));
  EXPECT_GT(red_minus_blue(png2, lo, lo + third).first, 40.0);
  EXPECT_LT(red_minus_blue(png2, hi - third, hi + 1).first, -40.0);
}

TEST(VizRenderTest, sagittal_view_faces_left) {
  REQUIRE_DISPLAY();
  // Scalar = x (forward): the tip (front) is red and lies on the image's left in sagittal view.
  const Scene scene =
      tongue_scene([](const Eigen::Vector3d& p) { return 1e3 * (p.x() + 0.04); }, -40, 40);
  const PngImage png = decode_png(encode_png(render_image(scene, small(View::sagittal))));
  const auto [lo, hi] = drawn_columns(png);
  const int quarter = (hi - lo) / 4;
  EXPECT_GT(red_minus_blue(png, lo, lo + quarter).first, 40.0);
  EXPECT_LT(red_minus_blue(png, hi - quarter, hi + 1).first, -40.0);
  // 77 mm long, 47 mm wide: wider in sagittal than in coronal view at the same scale.
  const PngImage cor = decode_png(encode_png(render_image(scene, small(View::coronal))));
  const auto [clo, chi] = drawn_columns(cor);
  EXPECT_NE(hi - lo, chi - clo);
}

TEST(VizRenderTest, same_frame_gives_identical_pixels) {
  REQUIRE_DISPLAY();
  test::ScratchDir dir;
  Scene scene = full_scene();
  scene.parts[0].scalars = 1e3 * scene.parts[0].vertices.col(2);
  scene.colour_map = ColourMap{"height", "mm", -40.0, 0.0, false};
  scene.caption = "t = 1.000 s";
  scene.coils = {{Eigen::Vector3d(-0.03, 0.0, -0.005), "TMidC"}};
  RenderOptions o = small(View::oblique);
  o.show_scalar_bar = true;
  render_png(scene, dir / "a.png", o);
  render_png(scene, dir / "b.png", o);
  EXPECT_EQ(read_file(dir / "a.png"), read_file(dir / "b.png"));
}

TEST(VizRenderTest, maxilla_is_see_through) {
  REQUIRE_DISPLAY();
  // From above, the palate covers the tongue; the tongue (all red) still shows through it.
  Scene scene = tongue_scene([](const Eigen::Vector3d&) { return 1.0; }, -1.0, 1.0);
  ScenePart maxilla = scene_part(default_model().part("maxilla"));
  EXPECT_LT(maxilla.opacity, 1.0);
  scene.parts.push_back(maxilla);
  RenderOptions o = small(View::transverse);
  o.focal_point = Eigen::Vector3d(-0.04, 0.0, -0.02);
  const PngImage through = decode_png(encode_png(render_image(scene, o)));
  scene.parts[1].opacity = 1.0;
  const PngImage opaque = decode_png(encode_png(render_image(scene, o)));
  const auto reddish = [](const PngImage& img) {
    std::size_t n = 0;
    for (const auto& p : img.rgb) {
      n += (p[0] > p[2] + 40 && p[0] > p[1] + 40) ? 1 : 0;
    }
    return n;
  };
  EXPECT_GT(reddish(through), reddish(opaque) + 2000);
}

TEST(VizRenderTest, draws_coils_and_targets_as_spheres) {
  REQUIRE_DISPLAY();
  Scene scene;
  ScenePart tongue = scene_part(default_model().part("tongue"));
  scene.parts.push_back(tongue);
  const PngImage plain = decode_png(encode_png(render_image(scene, small(View::sagittal))));
  for (const auto& seed : default_model().seeds) {
    if (seed.role == model::SeedRole::tongue) {
      // Drawn beside the tongue (5 mm to the speaker's left) so that it is not hidden.
      scene.coils.push_back({seed.position + Eigen::Vector3d(0.0, 0.03, 0.0), seed.name});
      scene.targets.push_back({seed.position + Eigen::Vector3d(0.0, 0.03, 0.006), seed.name});
    }
  }
  RenderOptions o = small(View::sagittal);
  o.marker_radius_m = 0.0015;
  const PngImage marked = decode_png(encode_png(render_image(scene, o)));
  auto orange = [](const PngImage& img) {
    std::size_t n = 0;
    for (const auto& p : img.rgb) {
      n += (p[0] > 150 && p[1] > 50 && p[1] < p[0] - 60 && p[2] < 60) ? 1 : 0;
    }
    return n;
  };
  auto green = [](const PngImage& img) {
    std::size_t n = 0;
    for (const auto& p : img.rgb) {
      n += (p[1] > p[0] + 40 && p[1] > p[2] + 40) ? 1 : 0;
    }
    return n;
  };
  EXPECT_LT(orange(plain), 20u);
  EXPECT_LT(green(plain), 20u);
  EXPECT_GT(orange(marked), 8u * 15u) << "eight orange coil spheres";
  EXPECT_GT(green(marked), 8u * 15u) << "eight green target spheres";
}

TEST(VizRenderTest, caption_and_scalar_bar_are_drawn) {
  REQUIRE_DISPLAY();
  Scene scene = tongue_scene([](const Eigen::Vector3d& p) { return 1e3 * p.y(); }, -20, 20);
  RenderOptions o = small(View::coronal);
  const PngImage bare = decode_png(encode_png(render_image(scene, o)));
  scene.caption = "t = 0.123 s  /a/";
  o.show_scalar_bar = true;
  const PngImage full = decode_png(encode_png(render_image(scene, o)));
  // Caption: dark text in the top-left corner.
  auto dark_in = [](const PngImage& img, int x0, int y0, int x1, int y1) {
    std::size_t n = 0;
    for (int y = y0; y < y1; ++y) {
      for (int x = x0; x < x1; ++x) {
        const auto& p = img.at(x, y);
        n += (p[0] < 100 && p[1] < 100 && p[2] < 100) ? 1 : 0;
      }
    }
    return n;
  };
  EXPECT_EQ(dark_in(bare, 0, 0, 200, 30), 0u);
  EXPECT_GT(dark_in(full, 0, 0, 200, 30), 50u);
  // Scalar bar: both ends of the diverging map near the right edge (from 80 % of the width).
  auto columns_colour = [&](const PngImage& img, bool red) {
    std::size_t n = 0;
    for (int y = 0; y < img.height; ++y) {
      for (int x = int(img.width * 0.78); x < img.width; ++x) {
        const auto& p = img.at(x, y);
        n += red ? (p[0] > p[2] + 80) : (p[2] > p[0] + 80);
      }
    }
    return n;
  };
  EXPECT_GT(columns_colour(full, true), columns_colour(bare, true) + 100);
  EXPECT_GT(columns_colour(full, false), columns_colour(bare, false) + 100);
}

TEST(VizRenderTest, wireframe_covers_fewer_pixels) {
  REQUIRE_DISPLAY();
  Scene scene;
  scene.parts.push_back(scene_part(default_model().part("tongue")));
  RenderOptions o = small(View::sagittal);
  const std::size_t solid = drawn(decode_png(encode_png(render_image(scene, o))));
  o.is_wireframe = true;
  const std::size_t wire = drawn(decode_png(encode_png(render_image(scene, o))));
  EXPECT_LT(wire, solid);
  EXPECT_GT(wire, solid / 20);
}

TEST(VizRenderTest, draws_normals_when_asked) {
  REQUIRE_DISPLAY();
  Scene scene;
  scene.parts.push_back(scene_part(default_model().part("tongue")));
  RenderOptions o = small(View::sagittal);
  auto dark = [](const PngImage& img) {
    std::size_t n = 0;
    for (const auto& p : img.rgb) {
      n += (p[0] < 60 && p[1] < 60 && p[2] < 60) ? 1 : 0;
    }
    return n;
  };
  const std::size_t plain = dark(decode_png(encode_png(render_image(scene, o))));
  o.show_normals = true;
  const std::size_t with = dark(decode_png(encode_png(render_image(scene, o))));
  EXPECT_GT(with, plain + 1000) << plain << " vs " << with;
}

TEST(VizRenderTest, contact_sheet_tiles_in_order) {
  auto tile = [](unsigned char v) {
    Image img;
    img.width = 3;
    img.height = 2;
    img.rgb.assign(18, v);
    return img;
  };
  ContactSheetOptions o;
  o.columns = 2;
  o.gap_px = 1;
  o.background = {0.0, 0.0, 0.0};
  const Image sheet = contact_sheet({tile(10), tile(20), tile(30)}, o);
  EXPECT_EQ(sheet.width, 2 * 3 + 3);
  EXPECT_EQ(sheet.height, 2 * 2 + 3);
  EXPECT_EQ(sheet.at(0, 0)[0], 0);   // gap
  EXPECT_EQ(sheet.at(1, 1)[0], 10);  // first tile, top left
  EXPECT_EQ(sheet.at(5, 1)[0], 20);  // second tile, top right
  EXPECT_EQ(sheet.at(1, 4)[0], 30);  // third tile, second row
  EXPECT_EQ(sheet.at(5, 4)[0], 0);   // empty slot
  EXPECT_EQ(sheet.at(4, 1)[0], 0);   // gap between columns
  const PngImage png = decode_png(encode_png(sheet));
  EXPECT_EQ(png.width, sheet.width);
  EXPECT_EQ(png.at(5, 1)[1], 20);
  EXPECT_THROW(contact_sheet({}), InputError);
  Image other = tile(1);
  other.width = 2;
  other.rgb.resize(12);
  EXPECT_THROW(contact_sheet({tile(1), other}), InputError);
}

TEST(VizRenderTest, parses_views) {
  EXPECT_EQ(parse_view("coronal"), View::coronal);
  EXPECT_EQ(to_string(View::transverse), "transverse");
  EXPECT_THROW(parse_view("axial"), InputError);
}

TEST(VizRenderTest, rejects_bad_scenes_and_options_without_writing) {
  test::ScratchDir dir;
  const auto png = dir / "out.png";
  write_file_atomic(png, std::string_view("old"));
  const Scene good = tongue_scene([](const Eigen::Vector3d&) { return 0.0; }, -1, 1);

  Scene no_map = good;
  no_map.colour_map.reset();
  EXPECT_THROW(render_png(no_map, png, RenderOptions{}), InputError);
  Scene bad_range = good;
  bad_range.colour_map->max = bad_range.colour_map->min;
  EXPECT_THROW(render_png(bad_range, png, RenderOptions{}), InputError);
  Scene short_scalars = good;
  short_scalars.parts[0].scalars.resize(3);
  EXPECT_THROW(render_png(short_scalars, png, RenderOptions{}), InputError);
  Scene nan_vertex = good;
  nan_vertex.parts[0].vertices(0, 0) = std::nan("");
  EXPECT_THROW(render_png(nan_vertex, png, RenderOptions{}), InputError);
  Scene bad_face = good;
  bad_face.parts[0].faces(0, 0) = -1;
  EXPECT_THROW(render_png(bad_face, png, RenderOptions{}), InputError);
  Scene bad_opacity = good;
  bad_opacity.parts[0].opacity = 0.0;
  EXPECT_THROW(render_png(bad_opacity, png, RenderOptions{}), InputError);
  Scene bad_marker = good;
  bad_marker.coils = {{Eigen::Vector3d(std::nan(""), 0, 0), "TT"}};
  EXPECT_THROW(render_png(bad_marker, png, RenderOptions{}), InputError);
  RenderOptions tiny;
  tiny.width = 10;
  EXPECT_THROW(render_png(good, png, tiny), InputError);
  RenderOptions zoom;
  zoom.zoom = 0.0;
  EXPECT_THROW(render_png(good, png, zoom), InputError);
  EXPECT_EQ(read_file(png), "old");
  EXPECT_EQ(good.parts[0].scalars.size(), good.parts[0].vertices.rows());
}

TEST(VizRenderTest, fails_cleanly_without_display) {
  test::ScratchDir dir;
  const auto png = dir / "out.png";
  const test::NoDisplay no_display; // DISPLAY unset until the test ends
  const Scene scene = full_scene();
  try {
    render_png(scene, png, RenderOptions{});
    ADD_FAILURE() << "no exception";
  } catch (const DisplayError& e) {
    EXPECT_NE(std::string(e.what()).find("no X display"), std::string::npos) << e.what();
    EXPECT_EQ(e.need(), DisplayError::Need::offscreen);
  }
  EXPECT_FALSE(std::filesystem::exists(png));
}

// ---- viewer ------------------------------------------------------------------------------

// Ten frames of the tongue sliding forward 1 mm per frame, coloured by the frame index.
ViewerContent sliding_tongue() {
  ViewerContent c;
  c.num_frames = 10;
  c.frame_rate_hz = 20.0;
  c.measures = {"index"};
  c.segments = {{0.1, 0.3, "a"}, {0.3, 0.5, "b"}};
  c.scene = [](const ViewerState& state) {
    Scene scene;
    ScenePart tongue = scene_part(default_model().part("tongue"));
    tongue.vertices.col(0).array() += 0.001 * double(state.frame);
    if (!state.measure.empty()) {
      tongue.scalars = Eigen::VectorXd::Constant(tongue.vertices.rows(), double(state.frame));
      scene.colour_map = ColourMap{"index", "", 0.0, 9.0, false};
    }
    scene.parts.push_back(tongue);
    scene.caption = "frame " + std::to_string(state.frame);
    return scene;
  };
  return c;
}

TEST(VizViewerTest, plays_and_quits_by_itself) {
  REQUIRE_DISPLAY();
  const ViewerContent content = sliding_tongue();
  ViewerOptions o;
  o.width = 320;
  o.height = 240;
  o.start_playing = true;
  o.loop = false;
  o.quit_after_s = 1.5; // 10 frames at 20 Hz take 0.5 s
  std::vector<std::string> messages;
  o.on_message = [&](const std::string& m) { messages.push_back(m); };
  const ViewerReport r = run_viewer(content, o);
  EXPECT_EQ(r.last_frame, 9) << "played to the end and stopped there";
  EXPECT_GE(r.frames_shown, 3);
  EXPECT_FALSE(r.audio_available);
  EXPECT_EQ(r.audio_note, "no audio in this bundle");
  ASSERT_FALSE(messages.empty());
  EXPECT_EQ(messages.front(), "no audio in this bundle");
}

TEST(VizViewerTest, keys_step_toggle_and_take_screenshots) {
  REQUIRE_DISPLAY();
  test::ScratchDir dir;
  ViewerContent content = sliding_tongue();
  content.has_coils = true;
  ViewerOptions o;
  o.width = 320;
  o.height = 240;
  o.start_frame = 2;
  o.screenshot_dir = dir.path();
  o.quit_after_s = 2.0;
  o.replay_keys = {"Right", "Right", "n", "Left", "c", "k", "t", "w", "m", "1", "1", "s"};
  const ViewerReport r = run_viewer(content, o);
  EXPECT_EQ(r.last_frame, 4);               // 2 + 3 − 1
  EXPECT_EQ(r.last_state.measure, "index"); // 'c': the first measure after none
  EXPECT_TRUE(r.last_state.show_coils);     // 'k'
  EXPECT_FALSE(r.last_state.show_targets);  // 't' without targets in the content
  ASSERT_EQ(r.screenshots.size(), 1u);
  EXPECT_EQ(r.screenshots[0], dir.path() / "viewer_4.png");
  const PngImage shot = decode_png(read_file(r.screenshots[0]));
  EXPECT_EQ(shot.width, 320);
  EXPECT_EQ(shot.height, 240);
  EXPECT_GT(drawn(shot), 1000u);

  // Segment loop: 'g' jumps to the first segment [0.1, 0.3) s = frames 2–5 and plays it.
  ViewerOptions g = o;
  g.start_frame = 8;
  g.quit_after_s = 1.0;
  g.replay_keys = {"g", "space"};
  const ViewerReport rg = run_viewer(content, g);
  EXPECT_GE(rg.last_frame, 2);
  EXPECT_LE(rg.last_frame, 5);
}

TEST(VizViewerTest, says_when_there_is_no_audio_device) {
  REQUIRE_DISPLAY();
  ViewerContent content = sliding_tongue();
  content.audio_samples.assign(8000, 0.0f); // 1 s of silence
  content.audio_rate_hz = 8000;
  ViewerOptions o;
  o.width = 160;
  o.height = 120;
  o.quit_after_s = 0.2;
  const ViewerReport r = run_viewer(content, o);
  if (r.audio_available) {
    EXPECT_NE(r.audio_note.find("playing through"), std::string::npos) << r.audio_note;
  } else {
    EXPECT_NE(r.audio_note.find("no audio device"), std::string::npos) << r.audio_note;
  }
}

TEST(VizViewerTest, snapshot_is_the_frame_as_rendered) {
  REQUIRE_DISPLAY();
  const ViewerContent content = sliding_tongue();
  ViewerOptions o;
  o.width = 320;
  o.height = 240;
  o.view = View::sagittal;
  ViewerState state;
  state.frame = 7;
  state.measure = "index";
  const Image shot = viewer_snapshot(content, o, state);
  // The same scene with the viewer's state line, rendered directly.
  Scene scene = content.scene(state);
  scene.caption += "\npaused  x1.0  loop";
  RenderOptions ro;
  ro.view = View::sagittal;
  ro.width = 320;
  ro.height = 240;
  const Image direct = render_image(scene, ro);
  EXPECT_EQ(shot.rgb, direct.rgb);
  // Frame 7 of 0..9 is red in the white→red map: the tongue is drawn reddish.
  std::size_t red = 0;
  for (std::size_t i = 0; i < shot.rgb.size(); i += 3) {
    red += shot.rgb[i] > shot.rgb[i + 2] + 60 ? 1 : 0;
  }
  EXPECT_GT(red, 2000u);
}

TEST(VizViewerTest, rejects_bad_content_and_options) {
  const ViewerContent good = sliding_tongue();
  ViewerOptions o;
  ViewerContent no_frames = good;
  no_frames.num_frames = 0;
  EXPECT_THROW(require_valid_viewer(no_frames, o), InputError);
  ViewerContent no_rate = good;
  no_rate.frame_rate_hz = 0.0;
  EXPECT_THROW(require_valid_viewer(no_rate, o), InputError);
  ViewerContent no_scene = good;
  no_scene.scene = nullptr;
  EXPECT_THROW(require_valid_viewer(no_scene, o), InputError);
  ViewerContent bad_audio = good;
  bad_audio.audio_samples.assign(3, 0.0f);
  bad_audio.audio_channels = 2;
  bad_audio.audio_rate_hz = 8000;
  EXPECT_THROW(require_valid_viewer(bad_audio, o), InputError);
  ViewerOptions start = o;
  start.start_frame = 10;
  EXPECT_THROW(require_valid_viewer(good, start), InputError);
  ViewerOptions speed = o;
  speed.speed = 0.0;
  EXPECT_THROW(require_valid_viewer(good, speed), InputError);
  ViewerOptions segment = o;
  segment.loop_segment = 2;
  EXPECT_THROW(require_valid_viewer(good, segment), InputError);
  ViewerOptions size = o;
  size.width = 20;
  EXPECT_THROW(require_valid_viewer(good, size), InputError);
  EXPECT_NO_THROW(require_valid_viewer(good, o));
  ViewerState out_of_range;
  out_of_range.frame = 12;
  EXPECT_THROW(viewer_snapshot(good, o, out_of_range), InputError);
}

TEST(VizViewerTest, fails_cleanly_without_display) {
  const test::NoDisplay no_display; // DISPLAY unset until the test ends
  const ViewerContent content = sliding_tongue();
  const ViewerOptions options;
  try {
    run_viewer(content, options);
    ADD_FAILURE() << "no exception";
  } catch (const DisplayError& e) {
    // The CLI adds what to do instead (artimate render, xvfb-run): tests/cli/render_cli_test.sh.
    EXPECT_NE(std::string(e.what()).find("needs a window"), std::string::npos) << e.what();
    EXPECT_EQ(e.need(), DisplayError::Need::window);
  }
}

} // namespace
} // namespace artimate::viz
