#pragma once
/// \file
/// \brief Internal to viz/: the VTK scene building shared by the offscreen renders
/// (viz/render.cpp) and the interactive viewer (viz/viewer.cpp). Not installed; VTK types.

#include "mesh/vtk_polydata.h"
#include "viz/render.h"

#include <vtkActor.h>
#include <vtkLookupTable.h>
#include <vtkPolyData.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>
#include <vtkTextActor.h>

#include <string>
#include <vector>

namespace artimate::viz::detail {

/// Silences VTK's global warning output while one exists (mesh/vtk_polydata.h).
using QuietVtk = mesh::QuietVtk;

/// True when an X display is available (always true off Linux).
bool has_display();

/// \throws DisplayError "<what>: no X display ..." without one.
void require_display(const std::string& what);

/// The actors of one scene, in Scene order.
struct SceneActors {
  std::vector<vtkSmartPointer<vtkActor>> parts;
  vtkSmartPointer<vtkActor> coils;
  vtkSmartPointer<vtkActor> targets;
  vtkSmartPointer<vtkActor> normals;        ///< null unless options.show_normals
  vtkSmartPointer<vtkPolyData> scalar_part; ///< the coloured part with normals, or null
  vtkSmartPointer<vtkLookupTable> lut;      ///< null without a colour map
  vtkSmartPointer<vtkScalarBarActor> bar;   ///< null without a bar
  vtkSmartPointer<vtkTextActor> caption;
};

vtkSmartPointer<vtkLookupTable> make_lookup_table(const ColourMap& map);
vtkSmartPointer<vtkPolyData> part_polydata(const ScenePart& part);
vtkSmartPointer<vtkPolyData> smooth_normals(vtkPolyData* poly);
vtkSmartPointer<vtkActor> marker_actor(const std::vector<SceneMarker>& markers, const Rgb& colour,
                                       double radius_m);
vtkSmartPointer<vtkActor> normals_actor(vtkPolyData* with_normals, double length_mm);

/// \throws InputError for options out of range (size, zoom, angles, focal point, radius)
void check_options(const RenderOptions& options);

/// Adds the scene's actors (parts, markers, normals, scalar bar, caption) to `renderer`.
SceneActors build_scene(vtkRenderer* renderer, const Scene& scene, const RenderOptions& options);

/// Places the camera for options.view around the visible geometry.
void place_camera(vtkRenderer* renderer, const Scene& scene, const RenderOptions& options);

/// Background, depth peeling, no multisampling, size; adds the renderer to the window.
void configure_window(vtkRenderWindow* window, vtkRenderer* renderer, const RenderOptions& options);

/// The window's back buffer as an Image (rows top to bottom).
Image grab(vtkRenderWindow* window);

} // namespace artimate::viz::detail
