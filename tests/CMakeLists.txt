find_package(GTest REQUIRED)
include(GoogleTest)

# artimate_add_gtest(NAME SOURCES ... DEPS ...): one test executable per module folder.
function(artimate_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    ARTIMATE_SHARED_DATA="${ARTIMATE_SHARED_DATA}"
    ARTIMATE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  artimate_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "ARTIMATE_SHARED_DATA=${ARTIMATE_SHARED_DATA}")
endfunction()

artimate_add_gtest(core_tests
  SOURCES core/error_test.cpp core/file_io_test.cpp core/limits_test.cpp core/parallel_test.cpp core/rigid_test.cpp core/sha256_test.cpp
    core/text_test.cpp
  DEPS artimate::core)

artimate_add_gtest(ema_tests
  SOURCES
    ema/recording_test.cpp
    ema/pos_test.cpp
    ema/orientation_test.cpp
    ema/est_test.cpp
    ema/est_artk_test.cpp
    ema/ndi_test.cpp
    ema/table_test.cpp
    ema/channel_map_test.cpp
    ema/head_correct_test.cpp
    ema/repair_test.cpp
    ema/filter_test.cpp
    ema/segmentation_test.cpp
  DEPS artimate::ema)

# MVIEW .mat sessions: the tests write their files with libmatio.
if(TARGET PkgConfig::MATIO)
  artimate_add_gtest(mview_tests SOURCES ema/mview_test.cpp DEPS artimate::ema PkgConfig::MATIO)
endif()

