#include "viz/render.h"

#include "core/error.h"
#include "core/file_io.h"
#include "mesh/vtk_polydata.h"
#include "viz/chart_detail.h"
#include "viz/render_detail.h"

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkDoubleArray.h>
#include <vtkGlyph3D.h>
#include <vtkImageData.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkObject.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataNormals.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>
#include <vtkSphereSource.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <sstream>

namespace artimate::viz {

namespace {

// Coils orange and targets green (Tableau), distinct from the blue–white–red colour maps.
constexpr Rgb kCoilColour{1.0, 127.0 / 255.0, 14.0 / 255.0};
constexpr Rgb kTargetColour{44.0 / 255.0, 160.0 / 255.0, 44.0 / 255.0};

std::string number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void check_marker(const SceneMarker& m, const char* kind) {
  if (!m.position.allFinite()) {
    throw InputError(std::string("render: ") + kind + " '" + m.name + "' position is not finite");
  }
}

} // namespace

namespace detail {

bool has_display() {
#if defined(__linux__)
  const char* display = std::getenv("DISPLAY");
  return display != nullptr && *display != '\0';
#else
  return true;
#endif
}

void require_display(const std::string& what) {
  // Debian's VTK renders through GLX; without an X server it aborts the process instead of
  // failing, so we fail first with an actionable message.
  if (!has_display()) {
    throw DisplayError(what + ": no X display (DISPLAY is not set) for offscreen rendering");
  }
}

vtkSmartPointer<vtkLookupTable> make_lookup_table(const ColourMap& map) {
  auto lut = vtkSmartPointer<vtkLookupTable>::New();
  constexpr int n = 256;
  lut->SetNumberOfTableValues(n);
  lut->SetRange(map.min, map.max);
  for (int i = 0; i < n; ++i) {
    const double t = double(i) / double(n - 1);
    double r, g, b;
    if (map.is_diverging) {
      // Blue (0.23, 0.30, 0.75) → white → red (0.71, 0.02, 0.15), linear in RGB on each half:
      // simple, symmetric, and white exactly at the middle.
      if (t < 0.5) {
        const double s = t / 0.5;
        r = 0.23 + s * (1.0 - 0.23);
        g = 0.30 + s * (1.0 - 0.30);
        b = 0.75 + s * (1.0 - 0.75);
      } else {
        const double s = (t - 0.5) / 0.5;
        r = 1.0 + s * (0.71 - 1.0);
        g = 1.0 + s * (0.02 - 1.0);
        b = 1.0 + s * (0.15 - 1.0);
      }
    } else {
      r = 1.0 + t * (0.71 - 1.0); // white → red
      g = 1.0 + t * (0.02 - 1.0);
      b = 1.0 + t * (0.15 - 1.0);
    }
    lut->SetTableValue(i, r, g, b, 1.0);
  }
  lut->SetBelowRangeColor(lut->GetTableValue(0));
  lut->SetAboveRangeColor(lut->GetTableValue(n - 1));
  lut->UseBelowRangeColorOn();
  lut->UseAboveRangeColorOn();
  return lut;
}

vtkSmartPointer<vtkPolyData> part_polydata(const ScenePart& part) {
  // Millimetres: keeps VTK's clipping-range and picking tolerances in a comfortable range.
  mesh::PolyDataOptions o;
  o.scale = 1e3;
  o.what = "render: part '" + part.name + "'";
  const vtkSmartPointer<vtkPolyData> poly = mesh::to_polydata(part.vertices, part.faces, o);
  if (part.scalars.size() > 0) {
    auto values = vtkSmartPointer<vtkDoubleArray>::New();
    values->SetName("scalars");
    values->SetNumberOfTuples(part.scalars.size());
    for (Eigen::Index i = 0; i < part.scalars.size(); ++i) {
      values->SetValue(i, part.scalars[i]);
    }
    poly->GetPointData()->SetScalars(values);
  }
  return poly;
}

vtkSmartPointer<vtkPolyData> smooth_normals(vtkPolyData* poly) {
  vtkNew<vtkPolyDataNormals> normals;
  normals->SetInputData(poly);
  normals->ComputePointNormalsOn();
  normals->ComputeCellNormalsOff();
  normals->SplittingOff();     // keep one normal per vertex: smooth tongue shading
  normals->ConsistencyOff();   // parts are already consistently oriented
  normals->AutoOrientNormalsOff();
  normals->Update();
  auto out = vtkSmartPointer<vtkPolyData>::New();
  out->ShallowCopy(normals->GetOutput());
  return out;
}

vtkSmartPointer<vtkActor> marker_actor(const std::vector<SceneMarker>& markers, const Rgb& colour,
                                       double radius_m) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  for (const SceneMarker& m : markers) {
    points->InsertNextPoint(1e3 * m.position.x(), 1e3 * m.position.y(), 1e3 * m.position.z());
  }
  vtkNew<vtkPolyData> centres;
  centres->SetPoints(points);
  vtkNew<vtkSphereSource> sphere;
  sphere->SetRadius(1e3 * radius_m);
  sphere->SetThetaResolution(16);
  sphere->SetPhiResolution(12);
  vtkNew<vtkGlyph3D> glyphs;
  glyphs->SetInputData(centres);
  glyphs->SetSourceConnection(sphere->GetOutputPort());
  glyphs->ScalingOff();
  glyphs->OrientOff();
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(glyphs->GetOutputPort());
  mapper->ScalarVisibilityOff();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(colour[0], colour[1], colour[2]);
  return actor;
}

vtkSmartPointer<vtkActor> normals_actor(vtkPolyData* with_normals, double length_mm) {
  vtkDataArray* n = with_normals->GetPointData()->GetNormals();
  auto points = vtkSmartPointer<vtkPoints>::New();
  auto lines = vtkSmartPointer<vtkCellArray>::New();
  if (n != nullptr) {
    for (vtkIdType i = 0; i < with_normals->GetNumberOfPoints(); ++i) {
      double p[3], d[3];
      with_normals->GetPoint(i, p);
      n->GetTuple(i, d);
      const vtkIdType a = points->InsertNextPoint(p);
      const vtkIdType b = points->InsertNextPoint(p[0] + length_mm * d[0], p[1] + length_mm * d[1],
                                                  p[2] + length_mm * d[2]);
      const vtkIdType ids[2] = {a, b};
      lines->InsertNextCell(2, ids);
    }
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetLines(lines);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(poly);
  mapper->ScalarVisibilityOff();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(0.1, 0.1, 0.1);
  return actor;
}

void check_options(const RenderOptions& options) {
  check_image_size("render", "width", options.width);
  check_image_size("render", "height", options.height);
  if (!(options.zoom > 0.0) || !std::isfinite(options.zoom)) {
    throw InputError("render: zoom " + number(options.zoom) + " must be finite and > 0");
  }
  if (!std::isfinite(options.azimuth_deg) || !std::isfinite(options.elevation_deg)) {
    throw InputError("render: camera azimuth/elevation must be finite");
  }
  if (options.focal_point && !options.focal_point->allFinite()) {
    throw InputError("render: focal point is not finite");
  }
  if (!(options.marker_radius_m > 0.0) || !std::isfinite(options.marker_radius_m)) {
    throw InputError("render: marker radius " + number(options.marker_radius_m) +
                     " m must be finite and > 0");
  }
}

SceneActors build_scene(vtkRenderer* renderer, const Scene& scene, const RenderOptions& options) {
  SceneActors out;
  std::string font = unicode_font_file();
  // Normals are drawn on one part: the coloured one, else the tongue, else the first.
  std::size_t normals_part = 0;
  for (std::size_t i = 0; i < scene.parts.size(); ++i) {
    if (scene.parts[i].name == "tongue") {
      normals_part = i;
    }
  }
  for (std::size_t i = 0; i < scene.parts.size(); ++i) {
    if (scene.parts[i].scalars.size() > 0) {
      normals_part = i;
      break;
    }
  }
  vtkSmartPointer<vtkPolyData> normals_poly;
  for (std::size_t index = 0; index < scene.parts.size(); ++index) {
    const ScenePart& part = scene.parts[index];
    auto poly = smooth_normals(part_polydata(part));
    if (index == normals_part && part.is_visible) {
      normals_poly = poly;
    }
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputData(poly);
    auto actor = vtkSmartPointer<vtkActor>::New();
    actor->SetMapper(mapper);
    vtkProperty* prop = actor->GetProperty();
    prop->SetColor(part.colour[0], part.colour[1], part.colour[2]);
    prop->SetOpacity(part.opacity);
    // Some ambient light so that surfaces turned away from the headlight keep their colour.
    prop->SetAmbient(0.3);
    prop->SetDiffuse(0.7);
    prop->SetSpecular(0.15);
    prop->SetSpecularPower(20.0);
    if (options.is_wireframe) {
      prop->SetRepresentationToWireframe();
    }
    if (part.scalars.size() > 0 && scene.colour_map) {
      out.lut = make_lookup_table(*scene.colour_map);
      mapper->SetLookupTable(out.lut);
      mapper->SetScalarRange(scene.colour_map->min, scene.colour_map->max);
      mapper->SetScalarModeToUsePointData();
      mapper->ScalarVisibilityOn();
      mapper->InterpolateScalarsBeforeMappingOn(); // exact colours across each triangle
      out.scalar_part = poly;
    } else {
      mapper->ScalarVisibilityOff();
    }
    actor->SetVisibility(part.is_visible);
    renderer->AddActor(actor);
    out.parts.push_back(actor);
  }
  if (normals_poly && options.show_normals) {
    out.normals = normals_actor(normals_poly, 2.0);
    renderer->AddActor(out.normals);
  }
  out.coils = marker_actor(scene.coils, kCoilColour, options.marker_radius_m);
  out.coils->SetVisibility(!scene.coils.empty());
  renderer->AddActor(out.coils);
  out.targets = marker_actor(scene.targets, kTargetColour, options.marker_radius_m);
  out.targets->SetVisibility(!scene.targets.empty());
  renderer->AddActor(out.targets);

  if (out.lut && options.show_scalar_bar) {
    auto bar = vtkSmartPointer<vtkScalarBarActor>::New();
    bar->SetLookupTable(out.lut);
    const ColourMap& map = *scene.colour_map;
    // Unit on its own line: long titles ("mean curvature (1/mm)") would be clipped otherwise.
    bar->SetTitle((map.unit.empty() ? map.title : map.title + "\n(" + map.unit + ")").c_str());
    bar->SetNumberOfLabels(5);
    bar->SetLabelFormat("%.2g");
    bar->SetOrientationToVertical();
    bar->SetPosition(0.80, 0.1);
    bar->SetWidth(0.18);
    bar->SetBarRatio(0.2);
    bar->SetHeight(0.8);
    bar->UnconstrainedFontSizeOn();
    for (vtkTextProperty* text : {bar->GetTitleTextProperty(), bar->GetLabelTextProperty()}) {
      text->SetColor(0.1, 0.1, 0.1);
      text->SetFontSize(14);
      text->BoldOff();
      text->ItalicOff();
      text->ShadowOff();
    }
    renderer->AddViewProp(bar);
    out.bar = bar;
  }
  out.caption = vtkSmartPointer<vtkTextActor>::New();
  out.caption->SetInput(scene.caption.c_str());
  vtkTextProperty* text = out.caption->GetTextProperty();
  text->SetFontSize(std::max(12, options.height / 30));
  text->SetColor(0.1, 0.1, 0.1);
  text->SetVerticalJustificationToTop();
  if (!font.empty()) {
    text->SetFontFamily(VTK_FONT_FILE);
    text->SetFontFile(font.c_str());
  }
  out.caption->SetPosition(10, options.height - 10);
  out.caption->SetVisibility(!scene.caption.empty());
  renderer->AddViewProp(out.caption);
  return out;
}

void place_camera(vtkRenderer* renderer, const Scene& scene, const RenderOptions& options) {
  // Bounds of the visible geometry (millimetres, as drawn).
  double bounds[6] = {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                      std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                      std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  auto add = [&](const Eigen::Vector3d& p) {
    for (int a = 0; a < 3; ++a) {
      bounds[2 * a] = std::min(bounds[2 * a], 1e3 * p[a]);
      bounds[2 * a + 1] = std::max(bounds[2 * a + 1], 1e3 * p[a]);
    }
  };
  for (const ScenePart& part : scene.parts) {
    if (part.is_visible) {
      for (Eigen::Index i = 0; i < part.vertices.rows(); ++i) {
        add(part.vertices.row(i).transpose());
      }
    }
  }
  for (const auto* markers : {&scene.coils, &scene.targets}) {
    for (const SceneMarker& m : *markers) {
      add(m.position);
    }
  }
  if (!(bounds[0] <= bounds[1])) {
    for (int a = 0; a < 3; ++a) {
      bounds[2 * a] = -10.0;
      bounds[2 * a + 1] = 10.0;
    }
  }
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX(); // from the focal point to the camera
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  switch (options.view) {
  case View::sagittal: direction = Eigen::Vector3d::UnitY(); break;
  case View::coronal: direction = Eigen::Vector3d::UnitX(); break;
  case View::transverse:
    direction = Eigen::Vector3d::UnitZ();
    up = Eigen::Vector3d::UnitX();
    break;
  case View::oblique: direction = Eigen::Vector3d(1.0, 1.2, 0.8).normalized(); break;
  }
  vtkCamera* camera = renderer->GetActiveCamera();
  camera->SetFocalPoint(0.0, 0.0, 0.0);
  camera->SetPosition(direction.x(), direction.y(), direction.z());
  camera->SetViewUp(up.x(), up.y(), up.z());
  camera->SetParallelProjection(options.view != View::oblique);
  renderer->ResetCamera(bounds);
  camera->Azimuth(options.azimuth_deg);
  camera->Elevation(options.elevation_deg);
  camera->OrthogonalizeViewUp();
  if (options.focal_point) {
    double f[3], p[3];
    camera->GetFocalPoint(f);
    camera->GetPosition(p);
    const Eigen::Vector3d shift = 1e3 * *options.focal_point - Eigen::Vector3d(f[0], f[1], f[2]);
    camera->SetFocalPoint(f[0] + shift.x(), f[1] + shift.y(), f[2] + shift.z());
    camera->SetPosition(p[0] + shift.x(), p[1] + shift.y(), p[2] + shift.z());
  }
  camera->Zoom(options.zoom);
  renderer->ResetCameraClippingRange(bounds);
}

void configure_window(vtkRenderWindow* window, vtkRenderer* renderer, const RenderOptions& options) {
  renderer->SetBackground(options.background[0], options.background[1], options.background[2]);
  // Depth peeling gives order-independent, deterministic see-through parts.
  renderer->SetUseDepthPeeling(1);
  renderer->SetMaximumNumberOfPeels(8);
  renderer->SetOcclusionRatio(0.0);
  window->SetAlphaBitPlanes(1);
  window->SetMultiSamples(0); // no antialiasing: identical pixels run after run
  window->SetSize(options.width, options.height);
  window->AddRenderer(renderer);
}

Image grab(vtkRenderWindow* window) {
  vtkNew<vtkWindowToImageFilter> grabber;
  grabber->SetInput(window);
  grabber->SetInputBufferTypeToRGB();
  grabber->ReadFrontBufferOff();
  grabber->ShouldRerenderOff();
  grabber->Update();
  vtkImageData* data = grabber->GetOutput();
  int dims[3];
  data->GetDimensions(dims);
  Image image;
  image.width = dims[0];
  image.height = dims[1];
  image.rgb.resize(std::size_t(dims[0]) * std::size_t(dims[1]) * 3);
  auto* scalars = vtkUnsignedCharArray::SafeDownCast(data->GetPointData()->GetScalars());
  if (scalars == nullptr || scalars->GetNumberOfComponents() != 3) {
    throw IoError("render: could not read back the rendered image");
  }
  const std::size_t row = std::size_t(dims[0]) * 3;
  for (int y = 0; y < dims[1]; ++y) { // VTK's rows run bottom to top
    std::memcpy(image.rgb.data() + std::size_t(dims[1] - 1 - y) * row,
                scalars->GetPointer(0) + std::size_t(y) * row, row);
  }
  return image;
}

} // namespace detail

ScenePart scene_part(const mesh::SurfaceMesh& mesh) {
  ScenePart part;
  part.name = mesh.name;
  part.vertices = mesh.vertices;
  part.faces = mesh.faces;
  constexpr Rgb kTongue{0.86, 0.50, 0.50};
  constexpr Rgb kBone{0.90, 0.86, 0.76};
  constexpr Rgb kTooth{0.98, 0.97, 0.92};
  if (mesh.name == "tongue") {
    part.colour = kTongue;
  } else if (mesh.name == "mandible" || mesh.name == "maxilla") {
    part.colour = kBone;
  } else if (mesh.name == "lower_teeth" || mesh.name == "upper_teeth") {
    part.colour = kTooth;
  }
  if (mesh.name == "maxilla" || mesh.name == "upper_teeth") {
    part.opacity = 0.3;
  }
  return part;
}

std::string_view to_string(View view) {
  switch (view) {
  case View::sagittal: return "sagittal";
  case View::coronal: return "coronal";
  case View::transverse: return "transverse";
  case View::oblique: return "oblique";
  }
  return "oblique";
}

View parse_view(std::string_view name) {
  for (View v : {View::sagittal, View::coronal, View::transverse, View::oblique}) {
    if (name == to_string(v)) {
      return v;
    }
  }
  throw InputError("render: unknown view '" + std::string(name) +
                   "' (expected sagittal, coronal, transverse or oblique)");
}

void require_valid_scene(const Scene& scene) {
  bool has_scalars = false;
  for (const ScenePart& part : scene.parts) {
    const std::string what = "render: part '" + part.name + "'";
    if (part.faces.rows() < 1 || part.vertices.rows() < 3) {
      throw InputError(what + " has " + std::to_string(part.vertices.rows()) + " vertices and " +
                       std::to_string(part.faces.rows()) + " faces (expected a triangle surface)");
    }
    if (!part.vertices.allFinite()) {
      throw InputError(what + " has a vertex that is not finite");
    }
    if (part.faces.minCoeff() < 0 || part.faces.maxCoeff() >= part.vertices.rows()) {
      throw InputError(what + ": face index out of range [0, " +
                       std::to_string(part.vertices.rows()) + ")");
    }
    if (!(part.opacity > 0.0 && part.opacity <= 1.0)) {
      throw InputError(what + " opacity " + number(part.opacity) + " out of range (0, 1]");
    }
    for (double c : part.colour) {
      if (!(c >= 0.0 && c <= 1.0)) {
        throw InputError(what + " colour component " + number(c) + " out of range [0, 1]");
      }
    }
    if (part.scalars.size() > 0) {
      if (part.scalars.size() != part.vertices.rows()) {
        throw InputError(what + " has " + std::to_string(part.scalars.size()) + " scalars for " +
                         std::to_string(part.vertices.rows()) + " vertices");
      }
      if (!part.scalars.allFinite()) {
        throw InputError(what + " has a scalar that is not finite");
      }
      has_scalars = true;
    }
  }
  if (has_scalars && !scene.colour_map) {
    throw InputError("render: a part has scalars but the scene has no colour map");
  }
  if (scene.colour_map && !(scene.colour_map->min < scene.colour_map->max &&
                            std::isfinite(scene.colour_map->min) &&
                            std::isfinite(scene.colour_map->max))) {
    throw InputError("render: colour map range [" + number(scene.colour_map->min) + ", " +
                     number(scene.colour_map->max) + "] is not finite with min < max");
  }
  for (const SceneMarker& m : scene.coils) {
    check_marker(m, "coil");
  }
  for (const SceneMarker& m : scene.targets) {
    check_marker(m, "target");
  }
}

void require_valid_options(const RenderOptions& options) { detail::check_options(options); }

bool display_available() { return detail::has_display(); }

void require_display(const std::string& what) { detail::require_display(what); }

Image render_image(const Scene& scene, const RenderOptions& options) {
  require_valid_scene(scene);
  detail::check_options(options);
  detail::require_display("render");
  detail::QuietVtk quiet;
  vtkNew<vtkRenderer> renderer;
  vtkNew<vtkRenderWindow> window;
  window->SetOffScreenRendering(1);
  detail::configure_window(window, renderer, options);
  const detail::SceneActors actors = detail::build_scene(renderer, scene, options);
  detail::place_camera(renderer, scene, options);
  window->Render();
  return detail::grab(window);
}

std::string encode_png(const Image& image) {
  if (image.width < 1 || image.height < 1 ||
      image.rgb.size() != std::size_t(image.width) * std::size_t(image.height) * 3) {
    throw InputError("render: cannot encode an image of " + std::to_string(image.width) + "x" +
                     std::to_string(image.height) + " px with " + std::to_string(image.rgb.size()) +
                     " bytes");
  }
  detail::QuietVtk quiet;
  vtkNew<vtkImageData> data;
  data->SetDimensions(image.width, image.height, 1);
  data->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto* out = static_cast<unsigned char*>(data->GetScalarPointer());
  const std::size_t row = std::size_t(image.width) * 3;
  for (int y = 0; y < image.height; ++y) {
    std::memcpy(out + std::size_t(image.height - 1 - y) * row,
                image.rgb.data() + std::size_t(y) * row, row);
  }
  vtkNew<vtkPNGWriter> writer;
  writer->SetInputData(data);
  writer->WriteToMemoryOn();
  writer->Write();
  vtkUnsignedCharArray* bytes = writer->GetResult();
  if (bytes == nullptr || bytes->GetNumberOfValues() == 0) {
    throw IoError("render: PNG encoding produced no data");
  }
  return std::string(reinterpret_cast<const char*>(bytes->GetPointer(0)),
                     static_cast<std::size_t>(bytes->GetNumberOfValues()));
}

void write_png(const std::filesystem::path& png, const Image& image) {
  write_file_atomic(png, encode_png(image));
}

void render_png(const Scene& scene, const std::filesystem::path& png, const RenderOptions& options) {
  write_png(png, render_image(scene, options));
}

Image contact_sheet(const std::vector<Image>& tiles, const ContactSheetOptions& options) {
  if (tiles.empty()) {
    throw InputError("render: a contact sheet needs at least one image");
  }
  const int w = tiles.front().width, h = tiles.front().height;
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    if (tiles[i].width != w || tiles[i].height != h ||
        tiles[i].rgb.size() != std::size_t(w) * std::size_t(h) * 3) {
      throw InputError("render: contact sheet image " + std::to_string(i) + " is " +
                       std::to_string(tiles[i].width) + "x" + std::to_string(tiles[i].height) +
                       " px, the first " + std::to_string(w) + "x" + std::to_string(h));
    }
  }
  if (options.columns < 0 || options.gap_px < 0) {
    throw InputError("render: contact sheet columns and gap must be ≥ 0");
  }
  const int n = static_cast<int>(tiles.size());
  const int cols = options.columns > 0
                       ? std::min(options.columns, n)
                       : static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  const int rows = (n + cols - 1) / cols;
  const int gap = options.gap_px;
  Image sheet;
  sheet.width = cols * w + (cols + 1) * gap;
  sheet.height = rows * h + (rows + 1) * gap;
  if (sheet.width > 32768 || sheet.height > 32768) {
    throw InputError("render: contact sheet of " + std::to_string(sheet.width) + "x" +
                     std::to_string(sheet.height) + " px is too large (max 32768 per side)");
  }
  sheet.rgb.resize(std::size_t(sheet.width) * std::size_t(sheet.height) * 3);
  const unsigned char bg[3] = {static_cast<unsigned char>(std::lround(255 * options.background[0])),
                               static_cast<unsigned char>(std::lround(255 * options.background[1])),
                               static_cast<unsigned char>(std::lround(255 * options.background[2]))};
  for (std::size_t i = 0; i < sheet.rgb.size(); i += 3) {
    std::memcpy(sheet.rgb.data() + i, bg, 3);
  }
  for (int k = 0; k < n; ++k) {
    const int x0 = gap + (k % cols) * (w + gap);
    const int y0 = gap + (k / cols) * (h + gap);
    for (int y = 0; y < h; ++y) {
      std::memcpy(sheet.rgb.data() + (std::size_t(y0 + y) * sheet.width + x0) * 3,
                  tiles[static_cast<std::size_t>(k)].rgb.data() + std::size_t(y) * w * 3,
                  std::size_t(w) * 3);
    }
  }
  return sheet;
}

} // namespace artimate::viz
