find_package(CGAL 5.5 REQUIRED)
# Debian 12's VTK config refers to VTK::mpi: MPI (language C) must be found first.
find_package(MPI COMPONENTS C)
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel CommonExecutionModel IOXML IOLegacy
  IOImage ImagingCore ImagingGeneral FiltersCore FiltersGeneral FiltersModeling)
# TetGen 1.5 (libtet1.5-dev): a library build, so errors throw instead of calling exit().
find_path(TETGEN_INCLUDE_DIR tetgen.h REQUIRED)
find_library(TETGEN_LIBRARY tet REQUIRED)
# CGAL ships a FindOpenMesh.cmake that shadows OpenMesh's own config; ask for the config.
# Global, so that tests (an independent reader/writer) and later mesh/ code can link it.
find_package(OpenMesh REQUIRED CONFIG)
find_package(ZLIB REQUIRED) # gzip-compressed NIfTI headers (volume_header.cpp)
set_target_properties(OpenMeshCore OpenMeshTools PROPERTIES IMPORTED_GLOBAL TRUE)

artimate_add_library(mesh
  SOURCES
    edges.cpp
    decimate.cpp
    triangle_tree.cpp
    laplacian.cpp
    volume_meter.cpp
    measures.cpp
    check.cpp
    weld.cpp
    units.cpp
    io.cpp
    io_obj.cpp
    io_off.cpp
    io_ply.cpp
    io_stl.cpp
    io_vtk.cpp
    io_vtk_legacy.cpp
    vtk_polydata.cpp
    tetrahedralize.cpp
    tet_measures.cpp
    mri_volume.cpp
    volume_header.cpp
    repair.cpp
    landmarks.cpp
  DEPS artimate::core
  PRIVATE_DEPS ZLIB::ZLIB CGAL::CGAL ${TETGEN_LIBRARY} OpenMeshCore OpenMeshTools
    VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel VTK::IOXML VTK::IOLegacy
    VTK::IOImage VTK::ImagingCore VTK::ImagingGeneral VTK::FiltersCore VTK::FiltersGeneral
    VTK::FiltersModeling)
target_include_directories(artimate_mesh PRIVATE ${TETGEN_INCLUDE_DIR})
target_compile_definitions(artimate_mesh PRIVATE TETLIBRARY)
vtk_module_autoinit(TARGETS artimate_mesh MODULES VTK::IOImage VTK::FiltersCore)