# viz: rendering needs an X server, so the test binary runs under `xvfb-run -a` as one CTest
# per test (gtest_discover_tests cannot wrap the command). PNGs are decoded with zlib only.
if(TARGET artimate_viz)
  find_package(ZLIB REQUIRED)
  find_program(ARTIMATE_XVFB_RUN xvfb-run)
  # artimate_add_xvfb_gtest(NAME SUITE SOURCES ... DEPS ... CASES ...): a test executable
  # whose cases each run as one CTest, SUITE.case, under `xvfb-run -a` (disabled without it);
  # a case written Suite.case keeps its own suite.
  function(artimate_add_xvfb_gtest name suite)
    cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;CASES" ${ARGN})
    add_executable(${name} ${ARG_SOURCES})
    target_link_libraries(${name} PRIVATE ${ARG_DEPS} ZLIB::ZLIB GTest::gtest GTest::gtest_main)
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(${name} PRIVATE ARTIMATE_SHARED_DATA="${ARTIMATE_SHARED_DATA}")
    artimate_warnings(${name})
    foreach(case IN LISTS ARG_CASES)
      if(case MATCHES "[.]")
        set(test ${case})
      else()
        set(test ${suite}.${case})
      endif()
      add_test(NAME ${test}
        COMMAND ${ARTIMATE_XVFB_RUN} -a $<TARGET_FILE:${name}> --gtest_filter=${test})
      set_tests_properties(${test} PROPERTIES LABELS "viz;xvfb" TIMEOUT 120
        RESOURCE_LOCK xvfb SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
      if(NOT ARTIMATE_XVFB_RUN)
        set_tests_properties(${test} PROPERTIES DISABLED TRUE)
      endif()
    endforeach()
  endfunction()
  artimate_add_xvfb_gtest(viz_tests VizPlotTest
    SOURCES viz/plot_test.cpp
    DEPS artimate::viz
    CASES
      writes_png_of_requested_size_with_line_colours
      draws_only_selected_channels_and_axes
      marks_segment_boundaries
      places_boundaries_linearly_in_time
      leaves_invalid_samples_out
      rejects_bad_options_without_writing
      fails_cleanly_without_display
      missing_folder_is_io_error)
endif()

# viz audit plots (V/V0 over time, J histogram): xvfb like the VizPlotTest block above.
if(TARGET artimate_viz)
  artimate_add_xvfb_gtest(viz_audit_plot_tests VizAuditPlotTest
    SOURCES viz/audit_plots_test.cpp
    DEPS artimate::viz
    CASES
      volume_plot_has_requested_size_and_series_colours
      volume_plot_places_ratios_linearly
      volume_plot_marks_segments_linearly_in_time
      volume_plot_leaves_nan_frames_out
      histogram_bins_known_answers
      histogram_bar_heights_follow_counts
      histogram_draws_inverted_bins_red_and_marks_identity
      histogram_of_prebinned_counts
      rejects_bad_input_without_writing
      fails_cleanly_without_display
      missing_folder_is_io_error)
endif()

# viz file writers need no display: a plain test executable, read back with VTK's readers.
if(TARGET artimate_viz)
  find_package(VTK 9.1 REQUIRED COMPONENTS IOXML IOXMLParser CommonDataModel)
  artimate_add_gtest(viz_io_tests
    SOURCES viz/vtk_series_test.cpp
    DEPS artimate::viz VTK::IOXML VTK::IOXMLParser VTK::CommonDataModel)
endif()

# viz renders (helper D): offscreen scene renders, as the plot block above, one CTest per
# case under `xvfb-run -a`; the default model gives the scenes.
if(TARGET artimate_viz)
  artimate_add_xvfb_gtest(viz_render_tests VizRenderTest
    SOURCES viz/render_test.cpp
    DEPS artimate::viz artimate::model
    CASES
      writes_non_empty_png_of_requested_size
      tongue_colours_follow_the_measure
      sagittal_view_faces_left
      same_frame_gives_identical_pixels
      maxilla_is_see_through
      draws_coils_and_targets_as_spheres
      caption_and_scalar_bar_are_drawn
      wireframe_covers_fewer_pixels
      draws_normals_when_asked
      contact_sheet_tiles_in_order
      parses_views
      rejects_bad_scenes_and_options_without_writing
      fails_cleanly_without_display
      VizViewerTest.plays_and_quits_by_itself
      VizViewerTest.keys_step_toggle_and_take_screenshots
      VizViewerTest.says_when_there_is_no_audio_device
      VizViewerTest.snapshot_is_the_frame_as_rendered
      VizViewerTest.rejects_bad_content_and_options
      VizViewerTest.fails_cleanly_without_display)
endif()

# mesh: OpenMesh (found GLOBAL by mesh/CMakeLists.txt) is the independent reader/writer that
# the I/O tests compare against.
artimate_add_gtest(mesh_tests
  SOURCES
    mesh/measures_test.cpp
    mesh/triangle_tree_test.cpp
    mesh/laplacian_test.cpp
    mesh/check_test.cpp
    mesh/weld_test.cpp
    mesh/units_test.cpp
    mesh/io_test.cpp
    mesh/tetrahedralize_test.cpp
    mesh/mri_volume_test.cpp
    mesh/repair_test.cpp
    mesh/landmarks_test.cpp
    mesh/decimate_test.cpp
    mesh/reader_limits_test.cpp
  DEPS artimate::mesh OpenMeshCore)
# mri_volume_test writes NIfTI files with VTK's own writer (an independent implementation).
find_package(MPI COMPONENTS C)
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOImage IOXML)
target_link_libraries(mesh_tests PRIVATE VTK::CommonCore VTK::CommonDataModel VTK::IOImage VTK::IOXML)

# CLI tests of the `artimate` program (tests/cli/CMakeLists.txt; names cli_*).
add_subdirectory(cli)

artimate_add_gtest(rig_tests
  SOURCES
    rig/armature_test.cpp rig/corrective_test.cpp
    rig/gltf_read_test.cpp rig/tet_weights_test.cpp rig/tet_poser_test.cpp rig/volume_correction_test.cpp
    rig/seeds_test.cpp rig/weights_test.cpp rig/skinning_test.cpp rig/export_test.cpp
  DEPS artimate::rig artimate::model tinyxml2::tinyxml2)

artimate_add_gtest(synth_tests
  SOURCES
    synth/espeak_test.cpp
    synth/simulate_test.cpp
    synth/audio_test.cpp
  DEPS artimate::synth)

