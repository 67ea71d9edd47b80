# viz: VTK writers, offscreen renders and plots. Debian 12's VTK config needs MPI's C
# component found first (its VTK::mpi target), hence the order below.
find_package(MPI COMPONENTS C REQUIRED)
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore
  CommonColor # vtkColorSeries: the J histogram's stacked bar colours (viz/audit_plots.cpp)
  CommonDataModel
  ChartsCore
  ViewsContext2D
  RenderingCore
  RenderingContext2D
  RenderingContextOpenGL2
  RenderingOpenGL2
  RenderingFreeType
  InteractionStyle
  IOImage
  IOXML
  RenderingAnnotation
  InteractionWidgets)

artimate_add_library(viz
  SOURCES plot.cpp vtk_series.cpp render.cpp viewer.cpp audit_plots.cpp
  DEPS artimate::ema artimate::mesh artimate::compare
  PRIVATE_DEPS ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS artimate_viz MODULES ${VTK_LIBRARIES})
