#pragma once
/// \file
/// \brief Offscreen VTK renders of posed models to PNG: every part (the maxilla and upper
/// teeth see-through), the tongue coloured by a per-vertex measure with a scalar bar and
/// its unit, coils and IK targets as spheres, a caption (frame time, segment label) in the
/// top-left corner, and contact sheets of several frames in one PNG.
///
/// viz/ computes no measures: a Scene carries the geometry and the values to colour by
/// (pipeline/render.h fills it from a bundle and compare/shape.h).
///
/// **Views** (model frame: x forward, y to the speaker's left, z up; parallel projection for
/// the three anatomical views, perspective for the oblique one):
///   - sagittal: seen from the speaker's left (+y), face towards the image's left;
///   - coronal: seen from the front (+x), the speaker's left on the image's right;
///   - transverse: seen from above (+z), face towards the top of the image, the speaker's
///     left on the image's left;
///   - oblique: from front-left-above (direction (1, 1.2, 0.8)).
///
/// Renders are deterministic: the same scene and options give the same pixels (no
/// multisampling or other antialiasing, fixed camera, no time-dependent state).

#include "mesh/surface_mesh.h"

#include <Eigen/Core>

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace artimate::viz {

enum class View { sagittal, coronal, transverse, oblique };

/// "sagittal", "coronal", "transverse", "oblique".
std::string_view to_string(View view);

/// \brief Parses a view name (as to_string()). \throws InputError naming it and the choices
View parse_view(std::string_view name);

using Rgb = std::array<double, 3>; ///< colour components in [0, 1]

/// \brief One surface to draw.
struct ScenePart {
  std::string name;          ///< "tongue", "maxilla", ...
  Eigen::MatrixX3d vertices; ///< #V×3, metres, model frame
  Eigen::MatrixX3i faces;    ///< #F×3 vertex indices
  Rgb colour{0.85, 0.85, 0.85};
  double opacity = 1.0;      ///< in (0, 1]; < 1 draws it see-through
  /// Per-vertex values coloured through the scene's colour map (#V), or empty for the
  /// plain colour. At most one part of a scene should carry scalars (the bar shows one).
  Eigen::VectorXd scalars;
  bool is_visible = true;
};

/// \brief A part with the house style for its name: tongue pink; mandible, lower teeth
/// opaque bone and ivory; maxilla and upper teeth the same colours at opacity 0.3 (see-through,
/// so the tongue under the palate stays visible); other names light grey, opaque.
ScenePart scene_part(const mesh::SurfaceMesh& mesh);

/// \brief A point drawn as a sphere (a coil or an IK target).
struct SceneMarker {
  Eigen::Vector3d position = Eigen::Vector3d::Zero(); ///< metres, model frame
  std::string name;                                   ///< coil name (not drawn)
};

/// \brief How the scalars map to colours.
struct ColourMap {
  std::string title;   ///< scalar bar title, e.g. "asymmetry_mm"
  std::string unit;    ///< e.g. "mm"; shown in the bar title as "title (unit)"
  double min = 0.0;    ///< value at the low end of the map
  double max = 1.0;    ///< value at the high end; > min
  /// Diverging blue–white–red (signed measures, 0 white when min = −max) instead of the
  /// sequential white→red map (magnitudes).
  bool is_diverging = true;
};

/// \brief What one render shows.
struct Scene {
  std::vector<ScenePart> parts;
  std::vector<SceneMarker> coils;   ///< measured coils (orange spheres)
  std::vector<SceneMarker> targets; ///< IK targets (green spheres)
  std::optional<ColourMap> colour_map; ///< required when a part has scalars
  std::string caption;              ///< top-left text (UTF-8, IPA allowed), e.g. "t = 0.512 s  /a/"
};

/// \brief An RGB image, rows top to bottom, 3 bytes per pixel.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<unsigned char> rgb; ///< width · height · 3 bytes
  /// The pixel at (x, y), y from the top.
  std::array<unsigned char, 3> at(int x, int y) const {
    const std::size_t i = (std::size_t(y) * std::size_t(width) + std::size_t(x)) * 3;
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

/// \brief Camera and drawing options.
struct RenderOptions {
  View view = View::oblique;
  int width = 800;             ///< pixels, [64, 8192]
  int height = 600;            ///< pixels, [64, 8192]
  double zoom = 1.0;           ///< > 0; 1 frames all visible parts with a small margin
  double azimuth_deg = 0.0;    ///< extra rotation of the camera about the view-up axis
  double elevation_deg = 0.0;  ///< extra rotation about the horizontal screen axis
  /// Point the camera looks at (metres, model frame); nullopt = centre of the visible parts.
  std::optional<Eigen::Vector3d> focal_point;
  double marker_radius_m = 0.0012; ///< sphere radius of coils and targets, metres
  bool is_wireframe = false;   ///< draw the surfaces as wireframes
  bool show_normals = false;   ///< draw vertex normals (2 mm lines) of the coloured part, else
                               ///< of the tongue, else of the first part
  bool show_scalar_bar = true; ///< when the scene has a colour map
  Rgb background{1.0, 1.0, 1.0};
};

/// \brief Throws unless the scene can be drawn: parts well formed (finite vertices, indices in
/// range, at least one face), opacity in (0, 1], scalars of #V finite values, a colour map
/// with min < max when scalars are present, finite markers.
/// \throws InputError naming the part or marker and the value found
void require_valid_scene(const Scene& scene);

/// \brief Throws unless the options are in range (size, zoom, angles, focal point, marker
/// radius). \throws InputError naming the option and the value found
void require_valid_options(const RenderOptions& options);

/// \brief Whether an X display is available for rendering (on Linux: DISPLAY is set).
bool display_available();

/// \brief Throws unless display_available().
/// \throws IoError "<what>: no X display ...; run under `xvfb-run -a` ..."
void require_display(const std::string& what);

/// \brief Renders a scene offscreen.
/// \throws InputError as require_valid_scene(), or for an option out of range
/// \throws IoError if there is no X display (run under `xvfb-run -a`)
Image render_image(const Scene& scene, const RenderOptions& options);

/// \brief PNG bytes of an image (VTK's PNG writer). \throws InputError for an empty image
std::string encode_png(const Image& image);

/// \brief Writes an image as PNG atomically. \throws IoError when the file cannot be written
void write_png(const std::filesystem::path& png, const Image& image);

/// \brief render_image() then write_png().
void render_png(const Scene& scene, const std::filesystem::path& png, const RenderOptions& options);

struct ContactSheetOptions {
  int columns = 0;       ///< 0: ⌈√n⌉
  int gap_px = 4;        ///< background between tiles, pixels, ≥ 0
  Rgb background{1.0, 1.0, 1.0};
};

/// \brief Tiles images of equal size row by row, left to right, into one image.
/// \throws InputError if there are no images or their sizes differ
Image contact_sheet(const std::vector<Image>& tiles, const ContactSheetOptions& options = {});

} // namespace artimate::viz