artimate_add_gtest(ik_tests
  SOURCES
    ik/solver_test.cpp
    ik/orientation_test.cpp
    ik/targets_test.cpp
  DEPS artimate::ik)

# data: the embedded default model; its armature is parsed with GraphViz's cgraph, as the
# rig reads it.
if(NOT TARGET PkgConfig::CGRAPH)
  pkg_check_modules(CGRAPH REQUIRED IMPORTED_TARGET libcgraph)
endif()
artimate_add_gtest(model_tests
  SOURCES data/default_model_test.cpp
  DEPS artimate::model PkgConfig::CGRAPH)

artimate_add_gtest(pipeline_tests
  SOURCES
    pipeline/config_test.cpp
    pipeline/example_test.cpp
    pipeline/compile_test.cpp
    pipeline/bundle_read_test.cpp
    pipeline/manifest_test.cpp
    pipeline/audit_test.cpp
    pipeline/physics_test.cpp
    pipeline/mri_import_test.cpp
    pipeline/render_test.cpp
    pipeline/shape_frame_test.cpp
  DEPS artimate::pipeline artimate::rig)
# pipeline/audit_test.cpp reads the .vtu files back with VTK's own reader.
find_package(MPI COMPONENTS C)
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
target_link_libraries(pipeline_tests PRIVATE VTK::CommonCore VTK::CommonDataModel VTK::IOXML)

artimate_add_gtest(compare_tests
  SOURCES
    compare/trajectories_test.cpp
    compare/volume_test.cpp
    compare/report_test.cpp
    compare/audit_test.cpp
    compare/shape_test.cpp
    compare/hausdorff_test.cpp
    compare/contact_test.cpp
  DEPS artimate::compare)

# COLLADA/glTF checks by other programs: xmllint, assimp, glTF validator, Blender (export_*).
add_subdirectory(export)

# physics: the FEM reference (issue 12); meshes built in code (tests/physics/physics_helpers.h).
artimate_add_gtest(physics_tests
  SOURCES
    physics/material_test.cpp
    physics/hyperelastic_test.cpp
    physics/fem_test.cpp
    physics/fem_solve_test.cpp
    physics/artisynth_test.cpp
  DEPS artimate::physics)

# The installed library from outside: `cmake --install` into a scratch prefix, then
# tests/consumer (its own project, find_package(Artimate)) is configured, built and run on an
# EMA file; it compiles the embedded default (tests/consumer/run.cmake).
if(CMAKE_CXX_COMPILER_LAUNCHER)
  set(_consumer_launcher "${CMAKE_CXX_COMPILER_LAUNCHER}")
else()
  find_program(ARTIMATE_CCACHE ccache)
  set(_consumer_launcher "${ARTIMATE_CCACHE}")
  if(NOT ARTIMATE_CCACHE)
    set(_consumer_launcher "")
  endif()
endif()
set(_consumer_build_type "${CMAKE_BUILD_TYPE}")
if(NOT _consumer_build_type)
  set(_consumer_build_type Release)
endif()
add_test(NAME consumer_install
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/consumer-work
    -DEMA=${ARTIMATE_SHARED_DATA}/ema/rticulate/0025.pos
    "-DGENERATOR=${CMAKE_GENERATOR}"
    -DCXX=${CMAKE_CXX_COMPILER} -DC=${CMAKE_C_COMPILER}
    -DBUILD_TYPE=${_consumer_build_type}
    "-DLAUNCHER=${_consumer_launcher}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(consumer_install PROPERTIES LABELS "install" TIMEOUT 300)
if(NOT EXISTS "${ARTIMATE_SHARED_DATA}/ema/rticulate/0025.pos")
  set_tests_properties(consumer_install PROPERTIES DISABLED TRUE)
endif()

# `artimate web` sites in headless Chromium, and the Blender add-on (web_*, blender_addon_*).
add_subdirectory(web)
add_subdirectory(physics/fenics) # FEniCSx cross-check of the FEM reference (issue 12)
